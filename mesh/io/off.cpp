// SPDX-License-Identifier: Apache-2.0
// OFF: the structural check, which also decodes every record (ASCII OFF is
// not handed to OpenMesh: see the end of check_off), and the writer.
#include "mesh/io/formats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp::io {

Precheck check_off(const std::string& path, const std::string& bytes, bool with_attributes) {
  // Content lines with comments stripped.
  std::size_t pos = 0, line_begin = 0;
  auto next_line = [&](std::vector<std::string>* words) {
    while (pos < bytes.size()) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = bytes.size();
      line_begin = pos;
      std::string line = bytes.substr(pos, eol - pos);
      pos = std::min(bytes.size(), eol + 1);
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      *words = split_words(line);
      if (!words->empty()) return true;
    }
    return false;
  };
  std::vector<std::string> w;
  if (!next_line(&w)) throw InputError(path + ": not an OFF file (no header)");
  const std::string keyword = w[0];
  const std::size_t at = keyword.find("OFF");
  if (at == std::string::npos || at + 3 != keyword.size())
    throw InputError(path + ": not an OFF file (it does not start with 'OFF')");
  const std::string prefix = keyword.substr(0, at);
  if (prefix.find_first_not_of("STCN4n") != std::string::npos)
    throw InputError(path + ": not an OFF file (unknown header keyword '" + keyword + "')");
  if (prefix.find_first_of("4n") != std::string::npos)
    throw InputError(path + ": OFF variant '" + keyword + "' (not 3-dimensional) is not supported");
  const std::size_t header_line_start = line_begin, header_line_end = pos;
  const bool binary = w.size() > 1 && w[1] == "BINARY";
  if (binary) {
    // Binary OFF: counts follow as three 32-bit integers; check the size only.
    const std::size_t header_end = pos;
    if (bytes.size() - header_end < 12) throw InputError(path + ": binary OFF file is truncated in its header");
    const bool swap = host_is_little_endian();  // binary OFF is big-endian
    const std::uint64_t nv = read_raw<std::uint32_t>(bytes.data() + header_end, swap);
    const std::uint64_t nf = read_raw<std::uint32_t>(bytes.data() + header_end + 4, swap);
    const std::uint64_t body = bytes.size() - header_end - 12;
    if (saturating_add(saturating_mul(nv, 12), saturating_mul(nf, 4)) > body)
      throw InputError(path + ": header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                       " faces but the file has only " + std::to_string(body) + " bytes after the header");
    // Refused rather than handed to OpenMesh: its binary reader trusts each
    // face's corner count (a fuzzed file made it allocate 256 MB), and
    // writers disagree on the per-face colour fields, so the layout cannot
    // be checked either. Rare in practice.
    throw InputError(path + ": binary OFF is not supported (convert it to PLY or ASCII OFF)");
  }
  // The counts and records as a stream of tokens (comments stripped): a
  // record may continue on the next lines (writers wrap long lines; some put
  // a whole small file on one line). What follows a record that began a line
  // is skipped when it is the record's extras: the rest of a vertex line of
  // COFF/NOFF/STOFF (colours, normals, texture coordinates), up to four face
  // colour values.
  const std::size_t n = bytes.size();
  std::size_t cur = pos;
  bool at_line_start = true;
  std::string token;
  auto next_token = [&](bool* first_on_line) {
    bool fresh = at_line_start;
    for (;;) {
      while (cur < n && bytes[cur] != '\n' && is_space(bytes[cur])) ++cur;
      if (cur >= n) return false;
      if (bytes[cur] == '\n') {
        ++cur, fresh = true;
        continue;
      }
      if (bytes[cur] == '#') {
        while (cur < n && bytes[cur] != '\n') ++cur;
        continue;
      }
      break;
    }
    const std::size_t start = cur;
    while (cur < n && !is_space(bytes[cur]) && bytes[cur] != '#') ++cur;
    token.assign(bytes, start, cur - start);
    at_line_start = false;
    if (first_on_line) *first_on_line = fresh;
    return true;
  };
  // Tokens left on the current line (not consumed).
  auto left_on_line = [&]() {
    std::size_t k = cur, count = 0;
    for (;;) {
      while (k < n && bytes[k] != '\n' && is_space(bytes[k])) ++k;
      if (k >= n || bytes[k] == '\n' || bytes[k] == '#') return count;
      ++count;
      while (k < n && !is_space(bytes[k]) && bytes[k] != '#') ++k;
    }
  };
  auto skip_line = [&]() {
    while (cur < n && bytes[cur] != '\n') ++cur;
  };
  const bool vertex_extras = !prefix.empty();
  auto end_record = [&](bool started_line, std::size_t most_extras) {
    if (started_line && left_on_line() <= most_extras) skip_line();
  };
  // The header line's counts, or the next line's; the edge count only when
  // on the same line as the face count.
  std::vector<std::string> counts(w.begin() + 1, w.end());
  std::uint64_t nv = 0, nf = 0;
  if (counts.size() >= 2) {
    if (!token_to_u64(counts[0], &nv) || !token_to_u64(counts[1], &nf))
      throw InputError(path + ": OFF header has no valid vertex and face counts");
    // Values after the three counts on the header line are the body's.
    std::size_t consumed = std::min<std::size_t>(3, counts.size());
    if (counts.size() > 3) {
      // Back up to the fourth token of the header line.
      std::size_t k = header_line_start;
      for (std::size_t t = 0; t < 1 + consumed; ++t) {
        while (k < n && is_space(bytes[k])) ++k;
        while (k < n && !is_space(bytes[k])) ++k;
      }
      cur = k;
      at_line_start = false;
    }
  } else {
    if (!counts.empty()) {
      // One count on the header line: the other follows.
      cur = header_line_end;
      if (!token_to_u64(counts[0], &nv) || !next_token(nullptr) || !token_to_u64(token, &nf))
        throw InputError(path + ": OFF header has no valid vertex and face counts");
    } else {
      bool first = false;
      if (!next_token(&first)) throw InputError(path + ": OFF header has no vertex/face counts");
      if (!token_to_u64(token, &nv) || !next_token(nullptr) || !token_to_u64(token, &nf))
        throw InputError(path + ": OFF header has no valid vertex and face counts");
    }
    if (left_on_line() >= 1) next_token(nullptr);  // the edge count
  }
  std::size_t body_start = cur;
  if (left_on_line() == 0) {
    while (body_start < n && bytes[body_start] != '\n') ++body_start;
    body_start = std::min(n, body_start + 1);
  }
  const std::uint64_t body = n - body_start;
  // Each vertex holds at least three numbers ("0 0 0\n"), each face at least
  // its corner count.
  if (saturating_add(saturating_mul(nv, 6), saturating_mul(nf, 2)) > body + 1)
    throw InputError(path + ": header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                     " faces but the file has only " + std::to_string(body) + " bytes after the header");
  Precheck out;
  out.positions.resize(nv);
  // The vertex extras carried (Geomview's order: x y z [nx ny nz] [r g b [a]] [s t]).
  const bool has_normal = prefix.find('N') != std::string::npos, has_color = prefix.find('C') != std::string::npos,
             has_st = prefix.find("ST") != std::string::npos;
  std::vector<std::array<double, 4>> colors;
  std::vector<Vec3> normals;
  std::vector<std::array<double, 2>> sts;
  bool integer_colors = true;
  int color_channels = 4;
  auto rest_of_line = [&]() {
    std::size_t e = cur;
    while (e < n && bytes[e] != '\n' && bytes[e] != '#') ++e;
    return split_words(bytes.substr(cur, e - cur));
  };
  for (std::uint64_t i = 0; i < nv; ++i) {
    bool started_line = false;
    if (!next_token(&started_line))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nv) + " vertices, found " +
                       std::to_string(i));
    Vec3 p;
    for (int c = 0; c < 3; ++c)
      if ((c > 0 && !next_token(nullptr)) || !token_to_double(token, &p[c]))
        throw InputError(path + ": vertex " + std::to_string(i) +
                         " (counting from 0) has no three numeric coordinates");
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
    out.positions[i] = p;
    if (with_attributes && vertex_extras && started_line) {
      const std::vector<std::string> extra = rest_of_line();
      std::vector<double> x(extra.size(), 0.0);
      for (std::size_t k = 0; k < extra.size(); ++k)
        if (!token_to_double(extra[k], &x[k]) || !std::isfinite(x[k])) x[k] = 0;
      std::size_t at = 0;
      if (has_normal) {
        normals.push_back(Vec3(at + 3 <= x.size() ? Vec3(x[0], x[1], x[2]) : Vec3(0, 0, 0)));
        at += 3;
      }
      if (has_color) {
        const std::size_t left = x.size() > at ? x.size() - at : 0;
        const int channels = static_cast<int>(std::min<std::size_t>(4, left - (has_st && left >= 5 ? 2 : 0)));
        color_channels = std::min(color_channels, std::max(channels, 3));
        std::array<double, 4> c{0, 0, 0, 1};
        for (int k = 0; k < channels && k < 4; ++k) {
          c[k] = x[at + k];
          if (extra[at + k].find_first_of(".eE") != std::string::npos) integer_colors = false;
        }
        colors.push_back(c);
        at += static_cast<std::size_t>(std::max(channels, 0));
      }
      if (has_st) sts.push_back({at < x.size() ? x[at] : 0, at + 1 < x.size() ? x[at + 1] : 0});
    }
    if (vertex_extras) end_record(started_line, std::numeric_limits<std::size_t>::max());
  }
  for (std::uint64_t i = 0; i < nf; ++i) {
    bool started_line = false;
    if (!next_token(&started_line))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nf) + " faces, found " +
                       std::to_string(i));
    std::uint64_t corners = 0;
    if (!token_to_u64(token, &corners))
      throw InputError(path + ": face " + std::to_string(i) + ": '" + token + "' is not a corner count");
    if (corners > (n - cur) / 2 + 1)
      throw InputError(path + ": face " + std::to_string(i) + " declares " + std::to_string(corners) +
                       " corners but lists " + std::to_string(left_on_line()));
    out.starts.push_back(out.corners.size());
    for (std::uint64_t j = 0; j < corners; ++j) {
      if (!next_token(nullptr))
        throw InputError(path + ": face " + std::to_string(i) + " declares " + std::to_string(corners) +
                         " corners but lists " + std::to_string(j));
      if (token[0] == '-')
        throw InputError(path + ": face " + std::to_string(i) + " has a negative vertex index " + token);
      std::uint64_t index = 0;
      if (!token_to_u64(token, &index))
        throw InputError(path + ": face " + std::to_string(i) + ": vertex index '" + token + "' is not an integer");
      if (index >= nv)
        throw InputError(path + ": face " + std::to_string(i) + " (counting from 0) refers to vertex " + token +
                         " but the file has only " + std::to_string(nv) + " vertices");
      out.corners.push_back(static_cast<int>(index));
    }
    end_record(started_line, 4);
  }
  // Records beyond the declared counts (or garbage): the caller warns.
  if (next_token(nullptr)) out.trailing_bytes = n - (cur - token.size());
  if (with_attributes) {
    MeshAttributes& a = out.attributes;
    const auto add = [&](const char* name, const char* type, AttributeRole role, auto value) {
      VertexProperty p{name, type, role, std::vector<double>(nv)};
      for (std::uint64_t i = 0; i < nv; ++i) p.values[i] = clamp_to_type(type, value(i));
      a.vertex.push_back(std::move(p));
    };
    if (normals.size() == nv && nv > 0) {
      add("nx", "float", AttributeRole::normal_x, [&](std::uint64_t i) { return normals[i][0]; });
      add("ny", "float", AttributeRole::normal_y, [&](std::uint64_t i) { return normals[i][1]; });
      add("nz", "float", AttributeRole::normal_z, [&](std::uint64_t i) { return normals[i][2]; });
    }
    if (colors.size() == nv && nv > 0) {
      // Integer colours are 0..255, decimal ones 0..1 (Geomview).
      const char* type = integer_colors ? "uchar" : "float";
      const char* names[4] = {"red", "green", "blue", "alpha"};
      const AttributeRole roles[4] = {AttributeRole::red, AttributeRole::green, AttributeRole::blue,
                                      AttributeRole::alpha};
      for (int c = 0; c < color_channels; ++c) add(names[c], type, roles[c], [&](std::uint64_t i) {
          return colors[i][c];
        });
    }
    if (sts.size() == nv && nv > 0) {
      add("texture_u", "float", AttributeRole::tex_u, [&](std::uint64_t i) { return sts[i][0]; });
      add("texture_v", "float", AttributeRole::tex_v, [&](std::uint64_t i) { return sts[i][1]; });
    }
  }
  // ASCII OFF: the soup is built from this pass, not by OpenMesh, whose
  // reader reads tokens across lines and can take a colour or a stray number
  // for a corner count (a fuzzed COFF made it allocate 256 MB).
  out.have_faces = true;
  return out;
}

void write_off(Sink& out, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* attributes) {
  // Colours as COFF (0..255, four channels); a cut mesh's copies joined.
  const MeshAttributes* a = attributes && !attributes->empty() ? attributes : nullptr;
  const Welded welded = weld_copies(live, a);
  const int red = a ? a->find(AttributeRole::red) : -1, green = a ? a->find(AttributeRole::green) : -1,
            blue = a ? a->find(AttributeRole::blue) : -1, alpha = a ? a->find(AttributeRole::alpha) : -1;
  const bool color = red >= 0 && green >= 0 && blue >= 0;
  out.printf_line("%sOFF\n%zu %zu 0\n", color ? "C" : "", welded.first.size(), live.faces.size());
  for (const int first : welded.first) {
    const int v = live.vertices[first];
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("%.17g %.17g %.17g", p[0], p[1], p[2]);
    if (color) {
      const auto byte = [&](int property) { return static_cast<int>(clamp_to_type("uchar", 255 * a->unit_color(property, v))); };
      out.printf_line(" %d %d %d %d", byte(red), byte(green), byte(blue), alpha >= 0 ? byte(alpha) : 255);
    }
    out.text("\n");
  }
  for (const auto& t : live.faces)
    out.printf_line("3 %d %d %d\n", welded.position_of[t[0]], welded.position_of[t[1]], welded.position_of[t[2]]);
}

}  // namespace meshsimp::io
