// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/flip_to_surface.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "local_simplify/face_lattice.h"

namespace meshsimp {

namespace {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using HH = TriMesh::HalfedgeHandle;
using Triangle = std::array<Vec3, 3>;

double area2(const Triangle& t) { return OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm(); }

// Forward term of one triangle: area x lattice quadrature of d^2 to the original.
double forward_term(const Triangle& t, const SurfaceIndex& original, const FaceLattice& lattice) {
  const double area = 0.5 * area2(t);
  double sum = 0;
  bool have_previous = false;
  Vec3 previous(0, 0, 0);
  for (std::size_t i = 0; i < lattice.weight.size(); ++i) {
    const auto& w = lattice.barycentric[i];
    const Vec3 p = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
    // The previous sample's closest point bounds this one's distance.
    const double hint = have_previous ? (p - previous).norm() : std::numeric_limits<double>::infinity();
    const SurfacePoint q = original.closest(p, hint);
    previous = q.point;
    have_previous = true;
    sum += lattice.weight[i] * q.distance2;
  }
  return area * sum;
}

Triangle corners(const TriMesh& mesh, FH f) {
  Triangle t;
  int k = 0;
  for (VH v : mesh.fv_range(f)) t[k++] = mesh.point(v);
  return t;
}

}  // namespace

FlipResult flip_to_surface(TriMesh& mesh, const SurfaceIndex& original, const std::vector<Vec3>& reverse_points,
                           const std::vector<double>& reverse_weights, const FlipOptions& options) {
  FlipResult result;
  if (mesh.n_faces() == 0 || options.passes <= 0) return result;
  const FaceLattice lattice = make_face_lattice(std::clamp(options.level, 0, 6));
  const double min_cos = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  auto frozen = [&](VH v) { return !options.frozen.empty() && options.frozen[v.idx()]; };

  // Forward terms of the faces, and each original point's nearest face.
  std::vector<double> forward(mesh.n_faces());
  tbb::parallel_for(std::size_t(0), mesh.n_faces(), [&](std::size_t f) {
    forward[f] = forward_term(corners(mesh, FH(static_cast<int>(f))), original, lattice);
  });
  std::vector<double> d2(reverse_points.size());
  std::vector<std::uint32_t> nearest(reverse_points.size());
  {
    const SurfaceIndex current(mesh);  // triangle t is face t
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

  std::vector<std::uint32_t> points;
  for (int pass = 0; pass < options.passes; ++pass) {
    std::size_t flips = 0;
    for (auto e : mesh.edges()) {
      if (mesh.is_boundary(e) || !mesh.is_flip_ok(e)) continue;
      const HH h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
      const VH a = mesh.from_vertex_handle(h0), b = mesh.to_vertex_handle(h0);
      const VH c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0));
      const VH d = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
      if (frozen(a) || frozen(b) || frozen(c) || frozen(d)) continue;
      const FH f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
      // (a, b, c) and (b, a, d) around the quad (a, d, b, c): the other
      // diagonal gives (a, d, c) and (d, b, c).
      const Triangle t0{mesh.point(a), mesh.point(d), mesh.point(c)}, t1{mesh.point(d), mesh.point(b), mesh.point(c)};
      const Triangle o0 = corners(mesh, f0), o1 = corners(mesh, f1);
      const Vec3 n0 = OpenMesh::cross(o0[1] - o0[0], o0[2] - o0[0]), n1 = OpenMesh::cross(o1[1] - o1[0], o1[2] - o1[0]);
      bool valid = true;
      for (const Triangle& t : {t0, t1}) {
        const Vec3 n = OpenMesh::cross(t[1] - t[0], t[2] - t[0]);
        const double len = n.norm();
        const double edges2 = (t[1] - t[0]).sqrnorm() + (t[2] - t[1]).sqrnorm() + (t[0] - t[2]).sqrnorm();
        if (!(len > 1e-6 * edges2)) valid = false;
        for (const Vec3& m : {n0, n1})
          if (OpenMesh::dot(n, m) < min_cos * len * m.norm()) valid = false;
      }
      if (!valid) continue;
      const double f_new0 = forward_term(t0, original, lattice), f_new1 = forward_term(t1, original, lattice);
      double delta = f_new0 + f_new1 - forward[f0.idx()] - forward[f1.idx()];
      points.clear();
      for (FH f : {f0, f1}) points.insert(points.end(), attributed[f.idx()].begin(), attributed[f.idx()].end());
      std::vector<std::pair<int, double>> moved(points.size());
      for (std::size_t k = 0; k < points.size(); ++k) {
        const std::uint32_t s = points[k];
        const double q0 = closest_point_on_triangle(reverse_points[s], t0[0], t0[1], t0[2]).distance2;
        const double q1 = closest_point_on_triangle(reverse_points[s], t1[0], t1[1], t1[2]).distance2;
        moved[k] = q0 <= q1 ? std::pair{0, q0} : std::pair{1, q1};
        delta += reverse_weights[s] * (moved[k].second - d2[s]);
      }
      if (!(delta < -1e-12 * (forward[f0.idx()] + forward[f1.idx()]))) continue;
      mesh.flip(e);
      // The faces keep their handles; find which one is (a, d, c).
      bool f0_is_t0 = false;
      for (VH v : mesh.fv_range(f0)) f0_is_t0 |= v == a;
      const FH g0 = f0_is_t0 ? f0 : f1, g1 = f0_is_t0 ? f1 : f0;
      forward[g0.idx()] = f_new0;
      forward[g1.idx()] = f_new1;
      attributed[f0.idx()].clear();
      attributed[f1.idx()].clear();
      for (std::size_t k = 0; k < points.size(); ++k) {
        const std::uint32_t s = points[k];
        d2[s] = moved[k].second;
        attributed[(moved[k].first == 0 ? g0 : g1).idx()].push_back(s);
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
