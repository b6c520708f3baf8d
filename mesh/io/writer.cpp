// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/writer.h"

namespace meshsimp::io {

LiveMesh live_elements(const TriMesh& mesh) {
  LiveMesh live;
  std::vector<int> index(mesh.n_vertices(), -1);
  for (std::size_t i = 0; i < mesh.n_vertices(); ++i) {
    const OpenMesh::VertexHandle vh(static_cast<int>(i));
    if (mesh.has_vertex_status() && mesh.status(vh).deleted()) continue;
    index[i] = static_cast<int>(live.vertices.size());
    live.vertices.push_back(static_cast<int>(i));
  }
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
    live.faces.push_back(t);
  }
  return live;
}

}  // namespace meshsimp::io
