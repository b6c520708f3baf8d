// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/qem_cost.h"

#include "local_simplify/original_orientation.h"
#include "local_simplify/post_kernel_refusal.h"

namespace meshsimp {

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
  return folds_original(in_.mesh, in_.original, post, p);
}

}  // namespace meshsimp
