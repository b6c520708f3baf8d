// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/kind_rules.h"

#include <algorithm>
#include <array>
#include <tuple>

#include "local_simplify/link_condition.h"
#include "mesh/errors.h"

namespace meshsimp {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;

// A twin group's key in merged_key: above every vertex index (32 bits).
constexpr std::uint64_t kTwinGroupKey = std::uint64_t(1) << 32;

std::uint64_t KindRules::merged_key(VH v) const {
  const std::uint32_t g = twin_.empty() ? kNoTwin : twin_[v.idx()];
  return g != kNoTwin ? kTwinGroupKey | g : static_cast<std::uint64_t>(v.idx());
}

void KindRules::count_removed(VH v) {
  if (twin_.empty() || twin_[v.idx()] == kNoTwin) return;
  if (--live_[twin_[v.idx()]] >= 1) --extra_;
}

// Collapsing v0 into a frozen v1 must not create an edge between v1 and
// another frozen vertex: frozen vertices are the borders the pieces are
// stitched along, and a piece on the far side may hold that edge already
// (the border zigzags through faces), which would give the stitched mesh an
// edge with four faces. The link condition leaves vl and vr as the only
// common neighbours, already joined to v1.
bool KindRules::joins_frozen(HH h) const {
  const VH v0 = mesh_.from_vertex_handle(h), v1 = mesh_.to_vertex_handle(h);
  const HH o = mesh_.opposite_halfedge_handle(h);
  const VH vl = mesh_.is_boundary(h) ? VH() : mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
  const VH vr = mesh_.is_boundary(o) ? VH() : mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o));
  for (VH w : mesh_.vv_range(v0))
    if (w != v1 && w != vl && w != vr && frozen_[w.idx()]) return true;
  return false;
}

VertexKind KindRules::kind(VH v) const {
  if (!frozen_.empty() && frozen_[v.idx()]) return VertexKind::locked;
  if (!twin_.empty() && twin_[v.idx()] != kNoTwin && live_.at(twin_[v.idx()]) >= 2) return VertexKind::twin;
  if (!seam_.empty() && seam_[v.idx()]) return VertexKind::seam;
  return mesh_.is_boundary(v) ? VertexKind::border : VertexKind::manifold;
}

KindRules::KindRules(const TriMesh& mesh, const SimplifyOptions& options)
    : mesh_(mesh), twins_join_manifold_(options.twins_join_manifold), frozen_(options.frozen) {
  const std::size_t n = mesh_.n_vertices();
  if (!options.vertex_kind.empty()) {
    if (options.vertex_kind.size() != n)
      throw OptionError("vertex kinds have " + std::to_string(options.vertex_kind.size()) + " entries for " +
                        std::to_string(n) + " vertices");
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<VertexKind>(options.vertex_kind[i]);
      if (k == VertexKind::seam) seam_.resize(n, 0), seam_[i] = 1;
      if (k == VertexKind::locked) frozen_.resize(n, 0), frozen_[i] = 1;
    }
  }
  const auto twin = twin_property(mesh_);
  if (twin.is_valid()) {
    twin_.assign(n, kNoTwin);
    for (VH v : mesh_.vertices()) {
      const std::uint32_t g = mesh_.property(twin, v);
      if (g == kNoTwin) continue;
      twin_[v.idx()] = g;
      members_[g].push_back(v);
    }
    for (const auto& [g, members] : members_) {
      live_[g] = static_cast<std::uint32_t>(members.size());
      extra_ += members.size() - 1;
    }
    if (members_.empty()) twin_.clear();
  }
  if (!twin_.empty()) {
    piece_.resize(n);
    for (std::size_t i = 0; i < n; ++i) piece_[i] = static_cast<std::uint32_t>(i);
    auto root = [this](std::uint32_t x) {
      while (piece_[x] != x) x = piece_[x] = piece_[piece_[x]];
      return x;
    };
    for (EH e : mesh_.edges()) {
      const std::uint32_t a = root(mesh_.from_vertex_handle(mesh_.halfedge_handle(e, 0)).idx()),
                          b = root(mesh_.to_vertex_handle(mesh_.halfedge_handle(e, 0)).idx());
      if (a != b) piece_[std::max(a, b)] = std::min(a, b);
    }
    for (std::size_t i = 0; i < n; ++i) piece_[i] = root(static_cast<std::uint32_t>(i));
  }
  active_ = !seam_.empty() || !twin_.empty();
}

Refusal KindRules::direction(EH e, const std::function<bool(HH)>& group_steps_ok, Direction* d) const {
  const HH h0 = mesh_.halfedge_handle(e, 0), h1 = mesh_.halfedge_handle(e, 1);
  const VH a = mesh_.from_vertex_handle(h0), b = mesh_.to_vertex_handle(h0);
  const bool frozen_a = frozen(a), frozen_b = frozen(b);
  if (frozen_a && frozen_b) return Refusal::frozen;
  d->keep_a = frozen_a, d->keep_b = frozen_b;
  if (active_) {
    const Refusal why0 = refusal(h0, group_steps_ok);
    const Refusal why1 = why0 == Refusal::none ? Refusal::none : refusal(h1, group_steps_ok);
    if (why0 != Refusal::none && why1 != Refusal::none)
      return why0 == Refusal::vertex_kind || why0 == Refusal::frozen ? why1 : why0;
    d->halfedge = why0 == Refusal::none ? h0 : h1;
    const VH kept = mesh_.to_vertex_handle(d->halfedge);
    d->keep_a = kept == a && keeps_position(kind(a));
    d->keep_b = kept == b && keeps_position(kind(b));
    return Refusal::none;
  }
  if (frozen_a)
    d->halfedge = link_condition_ok(mesh_, h1) ? h1 : HH();
  else if (frozen_b)
    d->halfedge = link_condition_ok(mesh_, h0) ? h0 : HH();
  else
    d->halfedge = link_condition_ok(mesh_, h0) ? h0 : (link_condition_ok(mesh_, h1) ? h1 : HH());
  if (!d->halfedge.is_valid()) return link_refusal(mesh_, h0);
  if ((frozen_a || frozen_b) && joins_frozen(d->halfedge)) return Refusal::frozen_border;
  return Refusal::none;
}

Refusal KindRules::refusal(HH h, const std::function<bool(HH)>& group_steps_ok) const {
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  const VertexKind kf = kind(from), kt = kind(to);
  if (kf == VertexKind::locked && kt == VertexKind::locked) return Refusal::frozen;
  if (!can_collapse(kf, kt)) return Refusal::vertex_kind;
  if (kf == VertexKind::twin && twin_[from.idx()] == twin_[to.idx()]) return Refusal::vertex_kind;
  if (!link_condition_ok(mesh_, h)) return link_refusal(mesh_, h);
  if (kt == VertexKind::locked && joins_frozen(h)) return Refusal::frozen_border;
  if (kt == VertexKind::twin && joins_twin(h)) return Refusal::vertex_kind;
  if (kf == VertexKind::twin && kt == VertexKind::twin && !group_steps_ok(h)) return Refusal::vertex_kind;
  if (const Refusal why = twin_end_refusal(h); why != Refusal::none) return why;
  if (!merged_link_ok(h)) return Refusal::link_condition;
  return Refusal::none;
}

// A copy leaving its group (a twin onto a plain neighbour): not a seam's
// side (the seam would open), and only where its piece of the halfedge mesh
// keeps another copy, so every piece still meets the vertex (two solids
// sharing a corner stay joined). Its fan's written edges may lose a page.
Refusal KindRules::twin_end_refusal(HH h) const {
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  const VertexKind kf = kind(from), kt = kind(to);
  if (kf != VertexKind::twin && kt != VertexKind::twin) return Refusal::none;
  if (kf == VertexKind::twin && kt != VertexKind::twin) {
    if (twins_join_manifold_) return Refusal::vertex_kind;
    bool piece_keeps_copy = false;
    for (VH m : members_.at(twin_[from.idx()]))
      piece_keeps_copy |= m != from && !mesh_.status(m).deleted() && piece_[m.idx()] == piece_[from.idx()];
    if (!piece_keeps_copy) return Refusal::vertex_kind;
  }
  return keeps_edge_ties(h) ? Refusal::none : Refusal::last_shared_edge;
}

// Whether collapsing h keeps every edge tie of the written (merged) mesh
// around it. With twins, faces that share a merged edge (the copies' edges
// between the same two groups) are joined in the written file even when the
// halfedge mesh holds them apart; a collapse deletes the faces on the merged
// edge from-to, and pages joined only through them would afterwards touch
// at a point: more edge-connected pieces in the file (dragon_vrip_res3 at
// 2%: 6 against the input's 2). So, over the faces around every copy of
// `from` and `to`: faces joined across a merged edge through from or to
// before must still be joined after (across a merged edge through to, or
// by lying in one piece of the halfedge mesh, which collapses never split).
// Local, so it may refuse faces that are also joined far away. Also no new
// written edge whose two faces run the same way (a moved fan meeting a face
// of the other orientation: `meshsimp check`'s inconsistent edges).
bool KindRules::keeps_edge_ties(HH h) const {
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  // A merged vertex: its twin group, or the vertex itself (not a twin).
  const auto key = [this](VH v) { return merged_key(v); };
  const std::uint64_t kf = key(from), kt = key(to);
  const bool group_move = kind(from) == VertexKind::twin && kind(to) == VertexKind::twin;
  thread_local std::vector<FH> faces;
  faces.clear();
  for (VH end : {from, to}) {
    const std::uint32_t g = twin_[end.idx()];
    if (g == kNoTwin) {
      for (FH f : mesh_.vf_range(end)) faces.push_back(f);
      continue;
    }
    for (VH m : members_.at(g))
      if (!mesh_.status(m).deleted())
        for (FH f : mesh_.vf_range(m)) faces.push_back(f);
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  const std::size_t n = faces.size();
  // (merged edge, face) for every edge through from or to, before and after.
  struct Use {
    std::uint64_t lo, hi;
    std::uint32_t face;
    bool forward;  // the face runs lo -> hi
    bool operator<(const Use& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
  };
  thread_local std::vector<Use> before, after;
  thread_local std::vector<std::uint8_t> survives;
  before.clear(), after.clear();
  survives.assign(n, 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    std::array<std::uint64_t, 3> k;
    int j = 0;
    for (VH v : mesh_.fv_range(faces[i])) k[j++] = key(v);
    // A copy leaving its group moves its own faces only; the group's other
    // copies stay where they are, the written vertex kf with them.
    bool moves = group_move;
    for (VH v : mesh_.fv_range(faces[i])) moves = moves || v == from;
    std::array<std::uint64_t, 3> moved = k;
    for (auto& x : moved)
      if (moves && x == kf) x = kt;
    if (moved[0] == moved[1] || moved[1] == moved[2] || moved[0] == moved[2]) survives[i] = 0;
    for (int c = 0; c < 3; ++c) {
      const std::uint64_t a = k[c], b = k[(c + 1) % 3];
      if (a == kf || a == kt || b == kf || b == kt) before.push_back({std::min(a, b), std::max(a, b), i, a < b});
      const std::uint64_t x = moved[c], y = moved[(c + 1) % 3];
      if (survives[i] && (x == kt || y == kt || x == kf || y == kf)) after.push_back({std::min(x, y), std::max(x, y), i, x < y});
    }
  }
  thread_local std::vector<std::uint32_t> set_before, set_after;
  auto root = [](std::vector<std::uint32_t>& set, std::uint32_t x) {
    while (set[x] != x) x = set[x] = set[set[x]];
    return x;
  };
  auto join_shared = [&](std::vector<Use>& uses, std::vector<std::uint32_t>& set) {
    set.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) set[i] = i;
    std::sort(uses.begin(), uses.end());
    for (std::size_t i = 1; i < uses.size(); ++i)
      if (uses[i].lo == uses[i - 1].lo && uses[i].hi == uses[i - 1].hi) {
        const std::uint32_t a = root(set, uses[i].face), b = root(set, uses[i - 1].face);
        if (a != b) set[std::max(a, b)] = std::min(a, b);
      }
  };
  join_shared(before, set_before);
  join_shared(after, set_after);
  // No new edge whose two faces run the same way (meshsimp check's
  // inconsistent edges): a moved fan may meet a face of the other orientation.
  const auto inconsistent = [](const std::vector<Use>& uses) {
    std::size_t n = 0;
    for (std::size_t i = 0, j; i < uses.size(); i = j) {
      for (j = i + 1; j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi;) ++j;
      n += j - i == 2 && uses[i].forward == uses[i + 1].forward;
    }
    return n;
  };
  if (inconsistent(after) > inconsistent(before)) return false;
  // One piece of the halfedge mesh stays joined whatever happens here.
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j)
      if (survives[i] && survives[j] &&
          piece_[mesh_.to_vertex_handle(mesh_.halfedge_handle(faces[i])).idx()] ==
              piece_[mesh_.to_vertex_handle(mesh_.halfedge_handle(faces[j])).idx()]) {
        const std::uint32_t a = root(set_after, i), b = root(set_after, j);
        if (a != b) set_after[std::max(a, b)] = std::min(a, b);
      }
  // Every class before: its surviving faces in one class after.
  thread_local std::vector<std::int64_t> class_after;
  class_after.assign(n, -1);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!survives[i]) continue;
    const std::uint32_t b = root(set_before, i), a = root(set_after, i);
    if (class_after[b] < 0)
      class_after[b] = a;
    else if (class_after[b] != static_cast<std::int64_t>(a))
      return false;
  }
  return true;
}

// With SimplifyOptions::twins_join_manifold, the link condition of the
// written mesh (twins merged: a cut mesh's seam sides joined): the halfedge
// mesh's own test sees each side of a seam alone, so a hole a seam reaches
// could close (its corner there is two copies, neighbours of one end each),
// or two borders a seam joins could pinch together. The merged endpoints' common neighbours must be the opposite
// corners of the faces on their edge, and two border vertices only collapse
// along a border edge.
bool KindRules::merged_link_ok(HH h) const {
  if (!twins_join_manifold_) return true;
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  const std::uint64_t kf = merged_key(from), kt = merged_key(to);
  thread_local std::vector<std::uint64_t> near_from, near_to, opposite;
  thread_local std::vector<std::pair<std::uint64_t, std::uint64_t>> sides;  // merged face halfedges at from, to
  near_from.clear(), near_to.clear(), opposite.clear(), sides.clear();
  for (VH end : {from, to}) {
    const std::uint32_t g = twin_[end.idx()];
    const std::vector<VH> alone{end};
    for (VH m : g == kNoTwin ? alone : members_.at(g)) {
      if (mesh_.status(m).deleted()) continue;
      for (VH w : mesh_.vv_range(m)) (end == from ? near_from : near_to).push_back(merged_key(w));
      for (FH f : mesh_.vf_range(m)) {
        std::array<std::uint64_t, 3> k;
        int j = 0;
        for (VH v : mesh_.fv_range(f)) k[j++] = merged_key(v);
        for (int c = 0; c < 3; ++c) sides.push_back({k[c], k[(c + 1) % 3]});
        if (end == from)
          for (int c = 0; c < 3; ++c)
            if (k[c] != kf && k[c] != kt && (k[(c + 1) % 3] == kt || k[(c + 2) % 3] == kt)) opposite.push_back(k[c]);
      }
    }
  }
  for (auto* v : {&near_from, &near_to, &opposite}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  std::sort(sides.begin(), sides.end());
  sides.erase(std::unique(sides.begin(), sides.end()), sides.end());
  std::size_t common = 0;
  for (std::uint64_t x : near_from)
    if (x != kt && std::binary_search(near_to.begin(), near_to.end(), x)) {
      if (!std::binary_search(opposite.begin(), opposite.end(), x)) return false;
      ++common;
    }
  if (common != opposite.size()) return false;
  // A merged edge a-b is a border edge when only one of its directions has a face.
  const auto border_edge = [&](std::uint64_t a, std::uint64_t b) {
    return std::binary_search(sides.begin(), sides.end(), std::make_pair(a, b)) !=
           std::binary_search(sides.begin(), sides.end(), std::make_pair(b, a));
  };
  const auto border_vertex = [&](std::uint64_t a, const std::vector<std::uint64_t>& near) {
    for (std::uint64_t x : near)
      if (border_edge(a, x)) return true;
    return false;
  };
  return border_edge(kf, kt) || !border_vertex(kf, near_from) || !border_vertex(kt, near_to);
}

// Collapsing into the twin `to` must not make it a neighbour of another copy
// of itself: the written file merges the copies, and that edge would be a
// point (its faces degenerate).
bool KindRules::joins_twin(HH h) const {
  const VH v0 = mesh_.from_vertex_handle(h), v1 = mesh_.to_vertex_handle(h);
  const std::uint32_t group = twin_[v1.idx()];
  for (VH w : mesh_.vv_range(v0))
    if (w != v1 && twin_[w.idx()] == group) return true;
  return false;
}

}  // namespace meshsimp
