// SPDX-License-Identifier: Apache-2.0
// The vertex-kind rules of the engine (simplify.h, "Vertex kinds"; the kinds
// and their table in vertex_kind.h): which endpoint of an edge may be
// removed, what a collapse with a frozen or twin end must keep (no edge
// between frozen vertices, no copy joined to its own twin, every edge tie of
// the written mesh, the written mesh's link condition), and the twin groups
// themselves (members, live copies, the copies the written file merges away).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "local_simplify/simplify.h"
#include "local_simplify/vertex_kind.h"
#include "mesh/triangle_mesh.h"
#include "mesh/twin_vertices.h"

namespace meshsimp {

class KindRules {
 public:
  // Frozen vertices and kinds the options give (frozen, vertex_kind: seam,
  // locked) and the reader's twins (mesh/twin_vertices.h). Throws
  // OptionError when vertex_kind has the wrong size.
  KindRules(const TriMesh& mesh, const SimplifyOptions& options);

  // Whether any seam or twin is known: without, the engine's plain rules
  // (frozen ends only) decide.
  bool active() const { return active_; }
  VertexKind kind(TriMesh::VertexHandle v) const;
  bool any_frozen() const { return !frozen_.empty(); }
  bool frozen(TriMesh::VertexHandle v) const { return !frozen_.empty() && frozen_[v.idx()]; }

  // Twin groups: v's group (kNoTwin if none), a group's members (deleted
  // ones included), the copies beyond the first of every live group.
  bool has_twins() const { return !twin_.empty(); }
  std::uint32_t group(TriMesh::VertexHandle v) const { return twin_.empty() ? kNoTwin : twin_[v.idx()]; }
  const std::vector<TriMesh::VertexHandle>& members(std::uint32_t group) const { return members_.at(group); }
  std::size_t extra_copies() const { return extra_; }
  // A vertex as written: its twin group, or itself.
  std::uint64_t merged_key(TriMesh::VertexHandle v) const;
  // v was deleted by a collapse.
  void count_removed(TriMesh::VertexHandle v);

  // Which way edge e may collapse: `halfedge` (its from-vertex is removed),
  // and which ends must stay where they are (keep_a, keep_b for the ends of
  // e's halfedge 0). The kind table picks halfedge 0 unless only halfedge 1
  // may; without kinds, a frozen end is kept and the link condition decides.
  struct Direction {
    TriMesh::HalfedgeHandle halfedge;
    bool keep_a = false, keep_b = false;
  };
  // Refusal::none, or why neither direction may.
  Refusal direction(TriMesh::EdgeHandle e, const std::function<bool(TriMesh::HalfedgeHandle)>& group_steps_ok,
                    Direction* d) const;
  // Every rule that decides whether h (from -> to) may collapse, the
  // topology's included (link_condition.h); group_steps_ok(h) says whether
  // every other copy of a twin `from` has a step (the engine's geometry).
  Refusal refusal(TriMesh::HalfedgeHandle h, const std::function<bool(TriMesh::HalfedgeHandle)>& group_steps_ok) const;
  // h moves a whole twin group onto another (commit_group), or takes one
  // end's copy only (a twin leaving its group onto a plain neighbour).
  bool group_collapse(TriMesh::HalfedgeHandle h) const {
    return active_ && kind(mesh_.from_vertex_handle(h)) == VertexKind::twin &&
           kind(mesh_.to_vertex_handle(h)) == VertexKind::twin;
  }
  // Collapsing into a frozen `to` would join it by a new edge to another frozen vertex.
  bool joins_frozen(TriMesh::HalfedgeHandle h) const;
  // Collapsing into the twin `to` would make it a neighbour of its own copy.
  bool joins_twin(TriMesh::HalfedgeHandle h) const;
  // Whether the collapse keeps every edge tie of the written mesh around it.
  bool keeps_edge_ties(TriMesh::HalfedgeHandle h) const;
  // The rules of a collapse with a twin end whose inputs other collapses
  // change (the group's live copies, their faces): a copy leaving its group,
  // the edge ties. Refusal::none when neither end is a twin.
  Refusal twin_end_refusal(TriMesh::HalfedgeHandle h) const;
  // SimplifyOptions::twins_join_manifold: the written mesh's link condition.
  bool merged_link_ok(TriMesh::HalfedgeHandle h) const;

 private:
  const TriMesh& mesh_;
  const bool twins_join_manifold_;
  bool active_ = false;
  std::vector<std::uint8_t> frozen_, seam_;
  // Twins: group id per vertex, each group's members and live count.
  std::vector<std::uint32_t> twin_;
  std::unordered_map<std::uint32_t, std::vector<TriMesh::VertexHandle>> members_;
  std::unordered_map<std::uint32_t, std::uint32_t> live_;
  std::size_t extra_ = 0;
  // Per vertex: its piece, the part of the halfedge mesh it is joined to by
  // edges (collapses never split a piece; twins join pieces).
  std::vector<std::uint32_t> piece_;
};

}  // namespace meshsimp
