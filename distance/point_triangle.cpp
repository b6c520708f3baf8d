// SPDX-License-Identifier: Apache-2.0
#include "distance/point_triangle.h"

namespace meshsimp {

// Ericson's region test: find the Voronoi region of p (3 vertices, 3 edges,
// interior) with dot products only, so no division happens before the region
// is known and degenerate triangles still give a closest point.
TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  auto result = [&p](const Vec3& q) { return TrianglePoint{(p - q).sqrnorm(), q}; };
  if (d1 <= 0 && d2 <= 0) return result(a);

  const Vec3 bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return result(b);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {  // d1 - d3 = |ab|^2
    const double v = d1 / (d1 - d3);
    return result(a + v * ab);
  }

  const Vec3 cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return result(c);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {  // d2 - d6 = |ac|^2
    const double w = d2 / (d2 - d6);
    return result(a + w * ac);
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0 && (d4 - d3) + (d5 - d6) > 0) {  // = |bc|^2
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return result(b + w * (c - b));
  }

  const double sum = va + vb + vc;
  // sum = |ab x ac|^2, computed with cancellation: for a sliver (sin^2 of its
  // angle below ~1e-12) v and w below would be noise; its edges are within
  // 1e-6 of its extent from every point of it.
  if (!(sum > 1e-12 * ab.sqrnorm() * ac.sqrnorm())) {
    // Degenerate (collinear) triangle whose tests fell through: the closest
    // point lies on one of its edges.
    auto on_segment = [&p](const Vec3& s, const Vec3& t) {
      const Vec3 st = t - s;
      const double len2 = st.sqrnorm();
      double u = len2 > 0 ? OpenMesh::dot(p - s, st) / len2 : 0;
      u = u < 0 ? 0 : (u > 1 ? 1 : u);
      const Vec3 q = s + u * st;
      return TrianglePoint{(p - q).sqrnorm(), q};
    };
    TrianglePoint best = on_segment(a, b);
    for (const TrianglePoint& t : {on_segment(b, c), on_segment(c, a)})
      if (t.distance2 < best.distance2) best = t;
    return best;
  }
  const double denom = 1.0 / sum;
  const double v = vb * denom, w = vc * denom;
  return result(a + ab * v + ac * w);
}

}  // namespace meshsimp
