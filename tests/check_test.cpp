// SPDX-License-Identifier: Apache-2.0
// The output audit (audit/mesh_check.h, `meshsimp check`) on hand-built meshes:
// a clean tetrahedron, a flipped face, a non-manifold edge and vertex, and
// self-intersecting pairs (crossing apart, crossing at a shared vertex).
#include "audit/mesh_check.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "distance/surface_index.h"
#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

TriangleSoup soup(std::vector<Vec3> points, std::vector<std::array<int, 3>> triangles) {
  return TriangleSoup{std::move(points), std::move(triangles)};
}

TriangleSoup tetrahedron() {
  TriangleSoup s;
  for (const Vec3& p : test::unit_corners()) s.points.push_back(p);
  for (const auto& f : test::kTetrahedronFaces) s.triangles.push_back({f[0], f[1], f[2]});
  return s;
}

// An n x n grid in z = 0, normals +z.
TriangleSoup grid(int n) {
  TriangleSoup s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.points.push_back(Vec3(i, j, 0));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      s.triangles.push_back({a, b, c});
      s.triangles.push_back({a, c, d});
    }
  return s;
}

TEST(Check, CleanClosedTetrahedron) {
  const CheckResult r = check_mesh(tetrahedron());
  EXPECT_EQ(r.vertices, 4u);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.inconsistent_edges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_TRUE(r.self_intersections_checked);
  EXPECT_EQ(r.self_intersecting_pairs, 0u);
}

TEST(Check, GridCounts) {
  const CheckResult r = check_mesh(grid(4));
  EXPECT_EQ(r.faces, 32u);
  EXPECT_EQ(r.boundary_edges, 16u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.self_intersecting_pairs, 0u);  // coplanar neighbours are not intersections
}

TEST(Check, FlippedFaceAgainstTheReference) {
  const TriangleSoup reference = grid(4);
  const SurfaceIndex index(reference.points, [&] {
    std::vector<std::array<std::uint32_t, 3>> t;
    for (const auto& f : reference.triangles)
      t.push_back(
          {static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]), static_cast<std::uint32_t>(f[2])});
    return t;
  }());
  EXPECT_EQ(check_mesh(reference, &index).flipped_faces, 0u);
  TriangleSoup flipped = reference;
  std::swap(flipped.triangles[13][1], flipped.triangles[13][2]);  // an interior face
  const CheckResult r = check_mesh(flipped, &index);
  EXPECT_TRUE(r.reference_checked);
  EXPECT_EQ(r.flipped_faces, 1u);
  ASSERT_EQ(r.flipped_examples.size(), 1u);
  EXPECT_EQ(r.flipped_examples[0], 13u);
  EXPECT_EQ(r.inconsistent_edges, 3u);  // all three of its edges
  // The whole grid reversed: every face flipped, none inconsistent.
  TriangleSoup reversed = reference;
  for (auto& t : reversed.triangles) std::swap(t[1], t[2]);
  const CheckResult all = check_mesh(reversed, &index);
  EXPECT_EQ(all.flipped_faces, 32u);
  EXPECT_EQ(all.inconsistent_edges, 0u);
}

TEST(Check, NonManifoldEdgeAndVertex) {
  // Three triangles on edge 0-1.
  const CheckResult book = check_mesh(
      soup({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_EQ(book.nonmanifold_edges, 1u);
  EXPECT_EQ(book.components, 1u);
  EXPECT_EQ(book.self_intersecting_pairs, 0u);
  // Bowtie: two triangles sharing only vertex 0.
  const CheckResult bowtie =
      check_mesh(soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}}));
  EXPECT_EQ(bowtie.nonmanifold_vertices, 1u);
  EXPECT_EQ(bowtie.nonmanifold_edges, 0u);
  EXPECT_EQ(bowtie.components, 2u);
  EXPECT_EQ(bowtie.boundary_loops, 1u);  // the two loops meet at the vertex: one boundary graph component
  // Two tetrahedra sharing a vertex.
  TriangleSoup two = tetrahedron();
  for (const Vec3 p : {Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)}) two.points.push_back(p);
  for (const std::array<int, 3> t : {std::array<int, 3>{0, 4, 5}, {0, 5, 6}, {0, 6, 4}, {4, 6, 5}})
    two.triangles.push_back(t);
  const CheckResult r = check_mesh(two);
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.self_intersecting_pairs, 0u);
}

TEST(Check, SelfIntersections) {
  // Two triangles crossing through each other, no shared vertex.
  const CheckResult crossing = check_mesh(
      soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {3, 3, 0.2}}, {{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(crossing.self_intersecting_pairs, 1u);
  EXPECT_EQ(crossing.self_intersecting_faces, 2u);
  ASSERT_EQ(crossing.intersection_examples.size(), 1u);
  EXPECT_EQ(crossing.intersection_examples[0], std::make_pair(std::size_t(0), std::size_t(1)));
  // The same two, moved apart: none.
  EXPECT_EQ(check_mesh(soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {5.5, 0.5, -1}, {5.5, 0.5, 1}, {8, 3, 0.2}},
                            {{0, 1, 2}, {3, 4, 5}}))
                .self_intersecting_pairs,
            0u);
  // Sharing vertex 0 and folding through each other.
  const CheckResult fold =
      check_mesh(soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.2, -1}, {1, 0.2, 1}}, {{0, 1, 2}, {0, 3, 4}}));
  EXPECT_EQ(fold.self_intersecting_pairs, 1u);
  // Sharing vertex 0 without crossing.
  EXPECT_EQ(check_mesh(soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 1, 1}, {1, -1, 1}}, {{0, 1, 2}, {0, 3, 4}}))
                .self_intersecting_pairs,
            0u);
  // Touching at a point (a corner on the other's interior) is not a crossing.
  EXPECT_EQ(check_mesh(soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {0.5, 0.5, 1}, {1, 0.5, 1}},
                            {{0, 1, 2}, {3, 4, 5}}))
                .self_intersecting_pairs,
            0u);
  // A grid with one vertex pushed through the faces below: found, and skipped on request.
  TriangleSoup pierced = grid(6);
  TriangleSoup sheet = grid(6);
  for (auto& p : sheet.points) p = Vec3(p[0] + 0.31, p[1] + 0.17, -0.5);  // off the grid lines: generic crossings
  const int offset = static_cast<int>(pierced.points.size());
  for (const auto& p : sheet.points) pierced.points.push_back(p);
  for (const auto& t : sheet.triangles) pierced.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  pierced.points[3 * 7 + 3][2] = -1;  // centre vertex of the top grid, below the lower sheet
  const CheckResult r = check_mesh(pierced);
  EXPECT_GT(r.self_intersecting_pairs, 0u);
  EXPECT_EQ(r.components, 2u);
  CheckOptions skip;
  skip.self_intersections = false;
  EXPECT_FALSE(check_mesh(pierced, nullptr, skip).self_intersections_checked);
}

TEST(Check, DegenerateAndUnreferenced) {
  const CheckResult r =
      check_mesh(soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {9, 9, 9}}, {{0, 1, 3}, {0, 1, 2}}));
  EXPECT_EQ(r.degenerate_faces, 1u);
  EXPECT_EQ(r.unreferenced_vertices, 1u);
  EXPECT_EQ(r.vertices, 4u);
}

// The CLI on files written by hand (OFF keeps the windings and the
// non-manifold edge exactly as given).
void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(Check, Cli) {
  using test::run_meshsimp;
  const std::string dir = test::scratch_path("check");
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
  const std::string ref = dir + "/ref.off", flipped = dir + "/flipped.off", book = dir + "/book.off";
  const std::string quad = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  write(ref, quad + "3 0 1 2\n3 0 2 3\n");
  write(flipped, quad + "3 0 1 2\n3 0 3 2\n");
  write(book, "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");

  test::RunResult r = run_meshsimp("check '" + ref + "' --reference '" + ref + "' --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["flipped_faces"], 0);
  EXPECT_EQ(j["clean"], true);

  r = run_meshsimp("check '" + flipped + "' --reference '" + ref + "' --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["flipped_faces"], 1);
  EXPECT_EQ(j["inconsistent_edges"], 1);
  EXPECT_EQ(j["clean"], false);

  const std::string report = dir + "/report.json";
  r = run_meshsimp("check '" + book + "' --report '" + report + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("non-manifold edges:         1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("flipped faces:              not checked"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict:                    defects found"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(test::slurp(report))["nonmanifold_edges"], 1);
  EXPECT_EQ(run_meshsimp("check '" + book + "' --report '" + report + "' -q").code, 4);  // exists, no --overwrite

  r = run_meshsimp("check '" + dir + "/missing.ply'");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("missing.ply: cannot open"), std::string::npos) << r.err;
  EXPECT_EQ(run_meshsimp("check").code, 2);
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
}  // namespace meshsimp
