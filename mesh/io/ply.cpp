// SPDX-License-Identifier: Apache-2.0
// PLY: the structural check, which also decodes every record (the PLY soup
// is built from it, not by OpenMesh: see read_soup), and the writer.
#include "mesh/io/formats.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/ply_decoder.h"

namespace meshsimp::io {

namespace {

// The header: lines up to "end_header".
struct PlyHeader {
  ply::Encoding format = ply::Encoding::kAscii;
  std::vector<ply::Element> elements;
  std::size_t body = 0;  // offset of the first byte after the header
};

PlyHeader read_ply_header(const std::string& path, const std::string& bytes) {
  if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 || (bytes[3] != '\n' && bytes[3] != '\r'))
    throw InputError(path + ": not a PLY file (it does not start with 'ply')");
  std::size_t pos = 0;
  ply::Encoding format = ply::Encoding::kAscii;
  bool have_format = false, have_end = false;
  std::vector<ply::Element> elements;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    const std::string line = bytes.substr(pos, eol - pos);
    pos = std::min(bytes.size(), eol + 1);
    const std::vector<std::string> w = split_words(line);
    if (w.empty() || w[0] == "ply" || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      have_end = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() < 2) throw InputError(path + ": PLY header has an empty 'format' line");
      if (!ply::parse_encoding(w[1], &format))
        throw InputError(path + ": PLY header names unknown format '" + w[1] + "'");
      have_format = true;
    } else if (w[0] == "element") {
      ply::Element e;
      if (w.size() < 3 || !token_to_u64(w[2], &e.count))
        throw InputError(path + ": PLY header line '" + line + "' has no valid element count");
      e.name = w[1];
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) throw InputError(path + ": PLY header has a property before any element");
      ply::Property p;
      if (w.size() >= 5 && w[1] == "list") {
        bool count_float = false;
        p.is_list = true;
        if (!ply::scalar_type(w[2], &p.count_size, &count_float, &p.count_signed) || count_float ||
            !ply::scalar_type(w[3], &p.size, &p.is_float, &p.is_signed))
          throw InputError(path + ": PLY header line '" + line + "' has an unknown or unusable type");
        p.name = w[4];
        p.type_name = w[3];
      } else if (w.size() >= 3 && w[1] != "list") {
        if (!ply::scalar_type(w[1], &p.size, &p.is_float, &p.is_signed))
          throw InputError(path + ": PLY header line '" + line + "' has unknown type '" + w[1] + "'");
        p.name = w[2];
        p.type_name = w[1];
      } else {
        throw InputError(path + ": PLY header line '" + line + "' is malformed");
      }
      elements.back().properties.push_back(p);
    } else {
      throw InputError(path + ": PLY header has unknown line '" + line + "'");
    }
  }
  if (!have_end) throw InputError(path + ": PLY header has no 'end_header' line (truncated or not a PLY file)");
  if (!have_format) throw InputError(path + ": PLY header has no 'format' line");
  return {format, std::move(elements), pos};
}

// Refuses counts that cannot fit in the `body` bytes after the header (so
// no reader loops over 2^40 records or reserves huge arrays): binary records
// hold at least their scalars and list counts, ASCII records at least one
// character and one separator per value.
void check_ply_body_size(const std::string& path, std::uint64_t body, ply::Encoding format,
                         const std::vector<ply::Element>& elements) {
  std::uint64_t needed = 0;
  for (const ply::Element& e : elements) {
    std::uint64_t record = 0;
    for (const ply::Property& p : e.properties)
      record += format == ply::Encoding::kAscii ? 2 : static_cast<std::uint64_t>(p.is_list ? p.count_size : p.size);
    if (record == 0) record = 1;  // an element without properties: do not let OpenMesh loop over it
    const std::uint64_t element_min = saturating_mul(record, e.count);
    // The last ASCII value needs no separator after it.
    needed = saturating_add(needed, element_min);
    if (needed > body + 1) {
      const std::string what = e.name == "vertex" ? "vertices"
                               : e.name == "face" ? "faces"
                                                  : "'" + e.name + "' elements";
      throw InputError(path + ": header declares " + std::to_string(e.count) + " " + what + " but the file has only " +
                       std::to_string(body) + " bytes after the header");
    }
  }
}

}  // namespace

Precheck check_ply(const std::string& path, const std::string& bytes) {
  const PlyHeader header = read_ply_header(path, bytes);
  const ply::Encoding format = header.format;
  const std::vector<ply::Element>& elements = header.elements;
  const std::size_t pos = header.body;

  const ply::Element* vertex = nullptr;
  for (const ply::Element& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw InputError(path + ": PLY header declares no 'vertex' element");
  int ix = -1, iy = -1, iz = -1;
  ply::find_xyz(*vertex, &ix, &iy, &iz);
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path + ": PLY vertex element lacks x, y or z");
  // The faces: the list property vertex_indices (or vertex_index) of the
  // element "face"; other elements (edges, materials, ...) are skipped.
  const ply::Element* face = nullptr;
  int face_list = -1;
  for (const ply::Element& e : elements)
    if (e.name == "face") face = &e;
  if (face) {
    for (std::size_t i = 0; i < face->properties.size(); ++i) {
      const ply::Property& p = face->properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) face_list = static_cast<int>(i);
    }
    if (face_list < 0 && face->count > 0)
      throw InputError(path + ": PLY face element has no 'vertex_indices' list property");
    if (face_list >= 0 && face->properties[face_list].is_float)
      throw InputError(path + ": PLY face vertex indices are declared as '" + face->properties[face_list].type_name +
                       "' (not an integer type)");
  }

  check_ply_body_size(path, bytes.size() - pos, format, elements);

  // Walk the body: every record must be complete, list counts must fit, and
  // the vertex coordinates are collected (and checked for being finite).
  Precheck out;
  out.positions.resize(vertex->count);
  out.have_faces = true;
  const std::uint64_t nv = vertex->count;
  // One corner index of face `f`, checked against the vertex count.
  auto add_corner = [&](std::uint64_t f, double index, const std::string& token) {
    if (index < 0)
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) has a negative vertex index " +
                       token);
    if (index != std::floor(index))
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0): vertex index '" + token +
                       "' is not an integer");
    if (index >= static_cast<double>(nv))
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) refers to vertex " + token +
                       " but the file has only " + std::to_string(nv) + " vertices");
    out.corners.push_back(static_cast<int>(index));
  };
  auto index_text = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return std::string(buf);
  };
  bool declared_double = false;
  for (int i : {ix, iy, iz}) declared_double = declared_double || vertex->properties[i].size == 8;
  out.positions_are_float = !declared_double;
  const bool swap = ply::needs_swap(format);
  const char* data = bytes.data();
  const std::size_t end = bytes.size();
  std::size_t cursor = pos;
  auto truncated = [&](const ply::Element& e, std::uint64_t index) -> InputError {
    return InputError(path + ": file is truncated: it ends inside " + e.name + " " + std::to_string(index) + " of " +
                      std::to_string(e.count) + " declared in the header");
  };
  for (const ply::Element& e : elements) {
    const bool is_vertex = &e == vertex;
    for (std::uint64_t r = 0; r < e.count; ++r) {
      Vec3 p(0, 0, 0);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const ply::Property& prop = e.properties[k];
        if (format == ply::Encoding::kAscii) {
          auto next_token = [&](std::string* token) {
            while (cursor < end && is_space(data[cursor])) ++cursor;
            const std::size_t start = cursor;
            while (cursor < end && !is_space(data[cursor])) ++cursor;
            token->assign(data + start, cursor - start);
            return !token->empty();
          };
          std::string token;
          if (!next_token(&token)) throw truncated(e, r);
          double value = 0;
          if (!token_to_double(token, &value))
            throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": '" + token + "' is not a number");
          if (prop.is_list) {
            if (value < 0 || value != std::floor(value))
              throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": bad list length '" + token + "'");
            if (value > static_cast<double>(end - cursor)) throw truncated(e, r);  // each item needs a byte
            const bool corners = &e == face && static_cast<int>(k) == face_list;
            if (corners) out.starts.push_back(out.corners.size());
            for (std::uint64_t j = 0; j < static_cast<std::uint64_t>(value); ++j) {
              if (!next_token(&token)) throw truncated(e, r);
              if (!corners) continue;
              double index = 0;
              if (!token_to_double(token, &index))
                throw InputError(path + ": face " + std::to_string(r) + ": vertex index '" + token +
                                 "' is not a number");
              add_corner(r, index, token);
            }
          } else if (is_vertex) {
            if (static_cast<int>(k) == ix) p[0] = value;
            if (static_cast<int>(k) == iy) p[1] = value;
            if (static_cast<int>(k) == iz) p[2] = value;
          }
        } else {
          bool fl = false, sg = false;
          int sz = 0;
          if (prop.is_list) {
            if (end - cursor < static_cast<std::size_t>(prop.count_size)) throw truncated(e, r);
            const double n = ply::decode_scalar(data + cursor, prop.count_size, false, prop.count_signed, swap);
            cursor += prop.count_size;
            if (n < 0) throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": negative list length");
            const double bytes_needed = n * prop.size;
            if (bytes_needed > static_cast<double>(end - cursor)) throw truncated(e, r);
            if (&e == face && static_cast<int>(k) == face_list) {
              sz = prop.size, fl = prop.is_float, sg = prop.is_signed;
              out.starts.push_back(out.corners.size());
              for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
                const double index = ply::decode_scalar(data + cursor + j * sz, sz, false, sg, swap);
                add_corner(r, index, index_text(index));
              }
            }
            cursor += static_cast<std::size_t>(bytes_needed);
          } else {
            sz = prop.size, fl = prop.is_float, sg = prop.is_signed;
            if (end - cursor < static_cast<std::size_t>(sz)) throw truncated(e, r);
            if (is_vertex && (static_cast<int>(k) == ix || static_cast<int>(k) == iy || static_cast<int>(k) == iz)) {
              const double value = ply::decode_scalar(data + cursor, sz, fl, sg, swap);
              p[static_cast<int>(k) == ix ? 0 : static_cast<int>(k) == iy ? 1 : 2] = value;
            }
            cursor += sz;
          }
        }
      }
      if (is_vertex) {
        // Declared float: round what the text says the way every PLY reader does.
        for (int c = 0; c < 3; ++c) {
          const int k = c == 0 ? ix : c == 1 ? iy : iz;
          if (vertex->properties[k].size == 4 && vertex->properties[k].is_float)
            p[c] = static_cast<double>(static_cast<float>(p[c]));
        }
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, r, p);
        out.positions[r] = p;
      }
    }
  }
  return out;
}

void write_ply(Sink& out, const TriMesh& mesh, const LiveMesh& live, const WriteOptions& opt) {
  const bool colors = opt.vertex_colors != nullptr, quality = opt.vertex_quality != nullptr;
  out.text("ply\n");
  out.text(opt.binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n");
  out.text("comment written by meshsimp\n");
  out.text("element vertex " + std::to_string(live.vertices.size()) + "\n");
  out.text("property double x\nproperty double y\nproperty double z\n");
  if (colors) out.text("property uchar red\nproperty uchar green\nproperty uchar blue\n");
  if (quality) out.text("property float quality\n");
  out.text("element face " + std::to_string(live.faces.size()) + "\n");
  out.text("property list uchar int vertex_indices\nend_header\n");
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    if (opt.binary) {
      for (int c = 0; c < 3; ++c) out.le(p[c]);
      if (colors) out.put((*opt.vertex_colors)[v].data(), 3);
      if (quality) out.le((*opt.vertex_quality)[v]);
    } else {
      out.printf_line("%.17g %.17g %.17g", p[0], p[1], p[2]);
      if (colors) {
        const auto& c = (*opt.vertex_colors)[v];
        out.printf_line(" %d %d %d", c[0], c[1], c[2]);
      }
      if (quality) out.printf_line(" %.9g", static_cast<double>((*opt.vertex_quality)[v]));
      out.text("\n");
    }
  }
  for (const auto& t : live.faces) {
    if (opt.binary) {
      const unsigned char three = 3;
      out.put(&three, 1);
      for (int c = 0; c < 3; ++c) out.le(static_cast<std::int32_t>(t[c]));
    } else {
      out.printf_line("3 %d %d %d\n", t[0], t[1], t[2]);
    }
  }
}

}  // namespace meshsimp::io
