// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/surface_cost.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "local_simplify/original_orientation.h"
#include "local_simplify/placement.h"
#include "local_simplify/post_kernel_refusal.h"

namespace meshsimp {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;

// Parallel grain sizes: edges and faces per task when every term is recomputed.
constexpr std::size_t kTermsPerTask = 64;

int AmqeCost::level_for(std::size_t faces) const {
  const SimplifyOptions& opt = in_.options;
  int k = 0;
  // largest k with faces * 4^k <= original faces, i.e. floor(log4(F_o / F_s))
  while (k < opt.max_subdivision && faces * (std::size_t(4) << (2 * k)) <= in_.original_faces) ++k;
  return std::min(std::max(k, min_level_), opt.max_subdivision);
}

void AmqeCost::start(std::size_t faces, bool collapsed) {
  const TriMesh& mesh = in_.mesh;
  lattices_.clear();
  for (int k = 0; k <= in_.options.max_subdivision; ++k) lattices_.push_back(make_face_lattice(k));
  vertex_d2_.assign(mesh.n_vertices(), 0.0);  // every vertex lies on its own surface
  if (in_.options.reference || collapsed) {   // ... but maybe not on a given reference, or after collapses
    std::vector<VH> vertices(mesh.vertices_sbegin(), mesh.vertices_end());
    tbb::parallel_for(std::size_t(0), vertices.size(), [&](std::size_t i) {
      vertex_d2_[vertices[i].idx()] = in_.original.closest(mesh.point(vertices[i])).distance2;
    });
  }
  face_error_.assign(mesh.n_faces(), 0.0);
  face_area_.assign(mesh.n_faces(), 0.0);
  total_area_ = 0;
  for (FH f : mesh.faces()) face_area_[f.idx()] = mesh.calc_face_area(f), total_area_ += face_area_[f.idx()];
  if (!collapsed) total_area_ = in_.original_area;  // the same sum, in the same order
  level_ = level_for(faces);
  recompute_face_terms();
}

// Every edge's samples and face term at the current level, in parallel; the
// total in face order.
void AmqeCost::recompute_face_terms() {
  const TriMesh& mesh = in_.mesh;
  const std::size_t steps = (std::size_t(1) << level_) - 1;
  std::vector<EH> edges(mesh.edges_sbegin(), mesh.edges_end());
  edge_slot_.assign(mesh.n_edges(), UINT32_MAX);
  for (std::size_t i = 0; i < edges.size(); ++i) edge_slot_[edges[i].idx()] = static_cast<std::uint32_t>(i);
  edge_samples_.assign(edges.size() * steps, EdgeSample{0, 0});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), kTermsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) sample_edge(edges[i]);
                    });
  std::vector<FH> faces(mesh.faces_sbegin(), mesh.faces_end());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kTermsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        face_error_[faces[i].idx()] = face_term(faces[i]);
                    });
  total_forward_ = 0;
  for (FH f : faces) total_forward_ += face_error_[f.idx()];
}

bool AmqeCost::update_level(std::size_t faces) {
  const int level = level_for(faces);
  if (level == level_) return false;
  level_ = level;
  recompute_face_terms();
  return true;
}

void AmqeCost::sample_segment(const Vec3& a, double a_d2, const Vec3& b, double b_d2, EdgeSample* out) const {
  meshsimp::sample_segment(in_.original, a, a_d2, b, b_d2, 1 << level_, out);
}

void AmqeCost::sample_edge(EH e) {
  const int n = 1 << level_;
  if (n == 1) return;
  const TriMesh& mesh = in_.mesh;
  const HH h = mesh.halfedge_handle(e, 0);
  const VH a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
  sample_segment(mesh.point(a), vertex_d2_[a.idx()], mesh.point(b), vertex_d2_[b.idx()],
                 &edge_samples_[static_cast<std::size_t>(edge_slot_[e.idx()]) * (n - 1)]);
}

SideSamples AmqeCost::edge_side(HH h) const {
  const int n = 1 << level_;
  if (n == 1) return {};
  const EH e = in_.mesh.edge_handle(h);
  return {&edge_samples_[static_cast<std::size_t>(edge_slot_[e.idx()]) * (n - 1)], h != in_.mesh.halfedge_handle(e, 0)};
}

double AmqeCost::face_term(FH f) const {
  const TriMesh& mesh = in_.mesh;
  std::array<Vec3, 3> x;
  std::array<double, 3> d2;
  std::array<SideSamples, 3> sides;
  HH h = mesh.halfedge_handle(f);
  for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h)) {
    const VH v = mesh.from_vertex_handle(h);
    x[k] = mesh.point(v), d2[k] = vertex_d2_[v.idx()], sides[k] = edge_side(h);
  }
  return face_error(lattices_[level_], x, d2, in_.original, nullptr, &sides);
}

// The post-kernel's faces share their spokes (new position -> unmoved
// corner): each spoke's samples are computed once, and each face's outer side
// is an edge of the mesh as it is, read from edge_samples_. At level 1 this
// is one query per face instead of three, at level 2 six instead of twelve.
double AmqeCost::post_forward(const std::vector<PostFace>& post, const Vec3& p, double p_d2, double* area) const {
  const TriMesh& mesh = in_.mesh;
  const int n = 1 << level_;
  thread_local std::vector<std::pair<int, std::size_t>> spoke_of;  // corner vertex -> offset in spoke_samples
  thread_local std::vector<EdgeSample> spoke_samples;
  spoke_of.clear();
  spoke_samples.clear();
  if (n > 1) {
    for (const PostFace& f : post)
      for (int k = 0; k < 3; ++k)
        if (k != f.moved) spoke_of.push_back({f.corners[k].idx(), 0});
    std::sort(spoke_of.begin(), spoke_of.end());
    spoke_of.erase(std::unique(spoke_of.begin(), spoke_of.end()), spoke_of.end());
    spoke_samples.resize(spoke_of.size() * (n - 1));
    for (std::size_t i = 0; i < spoke_of.size(); ++i) {
      spoke_of[i].second = i * (n - 1);
      const VH o(spoke_of[i].first);
      sample_segment(p, p_d2, mesh.point(o), vertex_d2_[o.idx()], &spoke_samples[spoke_of[i].second]);
    }
  }
  auto spoke = [&](VH o, bool reversed) {
    const auto it = std::lower_bound(spoke_of.begin(), spoke_of.end(), std::pair<int, std::size_t>{o.idx(), 0});
    return SideSamples{&spoke_samples[it->second], reversed};
  };
  auto corner_d2 = [&](const PostFace& f, int k) { return k == f.moved ? p_d2 : vertex_d2_[f.corners[k].idx()]; };
  double sum = 0, a = 0;
  for (const PostFace& f : post) {
    const std::array<Vec3, 3> x = corner_positions(mesh, f, p);
    std::array<SideSamples, 3> sides;
    if (n > 1) {
      const int m = f.moved, next = (m + 1) % 3, prev = (m + 2) % 3;
      sides[m] = spoke(f.corners[next], false);    // from the new position
      sides[prev] = spoke(f.corners[prev], true);  // toward the new position
      sides[next] = edge_side(f.sides[next]);      // the outer side, unmoved
    }
    Facing facing;
    sum += face_error(lattices_[level_], x, {corner_d2(f, 0), corner_d2(f, 1), corner_d2(f, 2)}, in_.original, &facing,
                      &sides);
    if (facing.folded()) return std::numeric_limits<double>::quiet_NaN();
    a += 0.5 * triangle_normal(x[0], x[1], x[2]).norm();
  }
  if (area) *area = a;
  return sum;
}

Refusal AmqeCost::evaluate(VH a, VH b, const std::vector<PostFace>& post, const std::vector<FH>& pre, bool movable,
                           Vec3* p, Candidate* c) const {
  const TriMesh& mesh = in_.mesh;
  auto forward_cost = [&](const Vec3& x, double* x_d2, double* area) {
    const double hint = std::min((x - mesh.point(a)).norm() + std::sqrt(vertex_d2_[a.idx()]),
                                 (x - mesh.point(b)).norm() + std::sqrt(vertex_d2_[b.idx()]));
    *x_d2 = in_.original.closest(x, hint).distance2;
    return post_forward(post, x, *x_d2, area);
  };
  double pre_forward = 0, pre_area = 0;
  for (FH f : pre) pre_forward += face_error_[f.idx()], pre_area += face_area_[f.idx()];

  const double max_angle = in_.options.max_normal_angle_deg;
  double p_d2 = 0, area = 0;
  double forward = forward_cost(*p, &p_d2, &area);
  Refusal why = std::isnan(forward) ? Refusal::folds_original : post_kernel_refusal(mesh, post, *p, max_angle);
  // The second placement candidate: the volume-based refinement, taken when
  // it is valid and costs less (or the first is refused).
  if (in_.options.optimize_placement > 0 && movable) {
    const Vec3 refined = refine_position(mesh, in_.original, lattices_[std::max(level_, 1)], post, vertex_d2_,
                                         in_.options.optimize_placement, *p);
    double r_d2 = 0, r_area = 0;
    if (post_kernel_refusal(mesh, post, refined, max_angle) == Refusal::none) {
      const double r_forward = forward_cost(refined, &r_d2, &r_area);
      if (!std::isnan(r_forward) && (why != Refusal::none || r_forward < forward))
        *p = refined, p_d2 = r_d2, area = r_area, forward = r_forward, why = Refusal::none;
    }
  }
  if (why != Refusal::none) return why;
  c->position_d2 = p_d2;
  c->delta_forward = forward - pre_forward;
  c->delta_area = area - pre_area;
  c->cost = c->delta_forward;
  return Refusal::none;
}

bool AmqeCost::folds(const std::vector<PostFace>& post, const Vec3& p) const {
  return !in_.options.reference && turns_against_original(in_.mesh, in_.original, post, p, &vertex_d2_);
}

void AmqeCost::before_collapse(const Candidate&, const std::vector<PostFace>&, const std::vector<FH>& pre) {
  for (FH f : pre) total_forward_ -= face_error_[f.idx()], total_area_ -= face_area_[f.idx()];
}

void AmqeCost::after_collapse(VH kept, const Candidate& c, std::vector<FH>&) {
  const TriMesh& mesh = in_.mesh;
  vertex_d2_[kept.idx()] = c.position_d2;
  for (EH e : mesh.ve_range(kept)) sample_edge(e);
  for (FH f : mesh.vf_range(kept)) {
    std::array<Vec3, 3> x;
    int k = 0;
    for (VH v : mesh.fv_range(f)) x[k++] = mesh.point(v);
    face_error_[f.idx()] = face_term(f);
    face_area_[f.idx()] = 0.5 * triangle_normal(x[0], x[1], x[2]).norm();
    total_forward_ += face_error_[f.idx()];
    total_area_ += face_area_[f.idx()];
  }
}

void AmqeCost::remove_face(FH f, VH) { total_forward_ -= face_error_[f.idx()], total_area_ -= face_area_[f.idx()]; }

double AmqeCost::estimate(double d_forward, double, double d_area) const {
  return rms_of(total_forward_ + d_forward, total_area_ + d_area);
}

// ---------------------------------------------------------------------------
// SMQE: the reverse term

void SmqeCost::start(std::size_t faces, bool collapsed) {
  AmqeCost::start(faces, collapsed);
  if (collapsed) return attribute_to_current_faces();
  // Every input vertex, weighted by a third of its faces' area, starts on its
  // lowest-numbered face (it lies on all of them).
  const TriMesh& mesh = in_.mesh;
  const std::size_t n = mesh.n_vertices();
  sample_point_.resize(n);
  sample_weight_.assign(n, 0.0);
  sample_d2_.assign(n, 0.0);
  face_samples_.assign(mesh.n_faces(), {});
  for (VH v : mesh.vertices()) {
    sample_point_[v.idx()] = mesh.point(v);
    FH first;
    for (FH f : mesh.vf_range(v)) {
      sample_weight_[v.idx()] += mesh.calc_face_area(f) / 3;
      if (!first.is_valid() || f.idx() < first.idx()) first = f;
    }
    if (first.is_valid()) face_samples_[first.idx()].push_back(static_cast<std::uint32_t>(v.idx()));
  }
}

void SmqeCost::attribute_to_current_faces() {
  const TriMesh& mesh = in_.mesh;
  std::vector<Vec3> points(mesh.n_vertices(), Vec3(0, 0, 0));  // deleted vertices' slots stay unused
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<FH> face_of;
  for (VH v : mesh.vertices()) points[v.idx()] = mesh.point(v);
  for (FH f : mesh.faces()) {
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (VH v : mesh.fv_range(f)) t[k++] = static_cast<std::uint32_t>(v.idx());
    triangles.push_back(t);
    face_of.push_back(f);
  }
  const SurfaceIndex current(points, triangles, IndexBuild::rebuilt_often);
  const std::size_t n = in_.input_points.size();
  sample_point_ = in_.input_points;
  sample_weight_ = in_.input_weights;
  sample_d2_.assign(n, 0.0);
  std::vector<FH> nearest(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const SurfacePoint q = current.closest(in_.input_points[i]);
    sample_d2_[i] = q.distance2;
    nearest[i] = q.triangle < face_of.size() ? face_of[q.triangle] : FH();
  });
  face_samples_.assign(mesh.n_faces(), {});
  total_reverse_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!nearest[i].is_valid() || !(sample_weight_[i] > 0)) continue;
    face_samples_[nearest[i].idx()].push_back(static_cast<std::uint32_t>(i));
    total_reverse_ += sample_weight_[i] * sample_d2_[i];
  }
}

void SmqeCost::ring_faces(const std::vector<PostFace>& post, const std::vector<FH>& pre, std::vector<FH>& ring) const {
  // Sorted lists, not linear searches: around a vertex of valence n the ring
  // has O(n) faces, and n^2 membership tests made high-valence fans quadratic.
  thread_local std::vector<FH> pre_sorted;
  pre_sorted.assign(pre.begin(), pre.end());
  std::sort(pre_sorted.begin(), pre_sorted.end());
  ring.clear();
  for (const PostFace& f : post)
    for (int k = 0; k < 3; ++k) {
      if (k == f.moved) continue;
      for (FH g : in_.mesh.vf_range(f.corners[k]))
        if (!std::binary_search(pre_sorted.begin(), pre_sorted.end(), g)) ring.push_back(g);
    }
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
}

template <class Visit>
void SmqeCost::attribute_samples(const std::vector<PostFace>& post, const std::vector<FH>& pre,
                                 const std::vector<FH>& ring, const Vec3& p, Visit visit) const {
  const TriMesh& mesh = in_.mesh;
  // Scratch reused across evaluations on this thread (this runs for every candidate).
  thread_local std::vector<std::array<Vec3, 3>> triangles;
  thread_local std::vector<FH> faces;
  thread_local std::vector<Vec3> center;
  thread_local std::vector<double> radius;
  triangles.clear();
  faces.clear();
  for (const PostFace& f : post) {
    triangles.push_back(corner_positions(mesh, f, p));
    faces.push_back(f.face);
  }
  for (FH g : ring) {
    auto gh = mesh.halfedge_handle(g);
    triangles.push_back({mesh.point(mesh.from_vertex_handle(gh)), mesh.point(mesh.to_vertex_handle(gh)),
                         mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(gh)))});
    faces.push_back(g);
  }
  // Bounding spheres let most triangles be skipped: start from the triangle
  // with the nearest centre, then test only those whose sphere can beat it.
  center.resize(triangles.size());
  radius.resize(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    center[t] = (triangles[t][0] + triangles[t][1] + triangles[t][2]) / 3;
    radius[t] = std::sqrt(std::max({(triangles[t][0] - center[t]).sqrnorm(), (triangles[t][1] - center[t]).sqrnorm(),
                                    (triangles[t][2] - center[t]).sqrnorm()}));
  }
  std::uint64_t pairs = 0;
  for (FH f : pre)
    for (std::uint32_t s : face_samples_[f.idx()]) {
      const Vec3& x = sample_point_[s];
      std::size_t best_face = 0;
      double nearest_center = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < triangles.size(); ++t) {
        const double d = (x - center[t]).sqrnorm();
        if (d < nearest_center) nearest_center = d, best_face = t;
      }
      double best = std::numeric_limits<double>::infinity();
      if (!triangles.empty()) {
        const auto& t0 = triangles[best_face];
        best = closest_point_on_triangle(x, t0[0], t0[1], t0[2]).distance2;
      }
      for (std::size_t t = 0; t < triangles.size(); ++t) {
        if (t == best_face) continue;
        const double gap = (x - center[t]).norm() - radius[t];
        if (gap > 0 && gap * gap >= best) continue;
        const double d2 = closest_point_on_triangle(x, triangles[t][0], triangles[t][1], triangles[t][2]).distance2;
        if (d2 < best || (d2 == best && t < best_face)) best = d2, best_face = t;
      }
      visit(s, faces.empty() ? FH() : faces[best_face], best);
      pairs += triangles.size();
    }
  in_.work.reverse_pairs.fetch_add(pairs, std::memory_order_relaxed);
}

Refusal SmqeCost::evaluate(VH a, VH b, const std::vector<PostFace>& post, const std::vector<FH>& pre, bool movable,
                           Vec3* p, Candidate* c) const {
  if (const Refusal why = AmqeCost::evaluate(a, b, post, pre, movable, p, c); why != Refusal::none) return why;
  thread_local std::vector<FH> ring;
  ring_faces(post, pre, ring);
  in_.work.kernel_faces.fetch_add(ring.size(), std::memory_order_relaxed);
  double delta = 0;
  attribute_samples(post, pre, ring, *p,
                    [&](std::uint32_t s, FH, double d2) { delta += sample_weight_[s] * (d2 - sample_d2_[s]); });
  c->delta_reverse = delta;
  c->cost += delta;
  return Refusal::none;
}

// The pre-kernel's samples move to their nearest face of the new
// neighbourhood; decided before the collapse changes the handles' meaning.
void SmqeCost::before_collapse(const Candidate& c, const std::vector<PostFace>& post, const std::vector<FH>& pre) {
  std::vector<FH> ring;
  moved_samples_.clear();
  ring_faces(post, pre, ring);
  attribute_samples(post, pre, ring, c.position, [&](std::uint32_t s, FH f, double d2) {
    total_reverse_ += sample_weight_[s] * (d2 - sample_d2_[s]);
    sample_d2_[s] = d2;
    moved_samples_.push_back({s, f});
  });
  for (FH f : pre) face_samples_[f.idx()].clear();
  AmqeCost::before_collapse(c, post, pre);
}

void SmqeCost::after_collapse(VH kept, const Candidate& c, std::vector<FH>& touched) {
  AmqeCost::after_collapse(kept, c, touched);
  for (auto [s, f] : moved_samples_) {
    face_samples_[f.idx()].push_back(s);
    touched.push_back(f);
  }
}

// A lone triangle's samples go to the nearest other face around anchor
// (dropped when it has none).
void SmqeCost::remove_face(FH f, VH anchor) {
  AmqeCost::remove_face(f, anchor);
  const TriMesh& mesh = in_.mesh;
  std::vector<FH> near;
  for (FH g : mesh.vf_range(anchor))
    if (g != f) near.push_back(g);
  for (std::uint32_t sample : face_samples_[f.idx()]) {
    total_reverse_ -= sample_weight_[sample] * sample_d2_[sample];
    FH best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (FH g : near) {
      std::array<Vec3, 3> x;
      int j = 0;
      for (VH v : mesh.fv_range(g)) x[j++] = mesh.point(v);
      const double d2 = closest_point_on_triangle(sample_point_[sample], x[0], x[1], x[2]).distance2;
      if (d2 < best_d2) best_d2 = d2, best = g;
    }
    if (!best.is_valid()) continue;  // anchor has no other face: the sample is dropped
    sample_d2_[sample] = best_d2;
    total_reverse_ += sample_weight_[sample] * best_d2;
    face_samples_[best.idx()].push_back(sample);
  }
  face_samples_[f.idx()].clear();
}

double SmqeCost::estimate(double d_forward, double d_reverse, double d_area) const {
  return rms_of(total_forward_ + d_forward + total_reverse_ + d_reverse, total_area_ + d_area + in_.original_area);
}

}  // namespace meshsimp
