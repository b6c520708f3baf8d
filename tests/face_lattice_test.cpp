// SPDX-License-Identifier: Apache-2.0
// The AMQE quadrature (thesis 4.3): lattice sizes (eq. 4.6), weights, corner
// marks, face terms with known values, and the whole-mesh forward_error.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "distance/surface_index.h"
#include "local_simplify/face_lattice.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

// Two triangles covering [-10, 10]^2 in the plane z = 0.
TriMesh big_plane() {
  TriMesh mesh;
  const auto a = mesh.add_vertex(Vec3(-10, -10, 0)), b = mesh.add_vertex(Vec3(10, -10, 0)),
             c = mesh.add_vertex(Vec3(10, 10, 0)), d = mesh.add_vertex(Vec3(-10, 10, 0));
  mesh.add_face(a, b, c);
  mesh.add_face(a, c, d);
  return mesh;
}

TEST(FaceLattice, PointCountIsEq46) {
  for (int k = 0; k <= 5; ++k) {
    const FaceLattice l = make_face_lattice(k);
    const std::size_t n = (std::size_t(1) << k) + 1;
    const std::size_t expected = n * (n + 1) / 2;  // (2^k+1)(2^k+2)/2
    EXPECT_EQ(l.level, k);
    EXPECT_EQ(l.barycentric.size(), expected) << "level " << k;
    EXPECT_EQ(l.weight.size(), expected) << "level " << k;
    EXPECT_EQ(l.corner.size(), expected) << "level " << k;
  }
  EXPECT_EQ(make_face_lattice(0).weight.size(), 3u);
  EXPECT_EQ(make_face_lattice(1).weight.size(), 6u);
  EXPECT_EQ(make_face_lattice(4).weight.size(), 153u);
}

TEST(FaceLattice, WeightsArePositiveAndSumToOne) {
  for (int k = 0; k <= 5; ++k) {
    const FaceLattice l = make_face_lattice(k);
    double sum = 0;
    for (double w : l.weight) {
      EXPECT_GT(w, 0.0) << "level " << k;
      sum += w;
    }
    EXPECT_NEAR(sum, 1.0, 1e-14) << "level " << k;
  }
  // Level 0 is the mean of the three corners.
  for (double w : make_face_lattice(0).weight) EXPECT_DOUBLE_EQ(w, 1.0 / 3.0);
}

TEST(FaceLattice, PointsAreDistinctLatticePointsAndQuadratureIsExactForLinear) {
  for (int k = 0; k <= 5; ++k) {
    const FaceLattice l = make_face_lattice(k);
    const int n = 1 << k;
    std::set<std::pair<long, long>> seen;
    std::array<double, 3> moment{0, 0, 0};
    for (std::size_t i = 0; i < l.weight.size(); ++i) {
      const auto& b = l.barycentric[i];
      EXPECT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-15);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(b[c], 0.0);
        EXPECT_EQ(b[c] * n, std::round(b[c] * n)) << "not on the 1/2^k lattice";
        moment[c] += l.weight[i] * b[c];
      }
      EXPECT_TRUE(seen.insert({std::lround(b[1] * n), std::lround(b[2] * n)}).second) << "duplicate point";
    }
    // Mean of sub-triangle corner means integrates linear functions exactly:
    // the first moments are the centroid.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(moment[c], 1.0 / 3.0, 1e-14) << "level " << k;
  }
}

TEST(FaceLattice, CornersAreMarked) {
  for (int k = 0; k <= 5; ++k) {
    const FaceLattice l = make_face_lattice(k);
    int marked[3] = {0, 0, 0};
    for (std::size_t i = 0; i < l.corner.size(); ++i) {
      const int c = l.corner[i];
      const auto& b = l.barycentric[i];
      const bool is_corner = b[0] == 1.0 || b[1] == 1.0 || b[2] == 1.0;
      if (c < 0) {
        EXPECT_EQ(c, -1);
        EXPECT_FALSE(is_corner) << "unmarked corner at level " << k;
        continue;
      }
      ASSERT_LT(c, 3);
      ++marked[c];
      EXPECT_EQ(b[c], 1.0) << "corner " << c << " marked at the wrong point, level " << k;
    }
    for (int c = 0; c < 3; ++c) EXPECT_EQ(marked[c], 1) << "corner " << c << ", level " << k;
  }
}

TEST(FaceLattice, EdgeMidpointsAreMarkedFromLevelOne) {
  for (int k = 0; k <= 5; ++k) {
    const FaceLattice l = make_face_lattice(k);
    ASSERT_EQ(l.midpoint.size(), l.barycentric.size());
    int marked = 0;
    for (std::size_t i = 0; i < l.midpoint.size(); ++i) {
      if (!l.midpoint[i]) continue;
      ++marked;
      const auto& b = l.barycentric[i];
      const int halves = (b[0] == 0.5) + (b[1] == 0.5) + (b[2] == 0.5), zeros = (b[0] == 0) + (b[1] == 0) + (b[2] == 0);
      EXPECT_TRUE(halves == 2 && zeros == 1) << "not an edge midpoint at level " << k;
    }
    EXPECT_EQ(marked, k == 0 ? 0 : 3) << "level " << k;
  }
}

TEST(FaceLattice, FaceErrorIsZeroForATriangleOnTheOriginal) {
  const TriMesh plane = big_plane();
  const SurfaceIndex index(plane);
  const std::array<Vec3, 3> x{Vec3(-3, -2, 0), Vec3(4, -1, 0), Vec3(0.5, 6, 0)};
  // Zero up to the rounding of the point-triangle projection (~1e-15 of the
  // coordinates, so ~1e-30 in d^2).
  for (int k = 0; k <= 5; ++k) EXPECT_LE(face_error(make_face_lattice(k), x, {0, 0, 0}, index), 1e-26) << "level " << k;
  EXPECT_EQ(face_error(make_face_lattice(0), x, {0, 0, 0}, index), 0.0);  // corners only: exact

  // A face of a curved original, sampled against that original.
  const TriMesh sphere = test::icosphere(2);
  const SurfaceIndex sphere_index(sphere);
  for (auto f : sphere.faces()) {
    std::array<Vec3, 3> y;
    int i = 0;
    for (auto v : sphere.fv_range(f)) y[i++] = sphere.point(v);
    for (int k = 0; k <= 4; ++k)
      EXPECT_LE(face_error(make_face_lattice(k), y, {0, 0, 0}, sphere_index), 1e-28) << "face " << f.idx();
  }
}

TEST(FaceLattice, FaceErrorAtConstantOffsetIsAreaTimesH2) {
  const TriMesh plane = big_plane();
  const SurfaceIndex index(plane);
  for (double h : {1e-3, 0.25, 1.0}) {
    const std::array<Vec3, 3> x{Vec3(-3, -2, h), Vec3(4, -1, h), Vec3(0.5, 6, h)};
    const double area = 0.5 * OpenMesh::cross(x[1] - x[0], x[2] - x[0]).norm();
    const double expected = area * h * h;
    for (int k = 0; k <= 5; ++k) {
      const double got = face_error(make_face_lattice(k), x, {h * h, h * h, h * h}, index);
      EXPECT_NEAR(got, expected, 1e-12 * expected) << "h " << h << ", level " << k;
    }
  }
  // The corner values come from d2, not from the index: level 0 only uses them.
  const std::array<Vec3, 3> x{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_NEAR(face_error(make_face_lattice(0), x, {3, 6, 9}, index), 0.5 * 6, 1e-15);
  // A degenerate triangle has no area and no error.
  EXPECT_EQ(face_error(make_face_lattice(2), {Vec3(0, 0, 1), Vec3(1, 1, 1), Vec3(2, 2, 1)}, {1, 1, 1}, index), 0.0);
}

TEST(FaceLattice, FaceErrorOfATiltedTriangleMatchesTheSubTriangleRule) {
  // Triangle over the plane z = 0 with heights 0, 0, 1 at its corners: the
  // distance is linear, d = z, so the face term is area * the eq. 4.13 rule of
  // z^2; computed directly here from the lattice's definition.
  const TriMesh plane = big_plane();
  const SurfaceIndex index(plane);
  const std::array<Vec3, 3> x{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 1)};
  const double area = 0.5 * OpenMesh::cross(x[1] - x[0], x[2] - x[0]).norm();
  for (int k = 0; k <= 5; ++k) {
    const int n = 1 << k;
    // Sum over the 4^k sub-triangles of sub-area * mean of corner z^2.
    auto z2 = [&](int, int j) { return (double(j) / n) * (double(j) / n); };  // z = j / n
    double rule = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        rule += (z2(i, j) + z2(i + 1, j) + z2(i, j + 1)) / 3;
        if (i + j + 2 <= n) rule += (z2(i + 1, j) + z2(i, j + 1) + z2(i + 1, j + 1)) / 3;
      }
    rule *= area / (double(n) * n);
    const double got = face_error(make_face_lattice(k), x, {0, 0, 1}, index);
    EXPECT_NEAR(got, rule, 1e-12 * rule) << "level " << k;
  }
  // And the rule converges to the exact integral area * E[z^2] = area / 6.
  EXPECT_NEAR(face_error(make_face_lattice(5), x, {0, 0, 1}, index), area / 6, 1e-3 * area);
}

TEST(FaceLattice, ForwardErrorOfAnUnchangedMeshIsZero) {
  for (const char* name : {"sphere", "grid", "beethoven"}) {
    const TriMesh mesh = std::string(name) == "sphere" ? test::icosphere(2)
                         : std::string(name) == "grid" ? test::grid(8)
                                                       : test::load("beethoven.ply");
    const SurfaceIndex index(mesh);
    double area = 0;
    for (auto f : mesh.faces()) area += mesh.calc_face_area(f);
    const double scale2 = std::pow(test::bbox_diagonal(mesh), 2);
    const int max_level = std::string(name) == "beethoven" ? 2 : 5;  // keep the suite fast
    for (int k = 0; k <= max_level; ++k) {
      const ForwardError e = forward_error(mesh, index, k);
      EXPECT_NEAR(e.area, area, 1e-12 * area) << name << ", level " << k;
      EXPECT_LE(e.integral2, 1e-26 * scale2 * area) << name << ", level " << k;
      EXPECT_LE(e.amqe, 1e-26 * scale2) << name << ", level " << k;
    }
  }
}

TEST(FaceLattice, ForwardErrorOfAnOffsetGridIsH2) {
  const TriMesh original = test::grid(8, 1.0, 0.0);
  const SurfaceIndex index(original);
  for (double h : {1e-4, 0.01, 0.3}) {
    // Same grid and a coarser one, both at height h over the original.
    for (int n : {8, 3}) {
      const TriMesh offset = test::grid(n, 1.0, h);
      for (int k = 0; k <= 4; ++k) {
        const ForwardError e = forward_error(offset, index, k);
        EXPECT_NEAR(e.area, 1.0, 1e-14);
        EXPECT_NEAR(e.amqe, h * h, 1e-12 * h * h) << "h " << h << ", n " << n << ", level " << k;
        EXPECT_NEAR(e.integral2, h * h, 1e-12 * h * h);
      }
    }
  }
  // A coarser triangulation of the same plane is at AMQE 0.
  EXPECT_EQ(forward_error(test::grid(2), index, 3).amqe, 0.0);
}

}  // namespace
}  // namespace meshsimp
