// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/face_lattice.h"

#include "distance/surface_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace meshsimp {

FaceLattice make_face_lattice(int level) {
  FaceLattice lattice;
  lattice.level = level;
  const int n = 1 << level;
  std::map<std::pair<int, int>, int> index;  // lattice point (i, j) -> position
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      index[{i, j}] = static_cast<int>(lattice.barycentric.size());
      // Point (i, j) = corner0 + i/n (corner1 - corner0) + j/n (corner2 - corner0).
      lattice.barycentric.push_back({double(n - i - j) / n, double(i) / n, double(j) / n});
      lattice.corner.push_back(i == 0 && j == 0 ? 0 : i == n ? 1 : j == n ? 2 : -1);
      const auto half_or_zero = [n](int c) { return 2 * c == n || c == 0; };
      lattice.midpoint.push_back(lattice.corner.back() < 0 && half_or_zero(i) && half_or_zero(j) &&
                                 half_or_zero(n - i - j));
    }
  lattice.weight.assign(lattice.barycentric.size(), 0.0);
  const double share = 1.0 / (3.0 * n * n);  // a third of one sub-triangle's area fraction
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      for (auto p : {std::pair{i, j}, std::pair{i + 1, j}, std::pair{i, j + 1}}) lattice.weight[index[p]] += share;
      if (i + j + 2 <= n)
        for (auto p : {std::pair{i + 1, j}, std::pair{i, j + 1}, std::pair{i + 1, j + 1}})
          lattice.weight[index[p]] += share;
    }
  return lattice;
}

void sample_segment(const SurfaceIndex& original, const Vec3& a, double a_d2, const Vec3& b, double b_d2, int n,
                    EdgeSample* out) {
  const double da = std::sqrt(a_d2), db = std::sqrt(b_d2);
  bool have_previous = false;
  Vec3 previous(0, 0, 0);
  for (int s = 1; s < n; ++s) {
    const double t = double(s) / n;
    const Vec3 point = (1 - t) * a + t * b;
    double hint = std::min((point - a).norm() + da, (point - b).norm() + db);
    if (have_previous) hint = std::min(hint, (point - previous).norm());
    const SurfacePoint q = original.closest(point, hint);
    out[s - 1] = {q.distance2, q.triangle};
    previous = q.point, have_previous = true;
  }
}

double face_error(const FaceLattice& lattice, const std::array<Vec3, 3>& x, const std::array<double, 3>& d2,
                  const SurfaceIndex& original, Facing* facing, const std::array<SideSamples, 3>* sides) {
  const Vec3 normal = OpenMesh::cross(x[1] - x[0], x[2] - x[0]);
  const double area = 0.5 * normal.norm();
  if (!(area > 0)) return 0;
  const int n = 1 << lattice.level;
  const std::array<double, 3> d{std::sqrt(d2[0]), std::sqrt(d2[1]), std::sqrt(d2[2])};
  double sum = 0;
  bool have_previous = false;
  Vec3 previous(0, 0, 0);  // closest original point of the previous queried sample
  for (std::size_t i = 0; i < lattice.weight.size(); ++i) {
    double value;
    if (lattice.corner[i] >= 0) {
      value = d2[lattice.corner[i]];
    } else {
      const auto& w = lattice.barycentric[i];
      // Side k (corner k -> k + 1) holds the points without corner k + 2.
      const int k = w[2] == 0 ? 0 : w[0] == 0 ? 1 : w[1] == 0 ? 2 : -1;
      EdgeSample sample;
      if (sides && k >= 0 && (*sides)[k].first) {
        sample = (*sides)[k].at(static_cast<int>(std::lround(w[(k + 1) % 3] * n)), n);
      } else {
        const Vec3 point = w[0] * x[0] + w[1] * x[1] + w[2] * x[2];
        // Known points of the original surface bound the sample's distance: each
        // corner's nearest point, and the previous queried sample's.
        double hint = std::numeric_limits<double>::infinity();
        for (int c = 0; c < 3; ++c) hint = std::min(hint, (point - x[c]).norm() + d[c]);
        if (have_previous) hint = std::min(hint, (point - previous).norm());
        const SurfacePoint q = original.closest(point, hint);
        sample = {q.distance2, q.triangle};
        previous = q.point, have_previous = true;
      }
      value = sample.d2;
      if (facing) {
        const double side = OpenMesh::dot(normal, original.unit_normal(sample.triangle));
        (side >= 0 ? facing->agree : facing->disagree) += lattice.weight[i];
        if (lattice.midpoint[i]) (side >= 0 ? facing->midpoints_agree : facing->midpoints_disagree) += lattice.weight[i];
      }
    }
    sum += lattice.weight[i] * value;
  }
  return area * sum;
}

ForwardError forward_error(const TriMesh& mesh, const SurfaceIndex& original, int level) {
  const FaceLattice lattice = make_face_lattice(level);
  ForwardError e;
  for (auto f : mesh.faces()) {
    std::array<Vec3, 3> x;
    std::array<double, 3> d2;
    int k = 0;
    for (auto v : mesh.fv_range(f)) x[k] = mesh.point(v), d2[k] = original.closest(x[k]).distance2, ++k;
    e.integral2 += face_error(lattice, x, d2, original);
    e.area += 0.5 * OpenMesh::cross(x[1] - x[0], x[2] - x[0]).norm();
  }
  e.amqe = e.area > 0 ? e.integral2 / e.area : 0;
  return e;
}

}  // namespace meshsimp
