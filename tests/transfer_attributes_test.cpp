// SPDX-License-Identifier: Apache-2.0
// Attributes through a simplification (distance/transfer_attributes.h): the
// original's values at the closest point, barycentrically; seams kept.
#include "distance/transfer_attributes.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace meshsimp {
namespace {

TriMesh triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  TriMesh m;
  const auto va = m.add_vertex(a), vb = m.add_vertex(b), vc = m.add_vertex(c);
  m.add_face(va, vb, vc);
  return m;
}

TEST(TransferAttributes, AMovedVertexTakesTheOriginalsValuesAtItsClosestPoint) {
  const TriMesh original = triangle(Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 4, 0));
  MeshAttributes a;
  a.vertex.push_back({"quality", "float", AttributeRole::scalar, {0, 4, 8}});
  a.vertex.push_back({"red", "uchar", AttributeRole::red, {0, 255, 0}});
  a.vertex.push_back({"nx", "float", AttributeRole::normal_x, {1, 0, 0}});
  a.vertex.push_back({"ny", "float", AttributeRole::normal_y, {0, 1, 0}});
  a.vertex.push_back({"nz", "float", AttributeRole::normal_z, {0, 0, 1}});
  // Vertex 0 moved to above (1, 1, 0): barycentric (0.5, 0.25, 0.25) there.
  // Vertex 1 did not move: its own values. Vertex 2 moved off the
  // triangle's edge: its closest point is (2, 2, 0), halfway along it.
  const TriMesh simplified = triangle(Vec3(1, 1, 0.3), Vec3(4, 0, 0), Vec3(3, 3, 0));
  const SurfaceIndex index(original);
  const MeshAttributes out = transfer_attributes(original, a, index, simplified, {0, 1, 2});
  EXPECT_DOUBLE_EQ(out.vertex[0].values[0], 0.25 * 4 + 0.25 * 8);
  EXPECT_EQ(out.vertex[1].values[0], 64);  // 63.75 rounded to uchar
  EXPECT_EQ(out.vertex[0].values[1], 4);
  EXPECT_EQ(out.vertex[1].values[1], 255);
  EXPECT_DOUBLE_EQ(out.vertex[0].values[2], 6);
  // Normals renormalised: (0.5, 0.25, 0.25) / |.|.
  const double len = std::sqrt(0.5 * 0.5 + 2 * 0.25 * 0.25);
  EXPECT_NEAR(out.vertex[2].values[0], 0.5 / len, 1e-6);
  EXPECT_NEAR(out.vertex[3].values[0], 0.25 / len, 1e-6);
  // Recomputed: the output face's own normal.
  TransferOptions recompute;
  recompute.recompute_normals = true;
  const MeshAttributes own = transfer_attributes(original, a, index, simplified, {0, 1, 2}, recompute);
  Vec3 n = OpenMesh::cross(Vec3(4, 0, 0) - Vec3(1, 1, 0.3), Vec3(3, 3, 0) - Vec3(1, 1, 0.3));
  n /= n.norm();
  EXPECT_NEAR(own.vertex[4].values[0], n[2], 1e-6);
}

TEST(TransferAttributes, SeamCopiesAreFrozenAndAnUncutMeshFreezesNothing) {
  MeshAttributes a;
  EXPECT_TRUE(seam_vertices(a).empty());
  a.position = {0, 1, 2, 0, 2, 3};
  EXPECT_EQ(seam_vertices(a), (std::vector<std::uint8_t>{1, 0, 1, 1, 1, 0}));
}

// A 9 x 9 grid, its left and right halves two texture charts meeting at the
// column x = 4 (each half its own texture coordinates there).
std::string seam_grid_obj() {
  std::string s = "mtllib grid.mtl\n";
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x) s += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string((x * y) % 3 * 0.1) + "\n";
  for (int chart = 0; chart < 2; ++chart)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x)
        s += "vt " + std::to_string(chart * 0.6 + x / 20.0) + " " + std::to_string(y / 8.0) + "\n";
  s += "usemtl grid\n";
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const int chart = x < 4 ? 0 : 1;
      const auto c = [&](int cx, int cy) {
        return std::to_string(cy * 9 + cx + 1) + "/" + std::to_string(chart * 81 + cy * 9 + cx + 1);
      };
      s += "f " + c(x, y) + " " + c(x + 1, y) + " " + c(x + 1, y + 1) + "\n";
      s += "f " + c(x, y) + " " + c(x + 1, y + 1) + " " + c(x, y + 1) + "\n";
    }
  return s;
}

TEST(TransferAttributes, ATextureSeamSurvivesSimplificationWithItsTextureCoordinates) {
  test::ScratchDir dir;
  std::ofstream(dir.file("grid.obj")) << seam_grid_obj();
  const auto r = test::run_meshsimp("simplify '" + dir.file("grid.obj") + "' '" + dir.file("out.obj") + "' --ratio 0.4 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  MeshAttributes a;
  const TriMesh out = read_mesh(dir.file("out.obj"), nullptr, &a);
  ASSERT_TRUE(a.cut());
  EXPECT_LT(out.n_vertices(), 60u);
  const int u = a.find(AttributeRole::tex_u);
  // Every seam position is still there, with both charts' coordinates; every
  // other vertex's coordinate lies inside its own chart.
  std::set<std::pair<int, double>> seam;
  for (const auto v : out.vertices()) {
    const Vec3 p = out.point(v);
    const double tu = a.vertex[u].values[v.idx()];
    if (p[0] == 4) {
      seam.insert({static_cast<int>(p[1]), tu});
      continue;
    }
    if (p[0] < 4)
      EXPECT_LE(tu, 0.2 + 1e-6) << p;
    else
      EXPECT_GE(tu, 0.8 - 1e-6) << p;
  }
  EXPECT_EQ(seam.size(), 18u);
  for (int y = 0; y < 9; ++y) {
    EXPECT_EQ(seam.count({y, 0.2f}), 1u) << y;
    EXPECT_EQ(seam.count({y, static_cast<double>(static_cast<float>(0.6 + 0.2))}), 1u) << y;
  }
  EXPECT_NE(test::slurp(dir.file("out.obj")).find("mtllib grid.mtl\n"), std::string::npos);
}

}  // namespace
}  // namespace meshsimp
