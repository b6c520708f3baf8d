// SPDX-License-Identifier: Apache-2.0
// Exact closest point on a triangle (Ericson, Real-Time Collision Detection,
// 5.1.5), in double precision. Every distance in meshsimp goes through this.
#pragma once

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct TrianglePoint {
  double distance2;  // squared distance from the query point
  Vec3 point;        // the closest point on the triangle
};

TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace meshsimp
