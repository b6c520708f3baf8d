// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/collapse_kernel.h"

namespace meshsimp {

void collapse_kernel(const TriMesh& mesh, TriMesh::HalfedgeHandle h, std::vector<PostFace>& post,
                     std::vector<TriMesh::FaceHandle>& pre) {
  const TriMesh::VertexHandle v0 = mesh.from_vertex_handle(h), v1 = mesh.to_vertex_handle(h);
  post.clear();
  pre.clear();
  for (TriMesh::VertexHandle v : {v0, v1})
    for (TriMesh::FaceHandle f : mesh.vf_range(v)) {
      PostFace pf;
      pf.face = f;
      pf.moved = -1;
      bool has0 = false, has1 = false;
      auto fh = mesh.halfedge_handle(f);
      for (int k = 0; k < 3; ++k, fh = mesh.next_halfedge_handle(fh)) {
        const TriMesh::VertexHandle c = mesh.from_vertex_handle(fh);
        pf.corners[k] = c;
        pf.sides[k] = fh;
        if (c == v0) has0 = true, pf.moved = k;
        if (c == v1) has1 = true, pf.moved = k;
      }
      if (has0 && has1) {
        if (v == v0) pre.push_back(f);
        continue;
      }
      pre.push_back(f);
      post.push_back(pf);
    }
}

}  // namespace meshsimp
