// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/qem_cost.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "distance/surface_index.h"
#include "local_simplify/original_orientation.h"
#include "local_simplify/post_kernel_refusal.h"

namespace meshsimp {

void QemCost::start(std::size_t, bool collapsed) {
  const TriMesh& mesh = in_.mesh;
  vertex_d2_.assign(mesh.n_vertices(), 0.0);  // every vertex lies on its own surface
  if (in_.options.reference || collapsed) {   // ... but maybe not on a given reference, or after collapses
    std::vector<TriMesh::VertexHandle> vertices(mesh.vertices_sbegin(), mesh.vertices_end());
    tbb::parallel_for(std::size_t(0), vertices.size(), [&](std::size_t i) {
      vertex_d2_[vertices[i].idx()] = in_.original.closest(mesh.point(vertices[i])).distance2;
    });
  }
}

Refusal QemCost::evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                          const std::vector<TriMesh::FaceHandle>&, bool, Vec3* p, Candidate* c) const {
  if (const Refusal why = post_kernel_refusal(in_.mesh, post, *p, in_.options.max_normal_angle_deg);
      why != Refusal::none)
    return why;
  const Quadric q = in_.quadrics[a.idx()] + in_.quadrics[b.idx()];
  c->cost = q(*p) - in_.quadrics[a.idx()](in_.mesh.point(a)) - in_.quadrics[b.idx()](in_.mesh.point(b));
  return Refusal::none;
}

bool QemCost::folds(const std::vector<PostFace>& post, const Vec3& p) const {
  // In core only (see CollapseCost::folds).
  return folds_or_turns_against_original(in_.mesh, in_.original, post, p, &vertex_d2_, !in_.options.reference);
}

void QemCost::before_collapse(const Candidate& c, const std::vector<PostFace>&,
                              const std::vector<TriMesh::FaceHandle>&) {
  total_ += c.cost;
  const TriMesh& mesh = in_.mesh;
  double hint = std::numeric_limits<double>::infinity();
  for (TriMesh::VertexHandle v : {mesh.from_vertex_handle(c.halfedge), mesh.to_vertex_handle(c.halfedge)})
    hint = std::min(hint, (c.position - mesh.point(v)).norm() + std::sqrt(vertex_d2_[v.idx()]));
  kept_d2_ = in_.original.closest(c.position, hint).distance2;
}

}  // namespace meshsimp
