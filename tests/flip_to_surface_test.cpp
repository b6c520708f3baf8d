// SPDX-License-Identifier: Apache-2.0
// Edge flips toward the original (local_simplify/flip_to_surface.h) on a
// hand-built folded quad: the wrong diagonal is flipped to the original's and
// the energy falls to zero; a quad that is right already, a frozen corner and
// a flat quad (no gain either way) are left alone.
#include <gtest/gtest.h>

#include "distance/surface_index.h"
#include "local_simplify/flip_to_surface.h"

namespace meshsimp {
namespace {

using VH = TriMesh::VertexHandle;

// The unit square with corners 1 and 3 raised by `lift`, split along the
// diagonal 0-2 or 1-3.
TriMesh quad(double lift, bool diagonal_02) {
  TriMesh m;
  const VH v[4] = {m.add_vertex(Vec3(0, 0, 0)), m.add_vertex(Vec3(1, 0, lift)), m.add_vertex(Vec3(1, 1, 0)),
                   m.add_vertex(Vec3(0, 1, lift))};
  if (diagonal_02) {
    m.add_face(v[0], v[1], v[2]);
    m.add_face(v[0], v[2], v[3]);
  } else {
    m.add_face(v[0], v[1], v[3]);
    m.add_face(v[1], v[2], v[3]);
  }
  return m;
}

bool has_edge(const TriMesh& m, int a, int b) { return m.find_halfedge(VH(a), VH(b)).is_valid(); }

FlipResult flip(TriMesh& mesh, const TriMesh& original, const FlipOptions& options = {}) {
  const SurfaceIndex index(original);
  std::vector<Vec3> points;
  for (auto v : original.vertices()) points.push_back(original.point(v));
  const std::vector<double> weights(points.size(), 0.25);
  return flip_to_surface(mesh, index, points, weights, options);
}

TEST(FlipToSurface, TheWrongDiagonalOfAFoldedQuadIsFlipped) {
  const TriMesh original = quad(0.5, false);
  TriMesh mesh = quad(0.5, true);
  const FlipResult r = flip(mesh, original);
  EXPECT_EQ(r.flips, 1u);
  EXPECT_TRUE(has_edge(mesh, 1, 3));
  EXPECT_FALSE(has_edge(mesh, 0, 2));
  EXPECT_GT(r.energy_before, 1e-3);
  EXPECT_NEAR(r.energy_after, 0, 1e-12);
  for (auto f : mesh.faces()) EXPECT_GT(mesh.calc_face_normal(f)[2], 0) << "face " << f.idx() << " turned over";
}

TEST(FlipToSurface, TheRightDiagonalStays) {
  const TriMesh original = quad(0.5, false);
  TriMesh mesh = quad(0.5, false);
  EXPECT_EQ(flip(mesh, original).flips, 0u);
  EXPECT_TRUE(has_edge(mesh, 1, 3));
}

TEST(FlipToSurface, AFrozenCornerKeepsTheEdge) {
  const TriMesh original = quad(0.5, false);
  TriMesh mesh = quad(0.5, true);
  FlipOptions options;
  options.frozen = {0, 0, 1, 0};
  EXPECT_EQ(flip(mesh, original, options).flips, 0u);
  EXPECT_TRUE(has_edge(mesh, 0, 2));
}

TEST(FlipToSurface, AFlatQuadGainsNothingAndStays) {
  const TriMesh original = quad(0, false);
  TriMesh mesh = quad(0, true);
  const FlipResult r = flip(mesh, original);
  EXPECT_EQ(r.flips, 0u);
  EXPECT_TRUE(has_edge(mesh, 0, 2));
  EXPECT_NEAR(r.energy_before, 0, 1e-24);
}

}  // namespace
}  // namespace meshsimp
