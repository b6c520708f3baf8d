// SPDX-License-Identifier: Apache-2.0
// OBJ: the structural check (OpenMesh parses the file after it) and the writer.
#include "mesh/io/formats.h"

#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"

namespace meshsimp::io {

Precheck check_obj(const std::string& path, const std::string& bytes) {
  Precheck out;
  std::size_t pos = 0, line_no = 0;
  // Largest positive vertex index of any face and its line: checked once the
  // vertex count is known (OpenMesh accepts faces before their vertices).
  std::uint64_t max_index = 0;
  std::size_t max_index_line = 0;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::size_t b = pos;
    pos = eol + 1;
    ++line_no;
    // The keyword ends at any white space, as OpenMesh's `stream >> keyword`
    // sees it: "f\r1 2 3" is a face to OpenMesh, and one it asserts on when
    // its corners do not parse, so every such line must be checked here.
    const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (b < eol && space(bytes[b])) ++b;
    std::size_t k = b;
    while (k < eol && !space(bytes[k])) ++k;
    if (k - b == 6 && lowercase(bytes.substr(b, 6)) == "mtllib") out.material_libraries.push_back(b);
    if (k - b != 1) continue;
    if (bytes[b] == 'f') {
      ++out.text_faces;
      // Each corner is v, v/vt, v//vn or v/vt/vn; v counts from 1, or back
      // from the last vertex read when negative. OpenMesh turns indices that
      // do not parse or overflow into other vertices; refuse them here.
      for (const std::string& corner : split_words(bytes.substr(b + 1, eol - b - 1))) {
        const std::string v = corner.substr(0, corner.find('/'));
        const bool negative = !v.empty() && v[0] == '-';
        std::uint64_t index = 0;
        const std::string at =
            path + ": line " + std::to_string(line_no) + ": face corner '" + shown_token(corner) + "'";
        if (!token_to_u64(negative ? v.substr(1) : v, &index)) throw InputError(at + " is not a vertex index");
        if (index == 0) throw InputError(at + ": vertex index 0 (OBJ indices count from 1)");
        if (negative && index > out.positions.size())
          throw InputError(at + " refers back " + std::to_string(index) + " vertices but only " +
                           std::to_string(out.positions.size()) + " precede it");
        if (!negative && index > max_index) {
          max_index = index;
          max_index_line = line_no;
        }
      }
    } else if (bytes[b] == 'v') {
      const std::vector<std::string> w = split_words(bytes.substr(b + 1, eol - b - 1));
      Vec3 p;
      for (int c = 0; c < 3; ++c)
        if (c >= static_cast<int>(w.size()) || !token_to_double(w[c], &p[c]))
          throw InputError(path + ": line " + std::to_string(line_no) + ": vertex " +
                           std::to_string(out.positions.size()) +
                           " (counting from 0) has no three numeric coordinates");
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw_non_finite(path, out.positions.size(), p);
      out.positions.push_back(p);
    }
  }
  if (max_index > out.positions.size())
    throw InputError(path + ": line " + std::to_string(max_index_line) + ": face refers to vertex " +
                     std::to_string(max_index - 1) + " (counting from 0; " + std::to_string(max_index) +
                     " in the file) but the file has only " + std::to_string(out.positions.size()) + " vertices");
  return out;
}

void write_obj(Sink& out, const TriMesh& mesh, const LiveMesh& live) {
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
  }
  for (const auto& t : live.faces) out.printf_line("f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
}

}  // namespace meshsimp::io
