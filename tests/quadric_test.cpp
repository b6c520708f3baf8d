// SPDX-License-Identifier: Apache-2.0
// Quadric arithmetic and the minimiser with Lindstrom's SVD fallback (thesis
// eq. 4.28): full rank (cube corner), rank 2 (crease line), rank 1 (plane),
// rank 0, and a nearly-degenerate pair that must be treated as rank 1.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "local_simplify/quadric.h"

namespace meshsimp {
namespace {

Vec3 unit(Vec3 v) { return v / v.norm(); }

// An orthonormal frame, rotated away from the axes so no coefficient is 0.
std::array<Vec3, 3> rotated_frame() {
  const Vec3 a = unit(Vec3(1, 2, 3));
  const Vec3 b = unit(OpenMesh::cross(a, Vec3(-2, 0.5, 1)));
  return {a, b, OpenMesh::cross(a, b)};
}

double plane_distance(const Vec3& n, const Vec3& point, const Vec3& x) { return OpenMesh::dot(n, x - point); }

TEST(Quadric, PlaneValueIsWeightedSquaredDistance) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int i = 0; i < 100; ++i) {
    const Vec3 n = unit(Vec3(u(rng), u(rng), u(rng))), point(u(rng), u(rng), u(rng)), x(u(rng), u(rng), u(rng));
    const double w = 0.5 + std::abs(u(rng));
    const double d = plane_distance(n, point, x);
    EXPECT_NEAR(Quadric::plane(n, point, w)(x), w * d * d, 1e-12 * (1 + w * d * d));
    // Sums evaluate to sums.
    const Vec3 m = unit(Vec3(u(rng), u(rng), u(rng)));
    const double e = plane_distance(m, point, x);
    const Quadric q = Quadric::plane(n, point, w) + Quadric::plane(m, point, 2.0);
    EXPECT_NEAR(q(x), w * d * d + 2 * e * e, 1e-12 * (1 + w * d * d + 2 * e * e));
    Quadric r = Quadric::plane(n, point, w);
    r += Quadric::plane(m, point, 2.0);
    EXPECT_EQ(r(x), q(x));
  }
  // Never negative, even where rounding would make it so.
  const Vec3 n = unit(Vec3(1, 1, 1));
  EXPECT_GE(Quadric::plane(n, Vec3(0.1, 0.2, 0.3), 1.0)(Vec3(0.1, 0.2, 0.3)), 0.0);
  EXPECT_EQ(Quadric{}(Vec3(1, 2, 3)), 0.0);
}

TEST(Quadric, MinimizerOfThreeOrthogonalPlanesIsTheirCorner) {
  // Axis-aligned cube corner.
  const Vec3 corner(1, 2, 3);
  Quadric q = Quadric::plane(Vec3(1, 0, 0), corner, 1) + Quadric::plane(Vec3(0, 1, 0), corner, 2) +
              Quadric::plane(Vec3(0, 0, -1), corner, 0.5);
  for (const Vec3& fallback : {Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(-100, 50, 7)}) {
    const Vec3 x = quadric_minimizer(q, fallback);
    EXPECT_NEAR((x - corner).norm(), 0.0, 1e-9) << x;
    EXPECT_NEAR(q(x), 0.0, 1e-12);
  }
  // Rotated cube corner, far from the origin.
  const auto f = rotated_frame();
  const Vec3 c(10, -20, 30);
  q = Quadric::plane(f[0], c, 1) + Quadric::plane(f[1], c, 1) + Quadric::plane(f[2], c, 1);
  const Vec3 x = quadric_minimizer(q, Vec3(9, -19, 31));
  EXPECT_NEAR((x - c).norm(), 0.0, 1e-9) << x;
  EXPECT_NEAR(q(x), 0.0, 1e-12);
}

TEST(Quadric, RankOneMinimizerIsTheProjectionOfTheFallback) {
  const Vec3 n = unit(Vec3(1, 2, 3)), point(0.5, -1, 2);
  for (double w : {1e-3, 1.0, 1e3}) {
    const Quadric q = Quadric::plane(n, point, w);
    for (const Vec3& fallback : {Vec3(0, 0, 0), Vec3(3, 4, -5), Vec3(0.5, -1, 2)}) {
      const Vec3 expected = fallback - plane_distance(n, point, fallback) * n;
      const Vec3 x = quadric_minimizer(q, fallback);
      EXPECT_NEAR((x - expected).norm(), 0.0, 1e-9) << "w " << w << ": " << x << " vs " << expected;
      EXPECT_NEAR(q(x), 0.0, 1e-12 * w);
    }
  }
  // Several weights of the same plane: still rank 1.
  const Quadric q = Quadric::plane(n, point, 1) + Quadric::plane(-n, point, 3) + Quadric::plane(n, point, 0.25);
  const Vec3 fallback(7, 7, 7);
  const Vec3 x = quadric_minimizer(q, fallback);
  EXPECT_NEAR((x - (fallback - plane_distance(n, point, fallback) * n)).norm(), 0.0, 1e-9);
}

TEST(Quadric, RankTwoMinimizerIsTheProjectionOntoTheCreaseLine) {
  // Two planes through `point` with normals f[0], f[1]: their line is
  // point + t f[2].
  const auto f = rotated_frame();
  const Vec3 point(1, -2, 0.5);
  for (double angle_deg : {90.0, 30.0, 150.0}) {
    const double a = angle_deg * M_PI / 180;
    const Vec3 n2 = std::cos(a) * f[0] + std::sin(a) * f[1];  // angle between the planes
    const Quadric q = Quadric::plane(f[0], point, 1) + Quadric::plane(n2, point, 2);
    for (const Vec3& fallback : {Vec3(0, 0, 0), Vec3(5, 5, -5), point + 3.0 * f[2]}) {
      const Vec3 expected = point + OpenMesh::dot(fallback - point, f[2]) * f[2];
      const Vec3 x = quadric_minimizer(q, fallback);
      EXPECT_NEAR((x - expected).norm(), 0.0, 1e-9) << angle_deg << " deg: " << x << " vs " << expected;
      EXPECT_NEAR(q(x), 0.0, 1e-12);
    }
  }
}

TEST(Quadric, MinimizerOfConsistentPlanesHasZeroValue) {
  // Many planes through one point (a cone apex): full rank, value 0 there.
  const Vec3 apex(0.3, 0.7, -1.1);
  Quadric q;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    q += Quadric::plane(unit(Vec3(std::cos(a), std::sin(a), 0.7)), apex, 1.0 + i);
  }
  const Vec3 x = quadric_minimizer(q, Vec3(0, 0, 0));
  EXPECT_NEAR((x - apex).norm(), 0.0, 1e-9);
  EXPECT_NEAR(q(x), 0.0, 1e-12);
  // An inconsistent set (a box's opposite faces): the minimiser is the centre
  // and the value is the known residual 2 * 1^2 per axis pair.
  const Quadric box =
      Quadric::plane(Vec3(1, 0, 0), Vec3(1, 0, 0), 1) + Quadric::plane(Vec3(1, 0, 0), Vec3(-1, 0, 0), 1) +
      Quadric::plane(Vec3(0, 1, 0), Vec3(0, 1, 0), 1) + Quadric::plane(Vec3(0, 1, 0), Vec3(0, -1, 0), 1) +
      Quadric::plane(Vec3(0, 0, 1), Vec3(0, 0, 1), 1) + Quadric::plane(Vec3(0, 0, 1), Vec3(0, 0, -1), 1);
  const Vec3 centre = quadric_minimizer(box, Vec3(0.4, -0.3, 0.2));
  EXPECT_NEAR(centre.norm(), 0.0, 1e-9);
  EXPECT_NEAR(box(centre), 6.0, 1e-12);
}

TEST(Quadric, ZeroQuadricReturnsTheFallback) {
  const Vec3 fallback(1.5, -2.5, 3.5);
  EXPECT_EQ(quadric_minimizer(Quadric{}, fallback), fallback);
}

TEST(Quadric, NearlyParallelPlanesAreTreatedAsOnePlane) {
  // Two planes through the origin 1e-3 rad apart: the second singular value is
  // ~1e-6 of the first, below the 1e-3 cut-off, so the minimiser stays near the
  // fallback (projected onto the planes) instead of shooting to their far-away
  // exact intersection line... which here passes through the origin, so use
  // planes that meet far away: z = 0 and a plane tilted by eps through (0, 1e3, 0).
  const double eps = 1e-3;
  const Vec3 n1(0, 0, 1), n2 = unit(Vec3(0, std::sin(eps), std::cos(eps)));
  const Quadric q = Quadric::plane(n1, Vec3(0, 0, 0), 1) + Quadric::plane(n2, Vec3(0, 1e3, 0), 1);
  const Vec3 fallback(0.25, 0.5, 0.1);
  const Vec3 x = quadric_minimizer(q, fallback);
  // The exact minimiser is on the line y = 1e3, z = 0: 1e3 away. The truncated
  // one moves only along the dominant normal (~z), to halfway between the two
  // planes above the fallback (z = 0 and z ~ (1e3 - 0.5) tan(eps) ~ 1).
  EXPECT_LT((x - fallback).norm(), 1.0) << x;
  EXPECT_NEAR(x[0], fallback[0], 1e-9);  // x is in neither normal: never moves
  EXPECT_NEAR(x[1], fallback[1], 1e-2);
  EXPECT_NEAR(x[2], 0.5, 1e-2);
}

}  // namespace
}  // namespace meshsimp
