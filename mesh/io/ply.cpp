// SPDX-License-Identifier: Apache-2.0
// PLY: the structural check, which also decodes every record through the
// shared decoder (mesh/io/ply_decoder.h; the PLY soup is built from it, not
// by OpenMesh: see read_soup), and the writer.
#include "mesh/io/formats.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/ply_decoder.h"

namespace meshsimp::io {

// The vertex element's other scalars are carried, and the face element's
// `texcoord` list (per-corner texture coordinates, *corner_texcoord set)
// unless the vertices have texture coordinates; what is not is named.
// `carried`: the vertex property index of each attribute.
void describe_attributes(const ply::Header& header, MeshAttributes* a, std::vector<int>* carried,
                         bool* corner_texcoord) {
  bool unused = false;
  if (!corner_texcoord) corner_texcoord = &unused;
  const int texcoord = &unused == corner_texcoord ? -1 : ply::face_texcoord_list(header);
  *corner_texcoord = false;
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
        if (e == header.face && k == texcoord) {
          *corner_texcoord = true;
          continue;
        }
        a->dropped.push_back(element.name + " property '" + p.name + "'" +
                             (p.name == "texcoord" ? " (per-corner texture coordinates)" : ""));
      }
    }
    if (e != header.vertex && e != header.face && e != header.strips && element.count > 0)
      a->dropped.push_back("element '" + element.name + "' (" + std::to_string(element.count) + ")");
  }
  if (*corner_texcoord && a->has_texcoord()) {
    *corner_texcoord = false;  // one set of texture coordinates: the vertices'
    a->dropped.push_back("face property 'texcoord' (per-corner texture coordinates; the vertices have their own)");
  }
}

namespace {
// The attributes a file's header declares, read without its data.
MeshAttributes header_attributes(const std::string& path, bool* corner_texcoord) {
  ply::Input input(path);
  const ply::Header header = ply::read_header(path, input);
  MeshAttributes a;
  std::vector<int> carried;
  *corner_texcoord = false;
  describe_attributes(header, &a, &carried, corner_texcoord);
  return a;
}
}  // namespace

MeshAttributes ply_attribute_names(const std::string& path) {
  bool corner_texcoord = false;
  MeshAttributes a = header_attributes(path, &corner_texcoord);
  if (corner_texcoord) {  // the names the reader gives them (mesh/io/attribute_soup.h)
    a.vertex.push_back({"texture_u", "float", AttributeRole::tex_u, {}});
    a.vertex.push_back({"texture_v", "float", AttributeRole::tex_v, {}});
  }
  return a;
}

bool ply_has_corner_texcoords(const std::string& path) {
  bool corner_texcoord = false;
  header_attributes(path, &corner_texcoord);
  return corner_texcoord;
}

Precheck check_ply(const std::string& path, bool with_attributes) {
  ply::Input input(path);
  const ply::Header header = ply::read_header(path, input);
  Precheck out;
  out.have_faces = true;
  out.positions_are_float = header.positions_are_float;
  std::vector<int> carried;  // vertex property index of each attribute
  bool corner_texcoord = false;
  if (with_attributes) describe_attributes(header, &out.attributes, &carried, &corner_texcoord);
  ply::ValuesFn on_values;
  if (!carried.empty())
    on_values = [&](std::uint64_t, const std::vector<double>& values) {
      for (std::size_t i = 0; i < carried.size(); ++i) out.attributes.vertex[i].values.push_back(values[carried[i]]);
    };
  // Per-corner texture coordinates go the OBJ's way (Precheck::Obj: one
  // index per distinct (u, v), per corner; the reader cuts the mesh into
  // wedges there); a face whose list does not hold two per corner has none.
  ply::FaceValuesFn on_texcoord;
  std::vector<double> face_texcoord;
  std::map<std::pair<double, double>, int> uv_index;
  if (corner_texcoord) {
    out.obj.any = true;
    on_texcoord = [&](std::uint64_t, const std::vector<double>& t) { face_texcoord = t; };
  }
  // Grown as records arrive, not sized from the header: a compressed file's
  // counts are only as good as its records.
  out.trailing_bytes = ply::read_body(
      path, header, input, [&](std::uint64_t, const Vec3& p) { out.positions.push_back(p); },
      [&](std::uint64_t, const std::uint32_t* corners, std::size_t n) {
        out.starts.push_back(out.corners.size());
        out.corners.insert(out.corners.end(), corners, corners + n);
        if (!corner_texcoord) return;
        const bool whole = face_texcoord.size() == 2 * n;
        for (std::size_t c = 0; c < n; ++c) {
          int uv = -1;
          if (whole) {
            const auto [it, fresh] = uv_index.try_emplace({face_texcoord[2 * c], face_texcoord[2 * c + 1]},
                                                          static_cast<int>(out.obj.uvs.size()));
            if (fresh) out.obj.uvs.push_back({face_texcoord[2 * c], face_texcoord[2 * c + 1]});
            uv = it->second;
          }
          out.obj.corner_uv.push_back(uv);
          out.obj.corner_normal.push_back(-1);
        }
        out.obj.face_material.push_back(-1);
        face_texcoord.clear();  // a strip's triangles (after the faces) have none
      },
      on_values, on_texcoord).trailing_bytes;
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
