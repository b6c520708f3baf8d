// SPDX-License-Identifier: Apache-2.0
// The collapse loop. Read simplify.h first: it states what is computed; this
// file is the how, top to bottom: setup, candidate evaluation (read-only,
// parallel), the queue, committing a collapse (sequential), re-evaluation.
// The units it drives, as in CGAL's and OpenMesh's decimaters:
//   cost        collapse_cost.h (qem_cost.h, surface_cost.h): one object, swapped
//               by the schedule; the loop never asks which metric runs
//   placement   placement.h (quadrics, their optimum, the volume refinement)
//   validity    collapse_kernel.h (the faces a collapse changes),
//               post_kernel_refusal.h, original_orientation.h, deviation_bound.h,
//               vertex_kind.h and the kind/twin rules below
//   stop        stop_condition.h (the targets, max_error; StopReason)
#include "local_simplify/simplify.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "distance/face_orientation.h"
#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "distance/triangle_intersect.h"
#include "local_simplify/collapse_cost.h"
#include "local_simplify/collapse_kernel.h"
#include "local_simplify/deviation_bound.h"
#include "local_simplify/face_grid.h"
#include "local_simplify/fitting_pass.h"
#include "local_simplify/kind_rules.h"
#include "local_simplify/link_condition.h"
#include "local_simplify/original_orientation.h"
#include "local_simplify/placement.h"
#include "local_simplify/post_kernel_refusal.h"
#include "local_simplify/quadric.h"
#include "local_simplify/stop_condition.h"
#include "local_simplify/vertex_kind.h"
#include "mesh/errors.h"
#include "mesh/twin_vertices.h"

namespace meshsimp {

Metric parse_metric(const std::string& name) {
  if (name == "qem") return Metric::qem;
  if (name == "amqe") return Metric::amqe;
  if (name == "smqe") return Metric::smqe;
  throw OptionError("unknown metric '" + name + "' (expected qem, amqe or smqe)");
}

const char* metric_name(Metric metric) {
  switch (metric) {
    case Metric::qem:
      return "qem";
    case Metric::amqe:
      return "amqe";
    case Metric::smqe:
      return "smqe";
  }
  return "?";
}

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::not_run:
      return "not run";
    case StopReason::target_vertices:
      return "target vertices";
    case StopReason::target_faces:
      return "target faces";
    case StopReason::max_error:
      return "max error";
    case StopReason::no_valid_collapse:
      return "no valid collapse left";
    case StopReason::max_deviation:
      return "max deviation";
  }
  return "?";
}

const char* refusal_name(Refusal refusal) {
  switch (refusal) {
    case Refusal::none:
      return "none";
    case Refusal::frozen:
      return "frozen";
    case Refusal::link_condition:
      return "link condition";
    case Refusal::frozen_border:
      return "frozen border";
    case Refusal::degenerate:
      return "degenerate face";
    case Refusal::flip:
      return "face flip";
    case Refusal::folds_original:
      return "folds over the original";
    case Refusal::not_finite:
      return "cost not finite";
    case Refusal::vertex_kind:
      return "vertex kind";
    case Refusal::hole_of_three:
      return "hole of three edges";
    case Refusal::last_shared_edge:
      return "last shared edge";
    case Refusal::self_intersection:
      return "self-intersection";
    case Refusal::deviation:
      return "max deviation";
  }
  return "?";
}

namespace {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;

// The limits check_options enforces: SimplifyOptions::max_subdivision (a face
// at level 6 has 2145 lattice samples; the thesis saw no gain above 4) and
// optimize_placement.
constexpr int kMaxSubdivision = 6, kMaxPlacementIterations = 100;
// Edges per task when candidates are evaluated in parallel: one evaluation
// costs tens to hundreds of closest-point queries, and the batches at the
// top of the queue hold about ten edges (bunny at 10%), so each edge is its
// own task. With 4 a batch made two or three uneven tasks: bunny at 10%, 2
// threads, the collapse phase 2.13 -> 1.99 s, horse 1.14 -> 1.08 s; a qem
// evaluation is cheap, but plain qem kept its time (1.15 vs 1.13 s).
constexpr std::size_t kEvaluationsPerTask = 1;
// Dirty entries met at the top of the queue are re-evaluated together, up to
// this many: enough to keep both threads busy, few enough to stay near the top.
constexpr std::size_t kDirtyBatch = 32;
// The progress callback runs every this many collapses.
constexpr std::size_t kProgressEvery = 256;
// max_deviation's rounding room: this many ulps of the largest coordinate.
constexpr double kDeviationRoundingUlps = 16;

struct QueueEntry {
  double cost;
  std::uint32_t edge, version;
  bool operator<(const QueueEntry& o) const {  // std::priority_queue pops the largest
    if (cost != o.cost) return cost > o.cost;
    return edge > o.edge;
  }
};

class Simplifier {
 public:
  Simplifier(TriMesh& mesh, const SimplifyOptions& options) : mesh_(mesh), opt_(options) {}

  SimplifyResult run();

 private:
  // --- setup ---
  void check_options();
  // Once: the schedule's switch to the accurate metric calls this again, and
  // rebuilding then indexed the partly simplified mesh as the "original".
  void build_reference() {
    if (original_) return;
    if (opt_.reference) {
      original_ = opt_.reference;
    } else {
      owned_original_ = std::make_unique<SurfaceIndex>(mesh_);
      original_ = owned_original_.get();
    }
  }

  // --- evaluation (thread-safe, reads only) ---
  Candidate evaluate(EH e) const;
  // --- vertex kinds (kind_rules.h; the group steps' geometry is here) ---
  std::size_t written_vertices() const { return vertices_ - kinds_->extra_copies(); }
  // One more collapse of a twin group: `halfedge` collapses (island: its face,
  // a lone triangle, is deleted instead).
  struct GroupStep {
    HH halfedge;
    bool island = false;
  };
  // The other copies' steps when h collapses a twin; false when a copy has no
  // partner it may collapse onto.
  bool twin_steps(HH h, std::vector<GroupStep>* steps) const;
  const std::function<bool(HH)> group_steps_ok_ = [this](HH h) { return twin_steps(h, nullptr); };
  // --- no_self_intersections: the current faces in a uniform grid ---
  bool crosses_after(const std::vector<PostFace>& post, const std::vector<FH>& pre, VH kept, const Vec3& p) const;
  bool crosses_after(HH h, const Vec3& p) const {
    std::vector<PostFace> post;
    std::vector<FH> pre;
    collapse_kernel(mesh_, h, post, pre);
    return crosses_after(post, pre, mesh_.to_vertex_handle(h), p);
  }
  bool lone_triangle(FH f) const;
  // max_deviation: whether the collapse c (with its twin group's steps) keeps
  // the bound; the faces it changes, deletes, and the faces around them.
  bool deviation_allows(const Candidate& c);
  void remove_lone_triangle(FH f, VH anchor);
  bool commit_group(const Candidate& c);
  Vec3 corner_position(const PostFace& f, int k, const Vec3& p) const {
    return meshsimp::corner_position(mesh_, f, k, p);
  }
  Refusal post_kernel_refusal(const std::vector<PostFace>& post, const Vec3& p) const {
    return meshsimp::post_kernel_refusal(mesh_, post, p, opt_.max_normal_angle_deg);
  }
  // In core only: a caller's reference (a region and its halo, the seams'
  // faces) does not cover every face, and a far closest triangle says nothing.
  bool turns_against_original(const std::vector<PostFace>& post, const Vec3& p) const {
    return !opt_.reference && meshsimp::turns_against_original(mesh_, *original_, post, p, cost_->vertex_distance2());
  }

  // --- queue and commit ---
  void evaluate_and_queue(std::vector<EH>& edges);
  void mark_dirty(std::vector<EH>& edges);
  bool pop_clean(QueueEntry& top);
  void refresh_all();
  void commit(const Candidate& c);
  double fit(OpenMesh::VPropHandleT<std::uint8_t> frozen_prop);

  TriMesh& mesh_;
  const SimplifyOptions& opt_;
  // The cost ordering the collapses now (collapse_cost.h): qem while the
  // schedule's cheap phase runs, until accurate_from_ vertices are left (0:
  // no such phase), then opt_.metric's.
  std::unique_ptr<CostInputs> cost_inputs_;
  std::unique_ptr<CollapseCost> cost_;
  std::size_t accurate_from_ = 0;
  void switch_to_accurate();
  // The rules checked when c reaches the top of the queue, once per
  // collapse: OpenMesh's link condition, the cost's fold and turn checks
  // against the original (CollapseCost::folds, original_orientation.h).
  Refusal refusal_at_top(const Candidate& c) const;
  // Then, once max_error allows c, the rules whose inputs may have changed
  // since the evaluation (faces moved close, twin copies' links, the bound).
  Refusal refusal_before_commit(const Candidate& c);

  std::vector<Quadric> quadric_;  // per vertex (placement.h), merged by each collapse
  // The input's vertices and their area weights, the fitting pass's reverse samples.
  std::vector<Vec3> input_points_;
  std::vector<double> input_weights_;
  std::vector<std::array<std::uint32_t, 3>> input_triangles_;  // for the fitting pass's reverse samples
  std::unique_ptr<KindRules> kinds_;                           // frozen vertices, seams, twins
  FaceGrid grid_;                                              // no_self_intersections: the current faces

  // max_deviation: the bound, over original_ (the input itself: face i = triangle i).
  std::unique_ptr<DeviationBound> deviation_;
  std::size_t unproved_steps_ = 0;
  std::unique_ptr<SurfaceIndex> owned_original_;
  const SurfaceIndex* original_ = nullptr;  // options.reference or owned_original_
  std::size_t original_faces_ = 0;
  double original_area_ = 0;

  std::vector<Candidate> candidate_;
  std::vector<std::uint32_t> version_;
  std::vector<std::uint8_t> dirty_, queued_;
  std::priority_queue<QueueEntry> queue_;
  std::size_t vertices_ = 0, faces_ = 0;
  std::size_t rejected_ = 0;
  std::size_t flips_ = 0;
  mutable WorkCounters work_;  // SimplifyResult::work; evaluations run in parallel
};

void Simplifier::check_options() {
  if (opt_.target_ratio < 0 || opt_.target_ratio > 1)
    throw OptionError("ratio must be in (0, 1], got " + std::to_string(opt_.target_ratio));
  if (opt_.target_vertices == 0 && opt_.target_faces == 0 && opt_.target_ratio == 0 && !std::isfinite(opt_.max_error) &&
      !std::isfinite(opt_.max_deviation))
    throw OptionError("no stop condition: give a vertex, face or ratio target, a maximum error or a maximum deviation");
  if (!(opt_.max_deviation >= 0)) throw OptionError("max deviation must be >= 0");
  if (std::isfinite(opt_.max_deviation) && opt_.reference)
    throw OptionError("max deviation is measured against the input itself (no reference surface)");
  if (!(opt_.max_error >= 0)) throw OptionError("max error must be >= 0");
  if (opt_.min_subdivision < 0 || opt_.max_subdivision > kMaxSubdivision || opt_.min_subdivision > opt_.max_subdivision)
    throw OptionError("subdivision levels must satisfy 0 <= min <= max <= " + std::to_string(kMaxSubdivision));
  if (!(opt_.fit_quartic >= 0) || !std::isfinite(opt_.fit_quartic))
    throw OptionError("fit quartic weight must be finite and >= 0");
  if (opt_.optimize_placement < 0 || opt_.optimize_placement > kMaxPlacementIterations)
    throw OptionError("placement iterations must be in [0, " + std::to_string(kMaxPlacementIterations) + "]");
  if (!opt_.frozen.empty() && opt_.frozen.size() != mesh_.n_vertices())
    throw OptionError("frozen mask has " + std::to_string(opt_.frozen.size()) + " entries for " +
                      std::to_string(mesh_.n_vertices()) + " vertices");
}

// The thesis's schedule: the cheap phase is over, the accurate metric takes
// the remaining collapses from the mesh as it is now.
void Simplifier::switch_to_accurate() {
  cost_ = make_collapse_cost(opt_.metric, *cost_inputs_);
  cost_->start(faces_, vertices_ < mesh_.n_vertices());
  accurate_from_ = 0;
  refresh_all();
}

Refusal Simplifier::refusal_at_top(const Candidate& c) const {
  if (!mesh_.is_collapse_ok(c.halfedge)) return Refusal::link_condition;  // OpenMesh's own check, a second opinion
  thread_local std::vector<PostFace> post;
  thread_local std::vector<FH> pre;
  collapse_kernel(mesh_, c.halfedge, post, pre);
  if (cost_->folds(post, c.position)) return Refusal::folds_original;
  return Refusal::none;
}

Refusal Simplifier::refusal_before_commit(const Candidate& c) {
  // Faces far away may have moved close since the evaluation.
  if (opt_.no_self_intersections && crosses_after(c.halfedge, c.position)) return Refusal::self_intersection;
  if (deviation_ && !deviation_allows(c)) return Refusal::deviation;
  const HH h = c.halfedge;
  if (kinds_->group_collapse(h)) return Refusal::none;  // commit_group checks the group again
  // With a twin end: its other copies may have changed since the evaluation.
  if (kinds_->active())
    if (const Refusal why = kinds_->twin_end_refusal(h); why != Refusal::none) return why;
  // A seam's copies may have moved since the evaluation.
  if (!kinds_->merged_link_ok(h)) return Refusal::link_condition;
  return Refusal::none;
}

// ---------------------------------------------------------------------------
// Candidate evaluation

// A lone triangle left behind by its group's collapse (two of its corners
// now stand for one vertex): its error and area leave the totals, its
// reverse samples go to the nearest face around `anchor`, and its corners
// that have no other face go with it.
void Simplifier::remove_lone_triangle(FH f, VH anchor) {
  std::array<VH, 3> corners;
  int k = 0;
  for (VH v : mesh_.fv_range(f)) corners[k++] = v;
  cost_->remove_face(f, anchor);
  if (opt_.no_self_intersections) grid_.erase(f);
  mesh_.delete_face(f, true);
  --faces_;
  for (VH v : corners)
    if (mesh_.status(v).deleted()) --vertices_, kinds_->count_removed(v);
}

// The faces c changes: every face around a vertex that goes to c.position
// (both ends, and the other copies of a twin group's removed vertex) with its
// new corners; a face whose corners meet is deleted (the collapsed edge's
// faces, a group's lone triangles), one whose corners all stay is unchanged.
bool Simplifier::deviation_allows(const Candidate& c) {
  const HH h = c.halfedge;
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  std::vector<VH> movers{from, to};
  std::vector<FH> deleted;
  if (kinds_->group_collapse(h)) {
    std::vector<GroupStep> steps;
    if (!twin_steps(h, &steps)) return true;  // commit_group refuses it
    for (const GroupStep& step : steps) {
      if (!step.island) {
        movers.push_back(mesh_.from_vertex_handle(step.halfedge));
        continue;
      }
      FH f = mesh_.face_handle(step.halfedge);
      if (!f.is_valid()) f = mesh_.face_handle(mesh_.opposite_halfedge_handle(step.halfedge));
      deleted.push_back(f);
    }
  }
  std::sort(movers.begin(), movers.end());
  std::vector<FH> affected(deleted);
  for (VH v : movers)
    for (FH f : mesh_.vf_range(v)) affected.push_back(f);
  std::sort(affected.begin(), affected.end());
  affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
  std::sort(deleted.begin(), deleted.end());
  auto corners = [this](FH f) {
    DeviationBound::Triangle t;
    int k = 0;
    for (VH v : mesh_.fv_range(f)) t[k++] = mesh_.point(v);
    return t;
  };
  std::vector<std::uint32_t> removed;
  std::vector<DeviationBound::Face> added, near;
  std::vector<VH> around;
  for (FH f : affected) {
    const DeviationBound::Triangle old = corners(f);
    DeviationBound::Triangle now = old;
    int k = 0;
    for (VH v : mesh_.fv_range(f)) {
      if (std::binary_search(movers.begin(), movers.end(), v)) now[k] = c.position;
      around.push_back(v);
      ++k;
    }
    if (now == old && !std::binary_search(deleted.begin(), deleted.end(), f)) {
      near.emplace_back(static_cast<std::uint32_t>(f.idx()), old);
      continue;
    }
    removed.push_back(static_cast<std::uint32_t>(f.idx()));
    const bool meets = now[0] == now[1] || now[1] == now[2] || now[2] == now[0];
    if (!meets && !std::binary_search(deleted.begin(), deleted.end(), f))
      added.emplace_back(static_cast<std::uint32_t>(f.idx()), now);
  }
  if (removed.empty()) return true;
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  std::vector<FH> ring;
  for (VH v : around)
    for (FH g : mesh_.vf_range(v))
      if (!std::binary_search(affected.begin(), affected.end(), g)) ring.push_back(g);
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  for (FH g : ring) near.emplace_back(static_cast<std::uint32_t>(g.idx()), corners(g));
  return deviation_->allows(removed, added, near);
}

// A twin group's collapse: the candidate's own edge, then every other copy's
// step (twin_steps, checked again now: their neighbourhoods may have changed
// since the candidate was evaluated).
bool Simplifier::commit_group(const Candidate& c) {
  std::vector<GroupStep> steps;
  if (!twin_steps(c.halfedge, &steps) || !kinds_->keeps_edge_ties(c.halfedge) || !kinds_->merged_link_ok(c.halfedge))
    return false;
  for (const GroupStep& step : steps)
    if (!step.island && !mesh_.is_collapse_ok(step.halfedge)) return false;
  const VH from = mesh_.from_vertex_handle(c.halfedge), to = mesh_.to_vertex_handle(c.halfedge);
  const std::uint32_t group = kinds_->group(from), target = kinds_->group(to);
  commit(c);
  for (const GroupStep& step : steps) {
    const HH x = step.halfedge;
    if (mesh_.status(mesh_.edge_handle(x)).deleted()) {
      unproved_steps_ += deviation_ != nullptr;
      continue;
    }
    const VH n = mesh_.to_vertex_handle(x);
    if (step.island) {
      FH f = mesh_.face_handle(x);
      if (!f.is_valid()) f = mesh_.face_handle(mesh_.opposite_halfedge_handle(x));
      remove_lone_triangle(f, to);
      continue;
    }
    if (!mesh_.is_collapse_ok(x)) {
      unproved_steps_ += deviation_ != nullptr;
      continue;
    }
    Candidate step_collapse;
    step_collapse.valid = true;
    step_collapse.refusal = Refusal::none;
    step_collapse.halfedge = x;
    step_collapse.position = mesh_.point(n);
    if (const std::vector<double>* d2 = cost_->vertex_distance2()) step_collapse.position_d2 = (*d2)[n.idx()];
    step_collapse.cost = 0;  // the group's cost is the candidate's
    commit(step_collapse);
  }
  // Kinds changed where a group shrank to one live copy: its edges again.
  std::vector<EH> edges;
  for (std::uint32_t g : {group, target})
    for (VH m : kinds_->members(g))
      if (!mesh_.status(m).deleted())
        for (EH e : mesh_.ve_range(m)) edges.push_back(e);
  mark_dirty(edges);
  return true;
}

// Whether a post-kernel face, its moved corner at p (the vertex `kept`),
// would cross a current face other than the pre-kernel's. Corners are
// compared as written (twins merged), as `meshsimp check` compares them.
bool Simplifier::crosses_after(const std::vector<PostFace>& post, const std::vector<FH>& pre, VH kept,
                               const Vec3& p) const {
  thread_local std::vector<std::uint32_t> near;
  for (const PostFace& f : post) {
    Vec3 x[3];
    std::uint64_t k[3];
    for (int c = 0; c < 3; ++c) {
      x[c] = corner_position(f, c, p);
      k[c] = kinds_->merged_key(c == f.moved ? kept : f.corners[c]);
    }
    Vec3 lo = x[0], hi = x[0];
    for (const Vec3& y : x) lo.minimize(y), hi.maximize(y);
    grid_.faces_near(lo, hi, near);
    for (std::uint32_t gi : near) {
      const FH g(static_cast<int>(gi));
      if (std::find(pre.begin(), pre.end(), g) != pre.end()) continue;
      Vec3 y[3];
      int shared[3] = {-1, -1, -1}, c = 0;
      for (VH v : mesh_.fv_range(g)) {
        y[c] = mesh_.point(v);
        const std::uint64_t kv = kinds_->merged_key(v);
        for (int a = 0; a < 3; ++a)
          if (k[a] == kv) shared[a] = c;
        ++c;
      }
      if (triangles_intersect(x, y, shared)) return true;
    }
  }
  return false;
}

bool Simplifier::lone_triangle(FH f) const {
  for (HH x : mesh_.fh_range(f))
    if (!mesh_.is_boundary(mesh_.opposite_halfedge_handle(x))) return false;
  return true;
}

// Every other live copy of h's from-vertex needs an edge to a copy of its
// to-vertex that may collapse (the link condition, no flip or degenerate
// face, no copy joined to its own twin), or whose face there is a lone
// triangle, which the collapse makes degenerate. The first such edge around
// the copy, in OpenMesh's order, is its step.
bool Simplifier::twin_steps(HH h, std::vector<GroupStep>* steps) const {
  const VH from = mesh_.from_vertex_handle(h), to = mesh_.to_vertex_handle(h);
  const std::uint32_t group = kinds_->group(from), target = kinds_->group(to);
  std::vector<PostFace> post;
  std::vector<FH> pre;
  if (steps) steps->clear();
  for (VH m : kinds_->members(group)) {
    if (m == from || mesh_.status(m).deleted()) continue;
    bool found = false;
    for (HH x : mesh_.voh_range(m)) {
      const VH n = mesh_.to_vertex_handle(x);
      if (kinds_->group(n) != target) continue;
      GroupStep step{x, false};
      const FH left = mesh_.face_handle(x), right = mesh_.face_handle(mesh_.opposite_halfedge_handle(x));
      if ((left.is_valid() && lone_triangle(left) && !right.is_valid()) ||
          (right.is_valid() && lone_triangle(right) && !left.is_valid())) {
        step.island = true;
      } else {
        if (!link_condition_ok(mesh_, x) || kinds_->joins_twin(x)) continue;
        collapse_kernel(mesh_, x, post, pre);
        if (post_kernel_refusal(post, mesh_.point(n)) != Refusal::none) continue;
        if (opt_.no_self_intersections && crosses_after(post, pre, n, mesh_.point(n))) continue;
        if (turns_against_original(post, mesh_.point(n))) continue;
      }
      if (steps) steps->push_back(step);
      found = true;
      break;
    }
    if (!found) return false;
  }
  return true;
}

Candidate Simplifier::evaluate(EH e) const {
  work_.evaluations.fetch_add(1, std::memory_order_relaxed);
  Candidate c;
  if (mesh_.status(e).deleted()) return c;
  auto refuse = [&c](Refusal why) {
    c.refusal = why;
    return c;
  };
  const VH a = mesh_.from_vertex_handle(mesh_.halfedge_handle(e, 0)),
           b = mesh_.to_vertex_handle(mesh_.halfedge_handle(e, 0));
  KindRules::Direction d;
  if (const Refusal why = kinds_->direction(e, group_steps_ok_, &d); why != Refusal::none) return refuse(why);
  const HH h = d.halfedge;
  const bool keep_a = d.keep_a, keep_b = d.keep_b;
  Vec3 p = collapse_position(mesh_, quadric_, a, b, keep_a, keep_b);
  thread_local std::vector<PostFace> post;
  thread_local std::vector<FH> pre;
  collapse_kernel(mesh_, h, post, pre);
  work_.kernels.fetch_add(1, std::memory_order_relaxed);
  work_.kernel_faces.fetch_add(post.size() + pre.size(), std::memory_order_relaxed);
  if (const Refusal why = cost_->evaluate(a, b, post, pre, !keep_a && !keep_b, &p, &c); why != Refusal::none)
    return refuse(why);
  if (opt_.no_self_intersections && crosses_after(post, pre, mesh_.to_vertex_handle(h), p))
    return refuse(Refusal::self_intersection);
  if (!std::isfinite(c.cost)) return refuse(Refusal::not_finite);
  c.valid = true;
  c.refusal = Refusal::none;
  c.halfedge = h;
  c.position = p;
  return c;
}

// ---------------------------------------------------------------------------
// Queue, commit, re-evaluation

void Simplifier::evaluate_and_queue(std::vector<EH>& edges) {
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), kEvaluationsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        candidate_[edges[i].idx()] = evaluate(edges[i]);
                    });
  for (EH e : edges) {
    const std::uint32_t id = static_cast<std::uint32_t>(e.idx());
    ++version_[id];
    dirty_[id] = 0;
    queued_[id] = candidate_[id].valid;
    if (candidate_[id].valid) queue_.push({candidate_[id].cost, id, version_[id]});
  }
}

// Lazy re-evaluation: an edge whose neighbourhood changed keeps its queue
// entry (its old cost as the key) and is re-evaluated when that entry reaches
// the top. Edges without an entry (invalid before) are evaluated now, since
// the change may have made them valid.
void Simplifier::mark_dirty(std::vector<EH>& edges) {
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<EH> unqueued;
  for (EH e : edges) {
    if (queued_[e.idx()])
      dirty_[e.idx()] = 1;
    else
      unqueued.push_back(e);
  }
  evaluate_and_queue(unqueued);
}

// Pops until the top entry is current and clean. Dirty entries met on the
// way are re-evaluated in batches (in parallel) and pushed back with their
// new cost. Returns false when the queue is empty.
bool Simplifier::pop_clean(QueueEntry& top) {
  std::vector<EH> batch;
  while (true) {
    batch.clear();
    while (!queue_.empty() && batch.size() < kDirtyBatch) {
      const QueueEntry entry = queue_.top();
      const bool stale = entry.version != version_[entry.edge] || mesh_.status(EH(entry.edge)).deleted();
      if (stale) {
        queue_.pop();
        continue;
      }
      if (!dirty_[entry.edge]) break;
      queue_.pop();
      batch.push_back(EH(entry.edge));
    }
    if (!batch.empty()) {
      evaluate_and_queue(batch);
      continue;
    }
    if (queue_.empty()) return false;
    top = queue_.top();
    queue_.pop();
    queued_[top.edge] = 0;
    return true;
  }
}

// A new cost: every candidate is evaluated now (the old keys are another
// cost's, not comparable).
void Simplifier::refresh_all() {
  queue_ = {};
  std::vector<EH> edges(mesh_.edges_sbegin(), mesh_.edges_end());
  evaluate_and_queue(edges);
}

void Simplifier::commit(const Candidate& c) {
  const HH h = c.halfedge;
  const VH removed = mesh_.from_vertex_handle(h), kept = mesh_.to_vertex_handle(h);
  std::vector<PostFace> post;
  std::vector<FH> pre;
  collapse_kernel(mesh_, h, post, pre);
  cost_->before_collapse(c, post, pre);
  const std::size_t removed_faces =
      mesh_.is_boundary(h) || mesh_.is_boundary(mesh_.opposite_halfedge_handle(h)) ? 1 : 2;

  if (opt_.no_self_intersections)
    for (FH f : pre) grid_.erase(f);
  quadric_[kept.idx()] = quadric_[removed.idx()] + quadric_[kept.idx()];
  mesh_.collapse(h);
  mesh_.set_point(kept, c.position);
  if (opt_.no_self_intersections)
    for (FH f : mesh_.vf_range(kept)) grid_.insert(mesh_, f);
  --vertices_;
  kinds_->count_removed(removed);
  faces_ -= removed_faces;
  std::vector<FH> touched;
  cost_->after_collapse(kept, c, touched);
  if (opt_.audit)
    opt_.audit(CollapseRecord{static_cast<std::uint32_t>(removed.idx()), static_cast<std::uint32_t>(kept.idx()),
                              c.position, c.cost});

  // Re-evaluate every edge touching a face whose geometry or samples changed.
  std::vector<VH> vertices{kept};
  for (VH v : mesh_.vv_range(kept)) vertices.push_back(v);
  for (FH f : touched)
    if (!mesh_.status(f).deleted())
      for (VH v : mesh_.fv_range(f)) vertices.push_back(v);
  std::vector<EH> edges;
  for (VH v : vertices)
    for (EH e : mesh_.ve_range(v)) edges.push_back(e);
  mark_dirty(edges);
}

// After the collapses: the fitting pass (local_simplify/fitting_pass.h) over
// the garbage-collected mesh, against the input.
double Simplifier::fit(OpenMesh::VPropHandleT<std::uint8_t> frozen_prop) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> frozen;
  if (frozen_prop.is_valid()) {
    frozen.resize(mesh_.n_vertices());
    for (VH v : mesh_.vertices()) frozen[v.idx()] = mesh_.property(frozen_prop, v);
    mesh_.remove_property(frozen_prop);
  }
  flips_ += fitting_pass(mesh_, std::move(frozen), *original_, input_points_, input_triangles_,
                         {opt_.fit_iterations, opt_.flip_rounds, opt_.fit_quartic})
                .flips;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

SimplifyResult Simplifier::run() {
  const auto start = std::chrono::steady_clock::now();
  check_options();
  SimplifyResult result;
  result.input_vertices = mesh_.n_vertices();
  result.input_faces = mesh_.n_faces();
  kinds_ = std::make_unique<KindRules>(mesh_, opt_);
  result.input_vertices -= kinds_->extra_copies();
  const StopCondition stop(opt_, mesh_.n_vertices() - kinds_->extra_copies());
  result.target_vertices = stop.target_vertices;
  vertices_ = mesh_.n_vertices();
  faces_ = mesh_.n_faces();
  original_faces_ = mesh_.n_faces();  // every metric: the levels of the fit and of AMQE/SMQE

  quadric_ = vertex_quadrics(mesh_, opt_.boundary_weight);
  for (FH f : mesh_.faces()) original_area_ += mesh_.calc_face_area(f);
  // The schedule: qem first, down to accurate_from_ vertices (never below the target).
  if (opt_.metric != Metric::qem && opt_.qem_until > 1 && !stop.has_max_error()) {
    const std::size_t target = stop.vertex_equivalent();
    if (target > 0)
      accurate_from_ = static_cast<std::size_t>(std::llround(opt_.qem_until * static_cast<double>(target)));
    if (accurate_from_ >= vertices_) accurate_from_ = 0;
  }
  if (opt_.fit_iterations > 0 || opt_.metric == Metric::smqe) {
    input_points_.resize(mesh_.n_vertices());
    input_weights_.assign(mesh_.n_vertices(), 0.0);
    for (VH v : mesh_.vertices()) {
      input_points_[v.idx()] = mesh_.point(v);
      for (FH f : mesh_.vf_range(v)) input_weights_[v.idx()] += mesh_.calc_face_area(f) / 3;
    }
    if (opt_.fit_iterations > 0) {
      input_triangles_.reserve(mesh_.n_faces());
      for (FH f : mesh_.faces()) {
        std::array<std::uint32_t, 3> t{};
        int k = 0;
        for (VH v : mesh_.fv_range(f)) t[k++] = static_cast<std::uint32_t>(v.idx());
        input_triangles_.push_back(t);
      }
    }
  }
  build_reference();
  cost_inputs_.reset(new CostInputs{mesh_, opt_, *original_, quadric_, original_faces_, original_area_, input_points_,
                                    input_weights_, work_, {}});
  cost_ = make_collapse_cost(accurate_from_ > 0 ? Metric::qem : opt_.metric, *cost_inputs_);
  cost_->start(faces_, false);
  candidate_.assign(mesh_.n_edges(), Candidate());
  version_.assign(mesh_.n_edges(), 0);
  dirty_.assign(mesh_.n_edges(), 0);
  queued_.assign(mesh_.n_edges(), 0);
  if (opt_.no_self_intersections) grid_.build(mesh_, faces_);
  if (std::isfinite(opt_.max_deviation)) {
    // Rounding room: a few ulps of the coordinates' magnitude.
    double extent = 0;
    for (VH v : mesh_.vertices())
      for (int k = 0; k < 3; ++k) extent = std::max(extent, std::abs(mesh_.point(v)[k]));
    const double bound = opt_.max_deviation - kDeviationRoundingUlps * std::numeric_limits<double>::epsilon() * extent;
    deviation_ = std::make_unique<DeviationBound>(*original_, std::max(0.0, bound));
  }
  refresh_all();

  const std::size_t span = vertices_ > stop.target_vertices ? vertices_ - stop.target_vertices : 1;
  result.stop = StopReason::no_valid_collapse;
  while (true) {
    if (const StopReason reached = stop.reached(written_vertices(), faces_); reached != StopReason::not_run) {
      result.stop = reached;
      break;
    }
    QueueEntry top;
    if (!pop_clean(top)) break;
    const Candidate& c = candidate_[top.edge];
    if (!c.valid) continue;
    // A refusal at the top keeps the edge out of the queue until its
    // neighbourhood changes (mark_dirty evaluates unqueued edges again).
    auto refuse = [&](Refusal why) {
      ++rejected_;
      candidate_[top.edge].valid = false, candidate_[top.edge].refusal = why;
    };
    if (const Refusal why = refusal_at_top(c); why != Refusal::none) {
      refuse(why);
      continue;
    }
    if (stop.has_max_error() && cost_->rms_after(c) > stop.max_error) {
      result.stop = StopReason::max_error;
      break;
    }
    if (const Refusal why = refusal_before_commit(c); why != Refusal::none) {
      refuse(why);
      continue;
    }
    if (kinds_->group_collapse(c.halfedge)) {
      if (!commit_group(Candidate(c))) {  // a copy lost its partner since the evaluation
        refuse(Refusal::vertex_kind);
        continue;
      }
    } else {
      commit(Candidate(c));
    }
    if (deviation_) deviation_->commit();
    ++result.collapses;
    if (opt_.no_self_intersections && grid_.stale(faces_)) grid_.build(mesh_, faces_);
    if (accurate_from_ > 0 && vertices_ <= accurate_from_) {
      switch_to_accurate();
    } else if (cost_->update_level(faces_)) {
      // Every face term changed a little: every edge is dirty. Its old key is
      // a cost of the same metric at the coarser level, so the lazy order
      // stays close to the eager one while only the edges that reach the top
      // are evaluated again (most never do).
      std::vector<EH> edges(mesh_.edges_sbegin(), mesh_.edges_end());
      mark_dirty(edges);
    }
    if (opt_.progress && result.collapses % kProgressEvery == 0)
      opt_.progress(static_cast<double>(result.input_vertices - vertices_) / span);
  }
  result.estimated_rms = cost_->rms();
  // Why the edges left could not collapse: every live edge's last refusal
  // (an edge still in the queue when a target stopped the run is not counted).
  for (EH e : mesh_.edges())
    if (!candidate_[e.idx()].valid) ++result.refused[static_cast<std::size_t>(candidate_[e.idx()].refusal)];
  result.stop = final_reason(result.stop, result.refused[static_cast<std::size_t>(Refusal::deviation)]);
  if (!target_reached(result.stop)) {
    std::vector<std::array<std::uint64_t, 3>> written_faces;
    written_faces.reserve(faces_);
    for (FH f : mesh_.faces()) {
      std::array<std::uint64_t, 3> t{};
      int k = 0;
      for (VH v : mesh_.fv_range(f)) t[k++] = kinds_->merged_key(v);
      written_faces.push_back(t);
    }
    result.floor = topological_floor(written_faces);
    result.floor_computed = true;
  }
  result.unproved_steps = unproved_steps_;
  OpenMesh::VPropHandleT<std::uint8_t> frozen_prop;
  // The fit moves vertices without the self-intersection test or the deviation proof.
  const bool fitting = opt_.fit_iterations > 0 && !opt_.no_self_intersections && !deviation_;
  if (fitting && (kinds_->any_frozen() || kinds_->has_twins())) {  // twins stay with their copies
    mesh_.add_property(frozen_prop);
    for (VH v : mesh_.vertices()) {
      const VertexKind k = kinds_->active() ? kinds_->kind(v) : VertexKind::manifold;
      mesh_.property(frozen_prop, v) = kinds_->frozen(v) || k == VertexKind::twin;
    }
  }
  const std::size_t written = written_vertices();
  mesh_.garbage_collection();
  if (fitting) result.fit_seconds = fit(frozen_prop);
  result.flips = flips_;
  result.vertices = kinds_->has_twins() ? written : mesh_.n_vertices();
  result.faces = mesh_.n_faces();
  result.rejected_candidates = rejected_;
  result.work = {work_.evaluations.load(), work_.kernels.load(), work_.kernel_faces.load(), work_.reverse_pairs.load()};
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

SimplifyResult simplify(TriMesh& mesh, const SimplifyOptions& options) {
  Simplifier simplifier(mesh, options);
  return simplifier.run();
}

}  // namespace meshsimp
static_assert(static_cast<std::size_t>(meshsimp::Refusal::deviation) + 1 == meshsimp::kRefusalKinds,
              "one count per rule");
