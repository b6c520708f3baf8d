// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "distance/surface_index.h"

namespace meshsimp {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;
using HH = TriMesh::HalfedgeHandle;

std::vector<Quadric> vertex_quadrics(const TriMesh& mesh, double boundary_weight) {
  std::vector<Quadric> quadric(mesh.n_vertices(), Quadric{});
  for (FH f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const Vec3 &a = mesh.point(mesh.to_vertex_handle(h)),
               &b = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))),
               &c = mesh.point(mesh.from_vertex_handle(h));
    const Vec3 n = triangle_normal(a, b, c);
    const double len = n.norm();
    if (!(len > 0)) continue;
    const Quadric q = Quadric::plane(n / len, a, len / 6);  // area/3 = |n|/6
    for (VH v : mesh.fv_range(f)) quadric[v.idx()] += q;
  }
  if (boundary_weight > 0)
    for (HH h : mesh.halfedges()) {
      if (!mesh.is_boundary(h)) continue;
      const FH f = mesh.face_handle(mesh.opposite_halfedge_handle(h));
      const VH va = mesh.from_vertex_handle(h), vb = mesh.to_vertex_handle(h);
      const Vec3 e = mesh.point(vb) - mesh.point(va);
      auto fh = mesh.halfedge_handle(f);
      Vec3 n = triangle_normal(mesh.point(mesh.to_vertex_handle(fh)),
                               mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(fh))),
                               mesh.point(mesh.from_vertex_handle(fh)));
      Vec3 m = OpenMesh::cross(e, n);
      const double len = m.norm();
      if (!(len > 0)) continue;
      const Quadric q = Quadric::plane(m / len, mesh.point(va), boundary_weight * e.sqrnorm());
      quadric[va.idx()] += q;
      quadric[vb.idx()] += q;
    }
  return quadric;
}

Vec3 collapse_position(const TriMesh& mesh, const std::vector<Quadric>& quadrics, VH a, VH b, bool keep_a,
                       bool keep_b) {
  if (keep_a) return mesh.point(a);
  if (keep_b) return mesh.point(b);
  return quadric_minimizer(quadrics[a.idx()] + quadrics[b.idx()], 0.5 * (mesh.point(a) + mesh.point(b)));
}

Vec3 refine_position(const TriMesh& mesh, const SurfaceIndex& original, const FaceLattice& lattice,
                     const std::vector<PostFace>& post, const std::vector<double>& vertex_d2, int iterations, Vec3 p) {
  for (int iteration = 0; iteration < iterations; ++iteration) {
    Vec3 sum(0, 0, 0);
    double weight_sum = 0;
    for (const PostFace& f : post) {
      const std::array<Vec3, 3> x = corner_positions(mesh, f, p);
      const double area = 0.5 * triangle_normal(x[0], x[1], x[2]).norm();
      bool have_previous = false;
      Vec3 previous(0, 0, 0);
      for (std::size_t i = 0; i < lattice.weight.size(); ++i) {
        const auto& w = lattice.barycentric[i];
        const double shape = w[f.moved];
        if (shape == 0) continue;
        const Vec3 point = w[0] * x[0] + w[1] * x[1] + w[2] * x[2];
        // Bound the search by the unmoved corners' nearest points and the
        // previous sample's, as face_error does.
        double hint = have_previous ? (point - previous).norm() : std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k)
          if (k != f.moved) hint = std::min(hint, (point - x[k]).norm() + std::sqrt(vertex_d2[f.corners[k].idx()]));
        const SurfacePoint q = original.closest(point, hint);
        previous = q.point;
        have_previous = true;
        const double weight = area * lattice.weight[i] * shape;
        sum += weight * (q.point - point);
        weight_sum += weight;
      }
    }
    if (!(weight_sum > 0)) break;
    p += sum / weight_sum;
  }
  return p;
}

}  // namespace meshsimp
