// SPDX-License-Identifier: Apache-2.0
// closest_point_on_triangle against two independent references: an exact
// case analysis (plane projection when it falls inside, else the best of the
// three clamped segment projections) and a dense barycentric grid that no
// answer may beat.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "distance/point_triangle.h"

namespace meshsimp {
namespace {

enum Region { kVertexA, kVertexB, kVertexC, kEdgeAB, kEdgeBC, kEdgeCA, kFace, kRegions };

struct Reference {
  double distance2;
  Vec3 point;
  Region region;
};

struct SegmentPoint {
  double distance2, t;
  Vec3 point;
};

SegmentPoint closest_on_segment(const Vec3& p, const Vec3& s, const Vec3& e) {
  const Vec3 d = e - s;
  const double len2 = d.sqrnorm();
  double t = len2 > 0 ? OpenMesh::dot(p - s, d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 q = t == 0.0 ? s : (t == 1.0 ? e : s + t * d);
  return {(p - q).sqrnorm(), t, q};
}

Reference reference(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const std::array<std::array<Vec3, 2>, 3> edges{{{a, b}, {b, c}, {c, a}}};
  const Region edge_region[3] = {kEdgeAB, kEdgeBC, kEdgeCA};
  const Region start_vertex[3] = {kVertexA, kVertexB, kVertexC};
  const Region end_vertex[3] = {kVertexB, kVertexC, kVertexA};
  Reference best{std::numeric_limits<double>::infinity(), Vec3(0, 0, 0), kFace};
  for (int i = 0; i < 3; ++i) {
    const SegmentPoint s = closest_on_segment(p, edges[i][0], edges[i][1]);
    if (s.distance2 < best.distance2) {
      const Region r = s.t == 0.0 ? start_vertex[i] : (s.t == 1.0 ? end_vertex[i] : edge_region[i]);
      best = {s.distance2, s.point, r};
    }
  }
  const Vec3 n = OpenMesh::cross(b - a, c - a);
  const double n2 = n.sqrnorm();
  const double scale2 = std::max({(b - a).sqrnorm(), (c - a).sqrnorm(), (c - b).sqrnorm()});
  if (n2 > 1e-20 * scale2 * scale2) {
    const double h = OpenMesh::dot(p - a, n) / n2;
    const Vec3 q = p - h * n;
    // Barycentric coordinates of q by signed sub-areas.
    const double u = OpenMesh::dot(OpenMesh::cross(c - b, q - b), n) / n2;
    const double v = OpenMesh::dot(OpenMesh::cross(a - c, q - c), n) / n2;
    const double w = OpenMesh::dot(OpenMesh::cross(b - a, q - a), n) / n2;
    if (u > 0 && v > 0 && w > 0) {
      const double d2 = h * h * n2;
      if (d2 <= best.distance2) best = {d2, q, kFace};
    }
  }
  return best;
}

Vec3 random_point(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}

void expect_matches_reference(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double scale) {
  const TrianglePoint got = closest_point_on_triangle(p, a, b, c);
  const Reference want = reference(p, a, b, c);
  const double tol2 = 1e-12 * scale * scale;
  EXPECT_NEAR(got.distance2, want.distance2, tol2 + 1e-12 * want.distance2);
  EXPECT_NEAR((got.point - want.point).norm(), 0.0, 1e-9 * scale);
  EXPECT_DOUBLE_EQ(got.distance2, (p - got.point).sqrnorm());
}

TEST(PointTriangle, MatchesExactReferenceInAllSevenRegions) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> coord(-1.0, 2.0), offset(-1.0, 1.0);
  std::array<int, kRegions> hits{};
  const int trials = 5000;
  for (int t = 0; t < trials; ++t) {
    const Vec3 a = random_point(rng, -1, 1), b = random_point(rng, -1, 1), c = random_point(rng, -1, 1);
    // A point near the plane, with barycentric coordinates spread over
    // [-1, 2] so every Voronoi region gets points.
    double u = coord(rng), v = coord(rng);
    const double w = 1.0 - u - v;
    const Vec3 n = OpenMesh::cross(b - a, c - a).normalized();
    const Vec3 p = u * a + v * b + w * c + offset(rng) * n;
    const double scale = std::max({a.norm(), b.norm(), c.norm(), p.norm(), 1.0});
    expect_matches_reference(p, a, b, c, scale);
    ++hits[reference(p, a, b, c).region];
  }
  const char* names[kRegions] = {"vertex A", "vertex B", "vertex C", "edge AB", "edge BC", "edge CA", "face"};
  for (int r = 0; r < kRegions; ++r) EXPECT_GT(hits[r], 20) << "region " << names[r] << " hardly tested";
}

TEST(PointTriangle, NoGridPointIsCloser) {
  std::mt19937_64 rng(777);
  const int n = 120;  // grid resolution per side
  for (int t = 0; t < 300; ++t) {
    const Vec3 a = random_point(rng, -1, 1), b = random_point(rng, -1, 1), c = random_point(rng, -1, 1);
    const Vec3 p = random_point(rng, -2, 2);
    const TrianglePoint got = closest_point_on_triangle(p, a, b, c);
    double grid_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        const Vec3 q = (1 - u - v) * a + u * b + v * c;
        grid_min = std::min(grid_min, (p - q).sqrnorm());
      }
    EXPECT_LE(got.distance2, grid_min + 1e-12);
    // The grid is fine enough to come close to the true minimum.
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / n;
    EXPECT_LE(std::sqrt(grid_min) - std::sqrt(got.distance2), spacing + 1e-12);
  }
}

TEST(PointTriangle, ExactOnVerticesEdgesAndInterior) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(closest_point_on_triangle(a, a, b, c).distance2, 0.0);
  EXPECT_EQ(closest_point_on_triangle(b, a, b, c).distance2, 0.0);
  EXPECT_EQ(closest_point_on_triangle(c, a, b, c).distance2, 0.0);
  EXPECT_DOUBLE_EQ(closest_point_on_triangle(Vec3(0.25, 0.25, 2), a, b, c).distance2, 4.0);
  EXPECT_DOUBLE_EQ(closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c).distance2, 2.0);
  const TrianglePoint e = closest_point_on_triangle(Vec3(1, 1, 0), a, b, c);
  EXPECT_NEAR(e.point[0], 0.5, 1e-15);
  EXPECT_NEAR(e.point[1], 0.5, 1e-15);
  EXPECT_NEAR(e.distance2, 0.5, 1e-15);
}

TEST(PointTriangle, DegenerateTriangles) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> s(-0.5, 1.5);
  for (int t = 0; t < 2000; ++t) {
    const Vec3 a = random_point(rng, -1, 1), b = random_point(rng, -1, 1);
    const Vec3 p = random_point(rng, -2, 2);
    // Collinear: c on the line through a and b (inside or outside the segment).
    const Vec3 c = a + s(rng) * (b - a);
    for (const auto& tri : {std::array<Vec3, 3>{a, b, c}, std::array<Vec3, 3>{c, a, b}, std::array<Vec3, 3>{b, c, a},
                            std::array<Vec3, 3>{a, a, b}, std::array<Vec3, 3>{a, b, b}, std::array<Vec3, 3>{a, a, a}}) {
      const TrianglePoint got = closest_point_on_triangle(p, tri[0], tri[1], tri[2]);
      ASSERT_TRUE(std::isfinite(got.distance2));
      const Reference want = reference(p, tri[0], tri[1], tri[2]);
      EXPECT_NEAR(got.distance2, want.distance2, 1e-10);
      EXPECT_NEAR((got.point - want.point).norm(), 0.0, 1e-7);
    }
  }
}

}  // namespace
}  // namespace meshsimp
