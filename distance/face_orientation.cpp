// SPDX-License-Identifier: Apache-2.0
#include "distance/face_orientation.h"

namespace meshsimp {

bool opposes_surface(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = OpenMesh::cross(b - a, c - a);
  if (OpenMesh::sqrnorm(n) == 0) return false;
  const Vec3 centroid = (a + b + c) / 3;
  int against = 0, along = 0;
  for (const Vec3& p : {centroid, (centroid + a) * 0.5, (centroid + b) * 0.5, (centroid + c) * 0.5}) {
    const SurfacePoint hit = reference.closest(p);
    if (hit.triangle == UINT32_MAX) continue;
    const double d = OpenMesh::dot(n, reference.unit_normal(hit.triangle));
    if (d < 0)
      ++against;
    else if (d > 0)
      ++along;
  }
  return against > along;
}

}  // namespace meshsimp
