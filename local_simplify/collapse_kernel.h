// SPDX-License-Identifier: Apache-2.0
// The kernel of an edge collapse from -> to (from is removed, to moves to the
// new position p): the pre-kernel, every face touching either end, and the
// post-kernel, those faces that survive, each with the corner that moves to p.
// Every cost, placement and validity rule of the engine (simplify.cpp) reads
// a collapse through it. Also what an evaluation yields (Candidate) and the
// engine's work counters (SimplifyResult::Work), shared by those units.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "local_simplify/simplify.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

// A face of the post-kernel: an existing face with one corner moved to the
// new position. `moved` is the corner (0..2) that moves.
struct PostFace {
  TriMesh::FaceHandle face;
  std::array<TriMesh::VertexHandle, 3> corners;
  std::array<TriMesh::HalfedgeHandle, 3> sides;  // sides[k] runs from corner k to corner k + 1
  int moved = -1;
};

// pre: every face touching from(h) or to(h). post: those not containing
// both, with the corner at either end marked as moved.
void collapse_kernel(const TriMesh& mesh, TriMesh::HalfedgeHandle h, std::vector<PostFace>& post,
                     std::vector<TriMesh::FaceHandle>& pre);

inline Vec3 corner_position(const TriMesh& mesh, const PostFace& f, int k, const Vec3& p) {
  return k == f.moved ? p : mesh.point(f.corners[k]);
}
inline std::array<Vec3, 3> corner_positions(const TriMesh& mesh, const PostFace& f, const Vec3& p) {
  return {corner_position(mesh, f, 0, p), corner_position(mesh, f, 1, p), corner_position(mesh, f, 2, p)};
}
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return OpenMesh::cross(b - a, c - a); }

// One evaluated collapse: valid, or the rule that refused it.
struct Candidate {
  bool valid = false;
  Refusal refusal = Refusal::link_condition;  // why not, when !valid
  TriMesh::HalfedgeHandle halfedge;           // collapse from -> to (from is removed)
  Vec3 position{0, 0, 0};
  double position_d2 = 0;  // squared distance of `position` to the original (distance costs)
  double cost = 0;
  double attribute_cost = 0;  // the part of cost from the attributes (attribute_cost.h)
  // The cost's parts, for the running RMS estimate (CollapseCost::rms_after).
  double delta_forward = 0, delta_reverse = 0, delta_area = 0;
};

// SimplifyResult::Work, counted while evaluations run in parallel.
struct WorkCounters {
  std::atomic<std::uint64_t> evaluations{0}, kernels{0}, kernel_faces{0}, reverse_pairs{0};
};

}  // namespace meshsimp
