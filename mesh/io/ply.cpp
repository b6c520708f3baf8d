// SPDX-License-Identifier: Apache-2.0
// PLY: the structural check, which also decodes every record through the
// shared decoder (mesh/io/ply_decoder.h; the PLY soup is built from it, not
// by OpenMesh: see read_soup), and the writer.
#include "mesh/io/formats.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/ply_decoder.h"

namespace meshsimp::io {

Precheck check_ply(const std::string& path) {
  ply::Input input(path);
  const ply::Header header = ply::read_header(path, input);
  Precheck out;
  out.have_faces = true;
  out.positions_are_float = header.positions_are_float;
  // Grown as records arrive, not sized from the header: a compressed file's
  // counts are only as good as its records.
  ply::read_body(
      path, header, input, [&](std::uint64_t, const Vec3& p) { out.positions.push_back(p); },
      [&](std::uint64_t, const std::uint32_t* corners, std::size_t n) {
        out.starts.push_back(out.corners.size());
        out.corners.insert(out.corners.end(), corners, corners + n);
      });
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
