// SPDX-License-Identifier: Apache-2.0
// SurfaceIndex::closest against brute force over every triangle, on random
// soups and a real mesh, without a hint, with a valid hint and with a wrong
// (too small) one.
#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "distance/point_triangle.h"
#include "distance/surface_index.h"

namespace meshsimp {
namespace {

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

SurfacePoint brute_force(const std::vector<Vec3>& v, const Triangles& t, const Vec3& p) {
  SurfacePoint best;
  for (std::uint32_t i = 0; i < t.size(); ++i) {
    const TrianglePoint hit = closest_point_on_triangle(p, v[t[i][0]], v[t[i][1]], v[t[i][2]]);
    if (hit.distance2 < best.distance2) best = SurfacePoint{hit.distance2, hit.point, i};
  }
  return best;
}

void expect_same(const SurfacePoint& got, const SurfacePoint& want, const std::string& what) {
  // Same double arithmetic on the same triangle: bit-identical answers.
  EXPECT_EQ(got.distance2, want.distance2) << what;
  EXPECT_EQ(got.triangle, want.triangle) << what;
  EXPECT_EQ(got.point, want.point) << what;
}

void check_queries(const SurfaceIndex& index, const std::vector<Vec3>& queries, std::mt19937_64& rng) {
  const auto& v = index.vertices();
  const auto& t = index.triangles();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, t.size() - 1);
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const Vec3& p = queries[q];
    const SurfacePoint want = brute_force(v, t, p);
    expect_same(index.closest(p), want, "no hint, query " + std::to_string(q));
    // Valid hints: the exact distance, a little more, and the distance to a
    // random point of a random triangle (always an upper bound).
    const double d = std::sqrt(want.distance2);
    expect_same(index.closest(p, d), want, "exact hint, query " + std::to_string(q));
    expect_same(index.closest(p, 1.5 * d + 1e-3), want, "loose hint, query " + std::to_string(q));
    const auto& tri = t[pick(rng)];
    double r1 = std::sqrt(unit(rng)), r2 = unit(rng);
    const Vec3 s = (1 - r1) * v[tri[0]] + r1 * (1 - r2) * v[tri[1]] + r1 * r2 * v[tri[2]];
    expect_same(index.closest(p, (p - s).norm()), want, "surface-point hint, query " + std::to_string(q));
    // Wrong hints: smaller than the true distance. The contract allows a
    // slower search, never a wrong answer.
    expect_same(index.closest(p, 0.5 * d), want, "half hint, query " + std::to_string(q));
    expect_same(index.closest(p, 0.0), want, "zero hint, query " + std::to_string(q));
  }
}

TEST(SurfaceIndex, RandomSoupsMatchBruteForce) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> coord(-1.0, 1.0), size(0.01, 0.6);
  for (int soup = 0; soup < 5; ++soup) {
    std::vector<Vec3> vertices;
    Triangles triangles;
    for (std::uint32_t i = 0; i < 300; ++i) {
      const Vec3 c(coord(rng), coord(rng), coord(rng));
      const double s = size(rng);
      for (int k = 0; k < 3; ++k) vertices.push_back(c + s * Vec3(coord(rng), coord(rng), coord(rng)));
      triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    SurfaceIndex index(vertices, triangles);
    ASSERT_EQ(index.triangle_count(), triangles.size());
    std::vector<Vec3> queries;
    std::uniform_real_distribution<double> far(-3.0, 3.0);
    for (int q = 0; q < 200; ++q) queries.emplace_back(coord(rng), coord(rng), coord(rng));
    for (int q = 0; q < 100; ++q) queries.emplace_back(far(rng), far(rng), far(rng));
    for (int q = 0; q < 20; ++q) queries.push_back(vertices[q * 7]);  // on the surface
    check_queries(index, queries, rng);
  }
}

// A too-small hint whose sphere still touches the box of a far triangle: the
// far triangle is found first, and the search must not stop there.
TEST(SurfaceIndex, WrongHintDoesNotReturnAFartherTriangle) {
  // Triangle 0: a big slanted triangle whose bounding box contains the query
  // point although the triangle itself is 1 or more away.
  // Triangle 1: a small triangle 0.5 below the query point, far from the
  // query's tiny hint sphere.
  std::vector<Vec3> vertices{{-2, -2, -2},       {2, 2, -2},        {2, -2, 2},
                             {-0.1, -0.1, -0.5}, {0.1, -0.1, -0.5}, {0, 0.1, -0.5}};
  Triangles triangles{{0, 1, 2}, {3, 4, 5}};
  // Far-away fillers so the BVH has more than one leaf.
  for (std::uint32_t i = 0; i < 64; ++i) {
    const Vec3 c(10.0 + i % 8, 10.0 + i / 8, 10.0);
    const auto base = static_cast<std::uint32_t>(vertices.size());
    vertices.insert(vertices.end(), {c, c + Vec3(0.3, 0, 0), c + Vec3(0, 0.3, 0)});
    triangles.push_back({base, base + 1, base + 2});
  }
  SurfaceIndex index(vertices, triangles);
  const Vec3 p(-1.0, 1.0, 0.0);
  const SurfacePoint want = brute_force(vertices, triangles, p);
  ASSERT_EQ(want.triangle, 1u);
  expect_same(index.closest(p), want, "no hint");
  expect_same(index.closest(p, 0.01), want, "hint 0.01");
  expect_same(index.closest(p, 0.0), want, "hint 0");
}

TEST(SurfaceIndex, RealMeshMatchesBruteForce) {
  TriMesh mesh;
  const std::string path = std::string(MESHSIMP_TEST_DATA) + "/fandisk.off";
  ASSERT_TRUE(OpenMesh::IO::read_mesh(mesh, path)) << path;
  SurfaceIndex index(mesh);
  ASSERT_EQ(index.triangle_count(), mesh.n_faces());
  std::mt19937_64 rng(5);
  Vec3 lo = mesh.point(mesh.vertex_handle(0)), hi = lo;
  for (auto v : mesh.vertices()) {
    lo.minimize(mesh.point(v));
    hi.maximize(mesh.point(v));
  }
  const Vec3 extent = hi - lo;
  std::vector<Vec3> queries;
  std::uniform_real_distribution<double> u(-0.2, 1.2), jitter(-0.01, 0.01);
  for (int q = 0; q < 150; ++q)
    queries.emplace_back(lo[0] + u(rng) * extent[0], lo[1] + u(rng) * extent[1], lo[2] + u(rng) * extent[2]);
  // Points just off the surface, and vertices themselves (ties between the
  // faces around a vertex go to the lowest index).
  std::uniform_int_distribution<int> pick(0, static_cast<int>(mesh.n_vertices()) - 1);
  for (int q = 0; q < 100; ++q) {
    const Vec3 p = mesh.point(mesh.vertex_handle(pick(rng)));
    queries.push_back(p + extent.norm() * Vec3(jitter(rng), jitter(rng), jitter(rng)));
    if (q % 4 == 0) queries.push_back(p);
  }
  check_queries(index, queries, rng);
}

}  // namespace
}  // namespace meshsimp
