// SPDX-License-Identifier: Apache-2.0
#include "distance/face_orientation.h"

#include <array>
#include <limits>

namespace meshsimp {

namespace {

// centroid_hit: the centroid's closest point when the caller has it, else nullptr.
bool opposes(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c, double centroid_hint,
             const SurfacePoint* centroid_hit) {
  const Vec3 n = OpenMesh::cross(b - a, c - a);
  if (OpenMesh::sqrnorm(n) == 0) return false;
  const Vec3 centroid = (a + b + c) / 3;
  const std::array<Vec3, 4> points{centroid, (centroid + a) * 0.5, (centroid + b) * 0.5, (centroid + c) * 0.5};
  int against = 0, along = 0;
  // The engine asks this at every collapse: stop as soon as the points left
  // cannot change the answer (a face lying along the surface is decided
  // after two), and bound each search by the previous point's closest point.
  double hint = centroid_hint;
  Vec3 previous(0, 0, 0);
  bool have_previous = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int left = static_cast<int>(points.size() - i);
    if (against > along + left || against + left <= along) break;
    if (have_previous) hint = (points[i] - previous).norm();
    const SurfacePoint hit = i == 0 && centroid_hit ? *centroid_hit : reference.closest(points[i], hint);
    if (hit.triangle == UINT32_MAX) continue;
    previous = hit.point, have_previous = true;
    const double d = OpenMesh::dot(n, reference.unit_normal(hit.triangle));
    if (d < 0)
      ++against;
    else if (d > 0)
      ++along;
  }
  return against > along;
}

}  // namespace

bool opposes_surface(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c,
                     double centroid_hint) {
  return opposes(reference, a, b, c, centroid_hint, nullptr);
}

bool opposes_surface(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c,
                     const SurfacePoint& centroid_hit) {
  return opposes(reference, a, b, c, std::numeric_limits<double>::infinity(), &centroid_hit);
}

}  // namespace meshsimp
