// SPDX-License-Identifier: Apache-2.0
// OFF: the structural check, which also decodes every record (ASCII OFF is
// not handed to OpenMesh: see the end of check_off), and the writer.
#include "mesh/io/formats.h"

#include <cmath>
#include <string>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp::io {

Precheck check_off(const std::string& path, const std::string& bytes) {
  // Content lines with comments stripped.
  std::size_t pos = 0;
  auto next_line = [&](std::vector<std::string>* words) {
    while (pos < bytes.size()) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = bytes.size();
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
  std::vector<std::string> counts(w.begin() + 1, w.end());
  const bool binary = !counts.empty() && counts[0] == "BINARY";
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
  if (counts.empty() && !next_line(&counts)) throw InputError(path + ": OFF header has no vertex/face counts");
  std::uint64_t nv = 0, nf = 0;
  if (counts.size() < 2 || !token_to_u64(counts[0], &nv) || !token_to_u64(counts[1], &nf))
    throw InputError(path + ": OFF header has no valid vertex and face counts");
  const std::uint64_t body = bytes.size() - pos;
  // Each vertex line holds at least three numbers ("0 0 0\n"), each face line
  // at least its corner count.
  if (saturating_add(saturating_mul(nv, 6), saturating_mul(nf, 2)) > body + 1)
    throw InputError(path + ": header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                     " faces but the file has only " + std::to_string(body) + " bytes after the header");
  Precheck out;
  out.positions.resize(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    if (!next_line(&w))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nv) + " vertices, found " +
                       std::to_string(i));
    Vec3 p;
    for (int c = 0; c < 3; ++c)
      if (c >= static_cast<int>(w.size()) || !token_to_double(w[c], &p[c]))
        throw InputError(path + ": vertex " + std::to_string(i) +
                         " (counting from 0) has no three numeric coordinates");
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
    out.positions[i] = p;
  }
  for (std::uint64_t i = 0; i < nf; ++i) {
    if (!next_line(&w))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nf) + " faces, found " +
                       std::to_string(i));
    std::uint64_t n = 0;
    if (!token_to_u64(w[0], &n))
      throw InputError(path + ": face " + std::to_string(i) + ": '" + w[0] + "' is not a corner count");
    if (n + 1 > w.size())
      throw InputError(path + ": face " + std::to_string(i) + " declares " + std::to_string(n) + " corners but lists " +
                       std::to_string(w.size() - 1));
    out.starts.push_back(out.corners.size());
    for (std::uint64_t j = 1; j <= n; ++j) {
      if (w[j][0] == '-')
        throw InputError(path + ": face " + std::to_string(i) + " has a negative vertex index " + w[j]);
      std::uint64_t index = 0;
      if (!token_to_u64(w[j], &index))
        throw InputError(path + ": face " + std::to_string(i) + ": vertex index '" + w[j] + "' is not an integer");
      if (index >= nv)
        throw InputError(path + ": face " + std::to_string(i) + " (counting from 0) refers to vertex " + w[j] +
                         " but the file has only " + std::to_string(nv) + " vertices");
      out.corners.push_back(static_cast<int>(index));
    }
  }
  // ASCII OFF: the soup is built from this pass, not by OpenMesh, whose
  // reader reads tokens across lines and can take a colour or a stray number
  // for a corner count (a fuzzed COFF made it allocate 256 MB).
  out.have_faces = true;
  return out;
}

void write_off(Sink& out, const TriMesh& mesh, const LiveMesh& live) {
  out.printf_line("OFF\n%zu %zu 0\n", live.vertices.size(), live.faces.size());
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("%.17g %.17g %.17g\n", p[0], p[1], p[2]);
  }
  for (const auto& t : live.faces) out.printf_line("3 %d %d %d\n", t[0], t[1], t[2]);
}

}  // namespace meshsimp::io
