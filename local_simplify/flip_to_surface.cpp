// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/flip_to_surface.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "distance/face_orientation.h"
#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "local_simplify/face_lattice.h"

namespace meshsimp {

namespace {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;
using Triangle = std::array<Vec3, 3>;

Triangle corners(const TriMesh& mesh, FH f) {
  Triangle t;
  int k = 0;
  for (VH v : mesh.fv_range(f)) t[k++] = mesh.point(v);
  return t;
}

// The original-surface distances a round needs again and again, queried once:
// every vertex's, and the inner lattice samples of every edge. The vertices do
// not move during a round, so a face's forward term only queries its interior
// samples and, for a new diagonal, that diagonal's.
struct RoundSamples {
  const TriMesh& mesh;
  const SurfaceIndex& original;
  const FaceLattice& lattice;
  int n;                                // lattice steps per side
  std::vector<double> vertex_d2;        // by vertex index
  std::vector<EdgeSample> edge_inner;   // by edge index, n - 1 each, from halfedge 0's tail

  void sample_edge(EH e) {
    const HH h = mesh.halfedge_handle(e, 0);
    const VH a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
    sample_segment(original, mesh.point(a), vertex_d2[a.idx()], mesh.point(b), vertex_d2[b.idx()], n,
                   &edge_inner[static_cast<std::size_t>(e.idx()) * (n - 1)]);
  }
  // Side u -> v of a face, read from the mesh's edge u-v.
  SideSamples side(VH u, VH v) const {
    if (n == 1) return {};
    const HH h = mesh.find_halfedge(u, v);
    const EH e = mesh.edge_handle(h);
    return {&edge_inner[static_cast<std::size_t>(e.idx()) * (n - 1)], h != mesh.halfedge_handle(e, 0)};
  }
  double face_term(const std::array<VH, 3>& v, const std::array<SideSamples, 3>& sides) const {
    const std::array<Vec3, 3> x{mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2])};
    return face_error(lattice, x, {vertex_d2[v[0].idx()], vertex_d2[v[1].idx()], vertex_d2[v[2].idx()]}, original,
                      nullptr, &sides);
  }
};

// What flipping one edge would do, computed from the mesh as it is: the two
// new faces' forward terms, the energy change, and where each of the two old
// faces' original points goes. `time` is the flip count it was computed at.
struct Proposal {
  bool evaluated = false, valid = false;
  std::size_t time = 0;
  double forward0 = 0, forward1 = 0, delta = 0;
  std::vector<EdgeSample> diagonal;                      // inner samples c -> d
  std::vector<std::pair<std::uint8_t, double>> moved;  // per point of (f0, f1): new face 0/1, d^2
};

}  // namespace

FlipResult flip_to_surface(TriMesh& mesh, const SurfaceIndex& original, const std::vector<Vec3>& reverse_points,
                           const std::vector<double>& reverse_weights, const FlipOptions& options) {
  FlipResult result;
  if (mesh.n_faces() == 0 || options.passes <= 0) return result;
  const FaceLattice lattice = make_face_lattice(std::clamp(options.level, 0, 6));
  const double min_cos = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  auto frozen = [&](VH v) { return !options.frozen.empty() && options.frozen[v.idx()]; };

  RoundSamples samples{mesh, original, lattice, 1 << lattice.level, {}, {}};
  samples.vertex_d2.resize(mesh.n_vertices());
  tbb::parallel_for(std::size_t(0), mesh.n_vertices(), [&](std::size_t v) {
    samples.vertex_d2[v] = original.closest(mesh.point(VH(static_cast<int>(v)))).distance2;
  });
  samples.edge_inner.resize(mesh.n_edges() * static_cast<std::size_t>(samples.n - 1));
  if (samples.n > 1)
    tbb::parallel_for(std::size_t(0), mesh.n_edges(),
                      [&](std::size_t e) { samples.sample_edge(EH(static_cast<int>(e))); });

  // Forward terms of the faces, and each original point's nearest face.
  std::vector<double> forward(mesh.n_faces());
  tbb::parallel_for(std::size_t(0), mesh.n_faces(), [&](std::size_t fi) {
    const HH h = mesh.halfedge_handle(FH(static_cast<int>(fi)));
    const std::array<VH, 3> v{mesh.from_vertex_handle(h), mesh.to_vertex_handle(h),
                              mesh.to_vertex_handle(mesh.next_halfedge_handle(h))};
    forward[fi] = samples.face_term(v, {samples.side(v[0], v[1]), samples.side(v[1], v[2]), samples.side(v[2], v[0])});
  });
  std::vector<double> d2(reverse_points.size());
  std::vector<std::uint32_t> nearest(reverse_points.size());
  {
    const SurfaceIndex current(mesh, IndexBuild::rebuilt_often);  // triangle t is face t
    tbb::parallel_for(std::size_t(0), reverse_points.size(), [&](std::size_t i) {
      const SurfacePoint q = current.closest(reverse_points[i]);
      d2[i] = q.distance2;
      nearest[i] = q.triangle;
    });
  }
  std::vector<std::vector<std::uint32_t>> attributed(mesh.n_faces());
  for (std::uint32_t i = 0; i < nearest.size(); ++i) attributed[nearest[i]].push_back(i);
  for (double e : forward) result.energy_before += e;
  for (std::size_t i = 0; i < d2.size(); ++i) result.energy_before += reverse_weights[i] * d2[i];

  // The quad (a, d, b, c) around edge e: (a, b, c) and (b, a, d) now, the
  // other diagonal gives (a, d, c) and (d, b, c).
  struct Quad {
    VH a, b, c, d;
    FH f0, f1;
  };
  auto quad = [&](EH e) {
    const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    return Quad{mesh.from_vertex_handle(h0), mesh.to_vertex_handle(h0),
                mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)),
                mesh.to_vertex_handle(mesh.next_halfedge_handle(h1)), mesh.face_handle(h0), mesh.face_handle(h1)};
  };
  // Pure: reads the mesh, the samples and the per-face state, writes only `out`.
  auto evaluate = [&](EH e, std::size_t time, Proposal& out) {
    out.evaluated = true;
    out.valid = false;
    out.time = time;
    const Quad q = quad(e);
    if (frozen(q.a) || frozen(q.b) || frozen(q.c) || frozen(q.d)) return;
    const Triangle t0{mesh.point(q.a), mesh.point(q.d), mesh.point(q.c)},
        t1{mesh.point(q.d), mesh.point(q.b), mesh.point(q.c)};
    const Triangle o0 = corners(mesh, q.f0), o1 = corners(mesh, q.f1);
    const Vec3 n0 = OpenMesh::cross(o0[1] - o0[0], o0[2] - o0[0]), n1 = OpenMesh::cross(o1[1] - o1[0], o1[2] - o1[0]);
    for (const Triangle& t : {t0, t1}) {
      const Vec3 n = OpenMesh::cross(t[1] - t[0], t[2] - t[0]);
      const double len = n.norm();
      const double edges2 = (t[1] - t[0]).sqrnorm() + (t[2] - t[1]).sqrnorm() + (t[0] - t[2]).sqrnorm();
      if (!(len > 1e-6 * edges2)) return;
      for (const Vec3& m : {n0, n1})
        if (OpenMesh::dot(n, m) < min_cos * len * m.norm()) return;
    }
    const int n = samples.n;
    out.diagonal.resize(static_cast<std::size_t>(n - 1));
    sample_segment(original, t0[2], samples.vertex_d2[q.c.idx()], t0[1], samples.vertex_d2[q.d.idx()], n,
                   out.diagonal.data());
    const SideSamples dc{n > 1 ? out.diagonal.data() : nullptr, true}, cd{n > 1 ? out.diagonal.data() : nullptr, false};
    out.forward0 = samples.face_term({q.a, q.d, q.c}, {samples.side(q.a, q.d), dc, samples.side(q.c, q.a)});
    out.forward1 = samples.face_term({q.d, q.b, q.c}, {samples.side(q.d, q.b), samples.side(q.b, q.c), cd});
    out.delta = out.forward0 + out.forward1 - forward[q.f0.idx()] - forward[q.f1.idx()];
    out.moved.clear();
    for (FH f : {q.f0, q.f1})
      for (std::uint32_t s : attributed[f.idx()]) {
        const double e0 = closest_point_on_triangle(reverse_points[s], t0[0], t0[1], t0[2]).distance2;
        const double e1 = closest_point_on_triangle(reverse_points[s], t1[0], t1[1], t1[2]).distance2;
        out.moved.push_back(e0 <= e1 ? std::pair<std::uint8_t, double>{0, e0} : std::pair<std::uint8_t, double>{1, e1});
        out.delta += reverse_weights[s] * (out.moved.back().second - d2[s]);
      }
    out.valid = out.delta < -1e-12 * (forward[q.f0.idx()] + forward[q.f1.idx()]);
    // No flip may turn a face against the original (what `meshsimp check --reference` counts).
    // The corners' distances bound each centroid's (only the search's start).
    auto centroid_bound = [&](const Triangle& t, std::array<VH, 3> v) {
      const Vec3 centroid = (t[0] + t[1] + t[2]) / 3;
      double bound = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k)
        bound = std::min(bound, (centroid - t[k]).norm() + std::sqrt(samples.vertex_d2[v[k].idx()]));
      return bound;
    };
    if (out.valid)
      out.valid = !opposes_surface(original, t0[0], t0[1], t0[2], centroid_bound(t0, {q.a, q.d, q.c})) &&
                  !opposes_surface(original, t1[0], t1[1], t1[2], centroid_bound(t1, {q.d, q.b, q.c}));
  };

  // Each pass visits the edges in index order and flips where it pays, as a
  // sequential sweep would. A proposal depends only on its two faces (the
  // vertices do not move), so proposals are computed in parallel up front and
  // recomputed at their turn only if a flip before it in the pass touched one
  // of those faces; a later pass recomputes only those edges too.
  std::vector<Proposal> proposal(mesh.n_edges());
  std::vector<std::size_t> touched(mesh.n_faces(), 0);  // flip count when a face last changed (1-based)
  std::size_t time = 1;
  auto stale = [&](EH e) {
    const Proposal& p = proposal[e.idx()];
    const Quad q = quad(e);
    return !p.evaluated || touched[q.f0.idx()] > p.time || touched[q.f1.idx()] > p.time;
  };
  std::vector<EH> todo;
  for (int pass = 0; pass < options.passes; ++pass) {
    todo.clear();
    for (EH e : mesh.edges())
      if (!mesh.is_boundary(e) && stale(e)) todo.push_back(e);
    tbb::parallel_for(std::size_t(0), todo.size(), [&](std::size_t i) { evaluate(todo[i], time, proposal[todo[i].idx()]); });
    std::size_t flips = 0;
    for (EH e : mesh.edges()) {
      if (mesh.is_boundary(e)) continue;
      if (stale(e)) evaluate(e, time, proposal[e.idx()]);
      const Proposal& p = proposal[e.idx()];
      if (!p.valid || !mesh.is_flip_ok(e)) continue;
      const Quad q = quad(e);
      mesh.flip(e);
      ++time;
      // The faces keep their handles; find which one is (a, d, c).
      bool f0_is_t0 = false;
      for (VH v : mesh.fv_range(q.f0)) f0_is_t0 |= v == q.a;
      const FH g0 = f0_is_t0 ? q.f0 : q.f1, g1 = f0_is_t0 ? q.f1 : q.f0;
      forward[g0.idx()] = p.forward0;
      forward[g1.idx()] = p.forward1;
      touched[q.f0.idx()] = touched[q.f1.idx()] = time;
      // Edge e is now c-d: its inner samples are the diagonal's.
      if (samples.n > 1) {
        EdgeSample* inner = &samples.edge_inner[static_cast<std::size_t>(e.idx()) * (samples.n - 1)];
        const bool from_c = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)) == q.c;
        for (int s = 0; s < samples.n - 1; ++s) inner[s] = p.diagonal[from_c ? s : samples.n - 2 - s];
      }
      std::vector<std::uint32_t> points = std::move(attributed[q.f0.idx()]);
      points.insert(points.end(), attributed[q.f1.idx()].begin(), attributed[q.f1.idx()].end());
      attributed[q.f0.idx()].clear();
      attributed[q.f1.idx()].clear();
      for (std::size_t k = 0; k < points.size(); ++k) {
        const std::uint32_t s = points[k];
        d2[s] = p.moved[k].second;
        attributed[(p.moved[k].first == 0 ? g0 : g1).idx()].push_back(s);
      }
      ++flips;
    }
    result.flips += flips;
    if (flips == 0) break;
  }
  for (double e : forward) result.energy_after += e;
  for (std::size_t i = 0; i < d2.size(); ++i) result.energy_after += reverse_weights[i] * d2[i];
  return result;
}

}  // namespace meshsimp
