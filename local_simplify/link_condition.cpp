// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/link_condition.h"

#include <algorithm>
#include <vector>

namespace meshsimp {

using VH = TriMesh::VertexHandle;
using HH = TriMesh::HalfedgeHandle;

// The fewest edges an opposite vertex of the collapsed edge keeps: fewer
// folds two faces onto each other (interior) or leaves a dangling edge (boundary).
constexpr unsigned kMinInteriorValenceAfter = 3, kMinBoundaryValenceAfter = 2;

bool link_condition_ok(const TriMesh& mesh, HH h) {
  const VH v0 = mesh.from_vertex_handle(h), v1 = mesh.to_vertex_handle(h);
  const HH o = mesh.opposite_halfedge_handle(h);
  const bool edge_boundary = mesh.is_boundary(h) || mesh.is_boundary(o);
  if (!edge_boundary && mesh.is_boundary(v0) && mesh.is_boundary(v1)) return false;
  VH vl, vr;
  if (!mesh.is_boundary(h)) vl = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
  if (!mesh.is_boundary(o)) vr = mesh.to_vertex_handle(mesh.next_halfedge_handle(o));
  if (vl == vr) return false;
  // The collapse takes one edge from each opposite vertex. (Counted only as
  // far as the limit: these checks run at every evaluation.)
  auto valence_above = [&](VH w, unsigned limit) {
    unsigned n = 0;
    for (auto it = mesh.cvoh_iter(w); it.is_valid(); ++it)
      if (++n > limit) return true;
    return false;
  };
  for (VH w : {vl, vr})
    if (w.is_valid() && !valence_above(w, mesh.is_boundary(w) ? kMinBoundaryValenceAfter : kMinInteriorValenceAfter))
      return false;
  // Common neighbours of v0 and v1 must be exactly the opposite vertices;
  // v1's ring is read once into a flat list, not circulated again for every
  // neighbour of v0.
  thread_local std::vector<VH> ring1;
  ring1.clear();
  for (VH b : mesh.vv_range(v1)) ring1.push_back(b);
  for (VH a : mesh.vv_range(v0)) {
    if (a == v1 || a == vl || a == vr) continue;
    if (std::find(ring1.begin(), ring1.end(), a) != ring1.end()) return false;
  }
  return true;
}

Refusal link_refusal(const TriMesh& mesh, HH h) {
  const HH b = mesh.is_boundary(h) ? h : mesh.opposite_halfedge_handle(h);
  if (!mesh.is_boundary(b)) return Refusal::link_condition;
  const HH third = mesh.next_halfedge_handle(b);
  if (mesh.next_halfedge_handle(mesh.next_halfedge_handle(third)) != b) return Refusal::link_condition;
  // Not a lone triangle (its boundary is a 3-edge loop too): the last face of an island.
  const HH inside = mesh.opposite_halfedge_handle(b);
  const VH opposite = mesh.to_vertex_handle(mesh.next_halfedge_handle(inside));
  return opposite == mesh.to_vertex_handle(third) ? Refusal::link_condition : Refusal::hole_of_three;
}

}  // namespace meshsimp
