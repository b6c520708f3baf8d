// SPDX-License-Identifier: Apache-2.0
// STL, ASCII or binary: the structural check (OpenMesh parses the file after
// it) and the writer.
#include "mesh/io/formats.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp::io {

Precheck check_stl(const std::string& path, const std::string& bytes) {
  Precheck out;
  const std::size_t size = bytes.size();
  if (size >= 84) {
    const std::uint64_t n = read_raw<std::uint32_t>(bytes.data() + 80, !host_is_little_endian());
    if (84 + 50 * n == size) {
      out.binary = true;
      return out;
    }
  }
  std::size_t b = 0;
  while (b < size && is_space(bytes[b])) ++b;
  if (bytes.compare(b, 5, "solid") == 0 && bytes.find("facet", b) != std::string::npos) {
    // ASCII. OpenMesh's reader reads a non-number ("nan", "1,5") as 0, takes
    // the first three vertices of a longer facet and keeps a facet cut off by
    // the end of the file; check every vertex line and facet here.
    std::size_t pos = 0, line_no = 0, facet_line = 0, corners = 0;
    bool in_facet = false;
    while (pos < size) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = size;
      const std::vector<std::string> w = split_words(bytes.substr(pos, eol - pos));
      pos = eol + 1;
      ++line_no;
      if (w.empty()) continue;
      const std::string at = path + ": line " + std::to_string(line_no) + ": ";
      if (w[0] == "facet") {
        if (in_facet)
          throw InputError(at + "'facet' before the 'endfacet' of the facet at line " + std::to_string(facet_line));
        in_facet = true;
        facet_line = line_no;
        corners = 0;
      } else if (w[0] == "vertex") {
        Vec3 p;
        for (int c = 0; c < 3; ++c)
          if (c + 1 >= static_cast<int>(w.size()) || !token_to_double(w[c + 1], &p[c]))
            throw InputError(at + "vertex has no three numeric coordinates");
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
          throw InputError(at + "vertex has a non-finite coordinate " + describe_point(p));
        ++corners;
      } else if (w[0] == "endfacet") {
        if (!in_facet) throw InputError(at + "'endfacet' without 'facet'");
        if (corners > 3)
          throw InputError(at + "the facet at line " + std::to_string(facet_line) + " has " + std::to_string(corners) +
                           " vertices (STL facets are triangles)");
        in_facet = false;
        ++out.text_faces;  // OpenMesh drops facets with fewer than 3 vertices; read_mesh counts them
      }
    }
    if (in_facet)
      throw InputError(path + ": file is truncated: it ends inside the facet at line " + std::to_string(facet_line));
    return out;
  }
  if (size >= 84) {
    const std::uint64_t n = read_raw<std::uint32_t>(bytes.data() + 80, !host_is_little_endian());
    throw InputError(path + ": binary STL header declares " + std::to_string(n) + " triangles (" +
                     std::to_string(84 + 50 * n) + " bytes) but the file has " + std::to_string(size) + " bytes");
  }
  throw InputError(path + ": not an STL file (neither ASCII 'solid ... facet' nor a binary STL)");
}

void write_stl(Sink& out, const TriMesh& mesh, const LiveMesh& live, bool binary) {
  auto corner = [&](int written_index) { return mesh.point(OpenMesh::VertexHandle(live.vertices[written_index])); };
  if (binary) {
    char header[80] = {};
    std::snprintf(header, sizeof header, "binary STL written by meshsimp");
    out.put(header, 80);
    if (live.faces.size() > std::numeric_limits<std::uint32_t>::max())
      throw OutputError("too many triangles for binary STL");
    out.le(static_cast<std::uint32_t>(live.faces.size()));
  } else {
    out.text("solid meshsimp\n");
  }
  for (const auto& t : live.faces) {
    const Vec3 a = corner(t[0]), b = corner(t[1]), c = corner(t[2]);
    Vec3 n = OpenMesh::cross(b - a, c - a);
    const double len = n.norm();
    n = len > 0 ? n / len : Vec3(0, 0, 0);
    if (binary) {
      for (int k = 0; k < 3; ++k) out.le(static_cast<float>(n[k]));
      for (const Vec3& p : {a, b, c})
        for (int k = 0; k < 3; ++k) out.le(static_cast<float>(p[k]));
      out.le(static_cast<std::uint16_t>(0));
    } else {
      out.printf_line("  facet normal %.9g %.9g %.9g\n    outer loop\n", n[0], n[1], n[2]);
      for (const Vec3& p : {a, b, c})
        out.printf_line("      vertex %.9g %.9g %.9g\n", static_cast<double>(static_cast<float>(p[0])),
                        static_cast<double>(static_cast<float>(p[1])), static_cast<double>(static_cast<float>(p[2])));
      out.text("    endloop\n  endfacet\n");
    }
  }
  if (!binary) out.text("endsolid meshsimp\n");
}

}  // namespace meshsimp::io
