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

// The vertex element's other scalars are carried; what is not is named.
// `carried`: the vertex property index of each attribute.
void describe_attributes(const ply::Header& header, MeshAttributes* a, std::vector<int>* carried) {
  for (int e = 0; e < static_cast<int>(header.elements.size()); ++e) {
    const ply::Element& element = header.elements[e];
    for (int k = 0; k < static_cast<int>(element.properties.size()); ++k) {
      const ply::Property& p = element.properties[k];
      if (e == header.vertex) {
        if (k == header.x || k == header.y || k == header.z) continue;
        if (p.is_list) {
          a->dropped.push_back("vertex list property '" + p.name + "'");
          continue;
        }
        carried->push_back(k);
        a->vertex.push_back({p.name, p.type_name, attribute_role(p.name), {}});
      } else if (e == header.face || e == header.strips) {
        if (k == (e == header.face ? header.face_list : header.strip_list)) continue;
        a->dropped.push_back(element.name + " property '" + p.name + "'" +
                             (p.name == "texcoord" ? " (per-corner texture coordinates)" : ""));
      }
    }
    if (e != header.vertex && e != header.face && e != header.strips && element.count > 0)
      a->dropped.push_back("element '" + element.name + "' (" + std::to_string(element.count) + ")");
  }
}

MeshAttributes ply_attribute_names(const std::string& path) {
  ply::Input input(path);
  const ply::Header header = ply::read_header(path, input);
  MeshAttributes a;
  std::vector<int> carried;
  describe_attributes(header, &a, &carried);
  return a;
}

Precheck check_ply(const std::string& path, bool with_attributes) {
  ply::Input input(path);
  const ply::Header header = ply::read_header(path, input);
  Precheck out;
  out.have_faces = true;
  out.positions_are_float = header.positions_are_float;
  std::vector<int> carried;  // vertex property index of each attribute
  if (with_attributes) describe_attributes(header, &out.attributes, &carried);
  ply::ValuesFn on_values;
  if (!carried.empty())
    on_values = [&](std::uint64_t, const std::vector<double>& values) {
      for (std::size_t i = 0; i < carried.size(); ++i) out.attributes.vertex[i].values.push_back(values[carried[i]]);
    };
  // Grown as records arrive, not sized from the header: a compressed file's
  // counts are only as good as its records.
  out.trailing_bytes = ply::read_body(
      path, header, input, [&](std::uint64_t, const Vec3& p) { out.positions.push_back(p); },
      [&](std::uint64_t, const std::uint32_t* corners, std::size_t n) {
        out.starts.push_back(out.corners.size());
        out.corners.insert(out.corners.end(), corners, corners + n);
      },
      on_values).trailing_bytes;
  return out;
}

void write_ply(Sink& out, const TriMesh& mesh, const LiveMesh& live, const WriteOptions& opt) {
  const bool colors = opt.vertex_colors != nullptr, quality = opt.vertex_quality != nullptr;
  const MeshAttributes* a = opt.attributes && !opt.attributes->empty() ? opt.attributes : nullptr;
  // A cut mesh is written joined, its texture coordinates per face corner
  // (MeshLab's `texcoord` face list); the other properties per position,
  // from its first copy.
  const Welded welded = weld_copies(live, a);
  const bool corner_uv = a && a->cut() && a->has_texcoord();
  const int tex_u = a ? a->find(AttributeRole::tex_u) : -1, tex_v = a ? a->find(AttributeRole::tex_v) : -1;
  const char* coordinate = opt.float_positions ? "float" : "double";
  out.text("ply\n");
  out.text(opt.binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n");
  out.text("comment written by meshsimp\n");
  out.text("element vertex " + std::to_string(welded.first.size()) + "\n");
  out.text(std::string("property ") + coordinate + " x\nproperty " + coordinate + " y\nproperty " + coordinate + " z\n");
  if (colors) out.text("property uchar red\nproperty uchar green\nproperty uchar blue\n");
  if (quality) out.text("property float quality\n");
  if (a)
    for (const VertexProperty& p : a->vertex)
      if (!(corner_uv && (p.role == AttributeRole::tex_u || p.role == AttributeRole::tex_v)))
        out.text("property " + p.type + " " + p.name + "\n");
  out.text("element face " + std::to_string(live.faces.size()) + "\n");
  out.text("property list uchar int vertex_indices\n");
  if (corner_uv) out.text("property list uchar float texcoord\n");
  out.text("end_header\n");
  for (const int first : welded.first) {
    const int v = live.vertices[first];
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    if (opt.binary) {
      for (int c = 0; c < 3; ++c) opt.float_positions ? out.le(static_cast<float>(p[c])) : out.le(p[c]);
      if (colors) out.put((*opt.vertex_colors)[v].data(), 3);
      if (quality) out.le((*opt.vertex_quality)[v]);
    } else {
      if (opt.float_positions)
        out.printf_line("%.9g %.9g %.9g", static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
      else
        out.printf_line("%.17g %.17g %.17g", p[0], p[1], p[2]);
      if (colors) {
        const auto& c = (*opt.vertex_colors)[v];
        out.printf_line(" %d %d %d", c[0], c[1], c[2]);
      }
      if (quality) out.printf_line(" %.9g", static_cast<double>((*opt.vertex_quality)[v]));
    }
    if (a)
      for (const VertexProperty& prop : a->vertex)
        if (!(corner_uv && (prop.role == AttributeRole::tex_u || prop.role == AttributeRole::tex_v)))
          put_typed(out, prop.type, prop.values[v], opt.binary);
    if (!opt.binary) out.text("\n");
  }
  for (const auto& t : live.faces) {
    if (opt.binary) {
      const unsigned char three = 3;
      out.put(&three, 1);
      for (int c = 0; c < 3; ++c) out.le(static_cast<std::int32_t>(welded.position_of[t[c]]));
    } else {
      out.printf_line("3 %d %d %d", welded.position_of[t[0]], welded.position_of[t[1]], welded.position_of[t[2]]);
    }
    if (corner_uv) {
      if (opt.binary) {
        const unsigned char six = 6;
        out.put(&six, 1);
      } else {
        out.text(" 6");
      }
      for (int c = 0; c < 3; ++c) {
        const int v = live.vertices[t[c]];
        put_typed(out, "float", a->vertex[tex_u].values[v], opt.binary);
        put_typed(out, "float", a->vertex[tex_v].values[v], opt.binary);
      }
    }
    if (!opt.binary) out.text("\n");
  }
}

}  // namespace meshsimp::io
