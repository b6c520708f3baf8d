// SPDX-License-Identifier: Apache-2.0
#include "stitch/stitch.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace meshsimp {

MeshPiece stitch_pieces(std::size_t count, const std::function<MeshPiece(std::size_t)>& load) {
  // Pass over the pieces once, keeping faces as global ids; vertices go into
  // a map so seam vertices merge.
  struct Vertex {
    double p[3];
    std::uint8_t frozen;
    std::uint64_t position;  // a cut job's wedge fields
    std::uint8_t wedge;
  };
  bool cut = false;
  std::unordered_map<std::uint64_t, Vertex> vertices;
  std::vector<std::uint64_t> faces;  // global ids, 3 per face
  for (std::size_t r = 0; r < count; ++r) {
    const MeshPiece piece = load(r);
    for (std::size_t i = 0; i < piece.vertex_count(); ++i) {
      cut = !piece.position.empty();
      const Vertex v{{piece.positions[3 * i], piece.positions[3 * i + 1], piece.positions[3 * i + 2]},
                     piece.frozen[i],
                     cut ? piece.position[i] : 0,
                     cut ? piece.wedge[i] : std::uint8_t(0)};
      auto [it, inserted] = vertices.emplace(piece.ids[i], v);
      if (!inserted) {
        if (it->second.p[0] != v.p[0] || it->second.p[1] != v.p[1] || it->second.p[2] != v.p[2])
          throw std::logic_error("stitch: vertex " + std::to_string(piece.ids[i]) +
                                 " has different positions in two regions (it should have been frozen)");
        it->second.frozen = 1;  // in two results: a seam vertex
      }
    }
    for (std::uint32_t v : piece.triangles) faces.push_back(piece.ids[v]);
  }
  std::vector<std::uint64_t> ids;
  ids.reserve(vertices.size());
  for (const auto& kv : vertices) ids.push_back(kv.first);
  std::sort(ids.begin(), ids.end());
  MeshPiece out;
  out.ids = ids;
  out.positions.reserve(3 * ids.size());
  out.frozen.reserve(ids.size());
  for (std::uint64_t id : ids) {
    const Vertex& v = vertices.at(id);
    out.positions.insert(out.positions.end(), {v.p[0], v.p[1], v.p[2]});
    out.frozen.push_back(v.frozen);
    if (cut) out.position.push_back(v.position), out.wedge.push_back(v.wedge);
  }
  vertices.clear();
  out.triangles.reserve(faces.size());
  for (std::uint64_t id : faces)
    out.triangles.push_back(static_cast<std::uint32_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin()));
  out.stats = {{"regions", count}, {"vertices", out.vertex_count()}, {"faces", out.face_count()}};
  return out;
}

}  // namespace meshsimp
