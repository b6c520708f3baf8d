// SPDX-License-Identifier: Apache-2.0
#include "distance/triangle_intersect.h"

namespace meshsimp {

namespace {

// Does segment p-q cross the interior of triangle t? dp/dq are the signed
// plane distances (scaled by the normal's length) of p and q; an endpoint
// known to be a corner of t passes 0 exactly.
bool segment_crosses(const Vec3& p, const Vec3& q, double dp, double dq, const Vec3 t[3], const Vec3& n) {
  if (!(dp * dq < 0)) return false;  // same side, touching or coplanar
  const double s = dp / (dp - dq);
  const Vec3 x = p + (q - p) * s;
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = t[k];
    const Vec3& b = t[(k + 1) % 3];
    if (!(OpenMesh::dot(n, OpenMesh::cross(b - a, x - a)) > 0)) return false;
  }
  return true;
}

// Edges of `a` through `b`; shared[k] >= 0 when a's corner k is b's corner.
bool edges_cross(const Vec3 a[3], const Vec3 b[3], const int shared[3]) {
  const Vec3 n = OpenMesh::cross(b[1] - b[0], b[2] - b[0]);
  if (!(OpenMesh::sqrnorm(n) > 0)) return false;
  double d[3];
  for (int k = 0; k < 3; ++k) d[k] = shared[k] >= 0 ? 0.0 : OpenMesh::dot(n, a[k] - b[0]);
  for (int k = 0; k < 3; ++k)
    if (segment_crosses(a[k], a[(k + 1) % 3], d[k], d[(k + 1) % 3], b, n)) return true;
  return false;
}

}  // namespace

bool triangles_intersect(const Vec3 a[3], const Vec3 b[3], const int shared[3]) {
  int shared_b[3] = {-1, -1, -1};
  int count = 0;
  for (int k = 0; k < 3; ++k)
    if (shared[k] >= 0) {
      shared_b[shared[k]] = k;
      ++count;
    }
  if (count >= 2) return false;  // neighbours across an edge (or the same triangle)
  return edges_cross(a, b, shared) || edges_cross(b, a, shared_b);
}

}  // namespace meshsimp
