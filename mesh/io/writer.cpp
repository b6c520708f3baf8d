// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/writer.h"

#include <set>
#include <unordered_map>

#include "mesh/twin_vertices.h"

namespace meshsimp::io {

LiveMesh live_elements(const TriMesh& mesh) {
  LiveMesh live;
  std::vector<int> index(mesh.n_vertices(), -1);
  // Twins (mesh/twin_vertices.h) are written once, as their first live copy.
  const auto twin = twin_property(mesh);
  std::unordered_map<std::uint32_t, int> twin_index;
  for (std::size_t i = 0; i < mesh.n_vertices(); ++i) {
    const OpenMesh::VertexHandle vh(static_cast<int>(i));
    if (mesh.has_vertex_status() && mesh.status(vh).deleted()) continue;
    if (twin.is_valid() && mesh.property(twin, vh) != kNoTwin) {
      const auto [it, first] = twin_index.emplace(mesh.property(twin, vh), static_cast<int>(live.vertices.size()));
      index[i] = it->second;
      if (!first) continue;
    }
    index[i] = static_cast<int>(live.vertices.size());
    live.vertices.push_back(static_cast<int>(i));
  }
  // Merged twins may make a face degenerate or a duplicate of another
  // (the engine avoids both; this keeps any output a valid soup).
  std::set<std::array<int, 3>> twin_faces;
  for (std::size_t f = 0; f < mesh.n_faces(); ++f) {
    const OpenMesh::FaceHandle fh(static_cast<int>(f));
    if (mesh.has_face_status() && mesh.status(fh).deleted()) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto fv : mesh.fv_range(fh)) {
      if (k < 3) t[k] = index[fv.idx()];
      ++k;
    }
    if (k != 3 || t[0] < 0 || t[1] < 0 || t[2] < 0) continue;  // face on a deleted vertex: skip
    if (twin.is_valid()) {
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      std::array<int, 3> s = t;
      std::sort(s.begin(), s.end());
      if (!twin_faces.insert(s).second) continue;
    }
    live.faces.push_back(t);
  }
  return live;
}

Welded weld_copies(const LiveMesh& live, const MeshAttributes* attributes) {
  Welded w;
  const std::size_t n = live.vertices.size();
  w.position_of.resize(n);
  if (!attributes || !attributes->cut()) {
    for (std::size_t i = 0; i < n; ++i) w.position_of[i] = static_cast<int>(i);
    w.first = w.position_of;
    return w;
  }
  std::unordered_map<std::uint32_t, int> written;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [it, fresh] =
        written.try_emplace(attributes->position[live.vertices[i]], static_cast<int>(w.first.size()));
    if (fresh) w.first.push_back(static_cast<int>(i));
    w.position_of[i] = it->second;
  }
  return w;
}

void put_typed(Sink& out, const std::string& type, double value, bool binary) {
  value = clamp_to_type(type, value);
  if (!binary) {
    if (type == "float" || type == "float32")
      out.printf_line(" %.9g", value);
    else if (type == "double" || type == "float64")
      out.printf_line(" %.17g", value);
    else
      out.printf_line(" %.0f", value);
    return;
  }
  if (type == "uchar" || type == "uint8") out.le(static_cast<std::uint8_t>(value));
  else if (type == "char" || type == "int8") out.le(static_cast<std::int8_t>(value));
  else if (type == "ushort" || type == "uint16") out.le(static_cast<std::uint16_t>(value));
  else if (type == "short" || type == "int16") out.le(static_cast<std::int16_t>(value));
  else if (type == "uint" || type == "uint32") out.le(static_cast<std::uint32_t>(value));
  else if (type == "int" || type == "int32") out.le(static_cast<std::int32_t>(value));
  else if (type == "float" || type == "float32") out.le(static_cast<float>(value));
  else out.le(value);
}

}  // namespace meshsimp::io
