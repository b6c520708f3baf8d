// SPDX-License-Identifier: Apache-2.0
// The topological floor (local_simplify/topological_floor.h): the fewest
// vertices collapses that keep a mesh's topology can leave, per component
// from its genus and boundary loops; and the engine's report of it when a
// run stops above its target.
#include "local_simplify/topological_floor.h"

#include <gtest/gtest.h>

#include "local_simplify/simplify.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using Faces = std::vector<std::array<std::uint64_t, 3>>;

Faces tetrahedron(std::uint64_t base = 0) {
  return {{base + 0, base + 2, base + 1}, {base + 0, base + 1, base + 3}, {base + 1, base + 2, base + 3},
          {base + 0, base + 3, base + 2}};
}

// An n x m torus grid (genus 1), every quad split in two.
Faces torus(std::uint64_t n, std::uint64_t m) {
  Faces faces;
  auto id = [&](std::uint64_t i, std::uint64_t j) { return (i % n) * m + (j % m); };
  for (std::uint64_t i = 0; i < n; ++i)
    for (std::uint64_t j = 0; j < m; ++j) {
      faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return faces;
}

// An n x n vertex grid (a disk); quads whose lower-left corner is in `holes` left out.
Faces grid(std::uint64_t n, const std::vector<std::pair<std::uint64_t, std::uint64_t>>& holes = {}) {
  Faces faces;
  for (std::uint64_t i = 0; i + 1 < n; ++i)
    for (std::uint64_t j = 0; j + 1 < n; ++j) {
      if (std::find(holes.begin(), holes.end(), std::make_pair(i, j)) != holes.end()) continue;
      const std::uint64_t a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  return faces;
}

TEST(TopologicalFloor, ClosedComponentsNeedATetrahedronEachAndATorusSeven) {
  const TopologicalFloor one = topological_floor(tetrahedron());
  EXPECT_EQ(one.components, 1u);
  EXPECT_EQ(one.closed_components, 1u);
  EXPECT_EQ(one.genus, 0u);
  EXPECT_EQ(one.vertices, 4u);

  Faces two = tetrahedron(0);
  for (const auto& f : tetrahedron(100)) two.push_back(f);
  EXPECT_EQ(topological_floor(two).vertices, 8u);
  EXPECT_EQ(topological_floor(two).closed_components, 2u);

  const TopologicalFloor ring = topological_floor(torus(6, 5));
  EXPECT_EQ(ring.genus, 1u);
  EXPECT_EQ(ring.boundary_loops, 0u);
  EXPECT_EQ(ring.vertices, 7u);
  EXPECT_EQ(topological_floor(torus(6, 5)).nonmanifold_components, 0u);
}

TEST(TopologicalFloor, EveryBoundaryLoopKeepsThreeVertices) {
  const TopologicalFloor disk = topological_floor(grid(5));
  EXPECT_EQ(disk.boundary_loops, 1u);
  EXPECT_EQ(disk.vertices, 3u);
  // Three holes apart from each other and from the rim: four loops.
  const TopologicalFloor holed = topological_floor(grid(9, {{1, 1}, {1, 5}, {5, 3}}));
  EXPECT_EQ(holed.components, 1u);
  EXPECT_EQ(holed.boundary_loops, 4u);
  EXPECT_EQ(holed.genus, 0u);
  EXPECT_EQ(holed.vertices, 12u);
  EXPECT_EQ(describe(holed), "1 component, 4 boundary loops, genus 0: at least 12 vertices");
}

TEST(TopologicalFloor, ANonManifoldComponentCountsOnlyItsLoops) {
  // Two tetrahedra sharing vertex 0: one component, two fans at 0.
  Faces pinched = tetrahedron(0);
  for (auto f : tetrahedron(10)) {
    for (auto& v : f)
      if (v == 10) v = 0;
    pinched.push_back(f);
  }
  const TopologicalFloor f = topological_floor(pinched);
  EXPECT_EQ(f.components, 1u);
  EXPECT_EQ(f.nonmanifold_components, 1u);
  EXPECT_EQ(f.vertices, 4u);  // closed, no genus
  // Three faces on one edge.
  const Faces fin = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_EQ(topological_floor(fin).nonmanifold_components, 1u);
  EXPECT_EQ(topological_floor(fin).boundary_loops, 1u);  // 0-2-1-4-0-3-1 ...: one curve
  EXPECT_EQ(topological_floor(fin).vertices, 3u);
}

TEST(TopologicalFloor, TheEngineReportsItWhenTheTargetIsMissed) {
  // A grid with two holes asked for 1 vertex: three loops keep 9.
  TriMesh mesh = test::grid(12, 1.0, 0.0, [](int i, int j) { return (i == 3 && j == 3) || (i == 7 && j == 6); });
  SimplifyOptions options;
  options.target_vertices = 1;
  options.fit_iterations = 0;
  const SimplifyResult r = simplify(mesh, options);
  ASSERT_FALSE(target_reached(r.stop));
  ASSERT_TRUE(r.floor_computed);
  EXPECT_EQ(r.floor.boundary_loops, 3u);
  EXPECT_EQ(r.floor.vertices, 9u);
  EXPECT_GE(r.vertices, r.floor.vertices);

  TriMesh again = test::grid(12);
  options.target_vertices = 20;
  EXPECT_FALSE(simplify(again, options).floor_computed);  // reached: no floor stated
}

}  // namespace
}  // namespace meshsimp
