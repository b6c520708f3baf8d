// SPDX-License-Identifier: Apache-2.0
// Vertex kinds and which kind may collapse onto which (after meshoptimizer's
// simplifier, written anew for a halfedge mesh).
//
//   manifold  an interior vertex of a two-manifold fan
//   border    on a boundary loop of the halfedge mesh (a hole or an open edge)
//   seam      set by the caller (SimplifyOptions::vertex_kind): an attribute
//             seam, e.g. a UV or normal discontinuity the geometry does not see
//   twin      a copy of a non-manifold vertex (mesh/twin_vertices.h): the
//             reader cut one vertex of the file into several fans; all copies
//             stay at one position and are written as one vertex. Also, while
//             simplifying, a copy at a texture seam or material border
//             (local_simplify/simplify_attributes.h: the reader cut the mesh
//             there, one copy per side), written as one position with a
//             wedge per side
//   locked    never moves, never removed (SimplifyOptions::frozen: the borders
//             the out-of-core pipeline stitches along)
//
// kCanCollapse[from][to]: `from` is removed and its faces go to `to`.
//
//   from \ to   manifold border  seam  twin  locked
//   manifold       1       1      1     1     1     anything: `to` keeps its kind
//   border         1       1      0     1     1     along a boundary edge (the link
//                                                    condition refuses an interior edge
//                                                    between two border vertices); onto
//                                                    an interior vertex as before kinds
//                                                    (the two-sided error prices it)
//   seam           0       0      1     0     1     along the seam only
//   twin           1+      1+     0     1*    0     *as a group: every copy of `from`
//                                                    collapses onto a copy of `to` it
//                                                    shares an edge with, in one step
//                                                    +this copy only: it leaves its
//                                                    group (below)
//   locked         0       0      0     0     0
//
// A collapse onto a twin, seam or locked vertex keeps it where it is (no
// placement). Twins never move on their own, so the copies of one vertex stay
// at one position; a group collapses only when every copy has a partner, so
// the pieces a non-manifold vertex joins stay joined. A collapse onto a twin
// must not make it a neighbour of one of its own copies (the merged output
// would get a degenerate face).
//
// A copy leaving its group onto a plain neighbour takes its own fan there;
// the other copies stay, so the written vertex stays too (and the count of
// written vertices). Only where the copy's piece of the halfedge mesh holds
// another copy of the group (the pieces a vertex joins stay joined), never
// for a seam's side. Pinned copies stopped non-manifold scans far above
// their targets (dragon_vrip_res3 at 1%: 292 vertices for 230, 112 of them
// non-manifold; kind_rules.h). The written edges its fan shares with the
// other copies lose a page: a non-manifold edge may become manifold, a cut
// edge of two pages a border (more boundary loops, no new piece).
//
// Edge ties: faces on copies of the same two groups share one edge in the
// written file. A collapse with a twin at either end must keep every such
// tie around it (Refusal::last_shared_edge, kind_rules.h): pages held only
// by the collapsed edge would afterwards touch at one point, and the file
// would fall into more edge-connected pieces.
//
// A texture seam or material border is a border of the cut halfedge mesh on
// each side, so the link condition keeps a twin step along it: its copies
// collapse along the seam, both sides together (meshoptimizer's seam rule),
// and each side's faces keep their own texture coordinates. The `seam` kind
// (a caller's mark, not a cut) only collapses onto a seam or locked neighbour.
#pragma once

#include <cstdint>

namespace meshsimp {

enum class VertexKind : std::uint8_t { manifold, border, seam, twin, locked };
constexpr int kVertexKinds = 5;

bool can_collapse(VertexKind from, VertexKind to);
// Whether a collapse onto `to` keeps it in place (no placement optimisation).
inline bool keeps_position(VertexKind to) {
  return to == VertexKind::seam || to == VertexKind::twin || to == VertexKind::locked;
}
const char* vertex_kind_name(VertexKind kind);

}  // namespace meshsimp
