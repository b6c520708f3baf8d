// SPDX-License-Identifier: Apache-2.0
// Attributes through a simplification (distance/transfer_attributes.h): the
// original's values at the closest point, barycentrically; seams simplified
// along themselves (local_simplify/simplify_attributes.h).
#include "distance/transfer_attributes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "local_simplify/simplify_attributes.h"
#include "mesh/io/mesh_io.h"
#include "mesh/twin_vertices.h"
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

TEST(TransferAttributes, TheCopiesOfASeamPositionFormOneGroupAndAnUncutMeshHasNone) {
  MeshAttributes a;
  EXPECT_TRUE(seam_groups(a).empty());
  a.position = {0, 1, 2, 0, 2, 3};
  EXPECT_EQ(seam_groups(a), (std::vector<std::uint32_t>{0, kNoTwin, 2, 0, 2, kNoTwin}));
}

// A 9 x 9 grid, its left and right halves two texture charts meeting at the
// column x = 4 (each half its own texture coordinates there), or, with
// `materials`, one continuous texture and two materials meeting there.
std::string seam_grid_obj(bool materials = false, bool hole = false) {
  std::string s = "mtllib grid.mtl\n";
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x) s += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string((x * y) % 3 * 0.1) + "\n";
  for (int chart = 0; chart < 2; ++chart)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x)
        s += "vt " + std::to_string(chart * 0.6 + x / 20.0) + " " + std::to_string(y / 8.0) + "\n";
  for (int side = 0; side < 2; ++side) {
    s += materials ? "usemtl side" + std::to_string(side) + "\n" : side == 0 ? "usemtl grid\n" : "";
    for (int y = 0; y < 8; ++y)
      for (int x = side * 4; x < side * 4 + 4; ++x) {
        const int chart = materials ? 0 : side;
        const auto c = [&](int cx, int cy) {
          return std::to_string(cy * 9 + cx + 1) + "/" + std::to_string(chart * 81 + cy * 9 + cx + 1);
        };
        if (!(hole && x == 3 && y == 4))  // a 3-edge hole with two corners on the seam
          s += "f " + c(x, y) + " " + c(x + 1, y) + " " + c(x + 1, y + 1) + "\n";
        s += "f " + c(x, y) + " " + c(x + 1, y + 1) + " " + c(x, y + 1) + "\n";
      }
  }
  return s;
}

// The border loops of an OBJ's surface as written (its positions joined).
int border_loops(const std::string& obj) {
  const TriMesh joined = read_mesh(obj);
  int loops = 0;
  std::set<int> seen;
  for (const auto h : joined.halfedges()) {
    if (!joined.is_boundary(h) || seen.count(h.idx())) continue;
    ++loops;
    for (auto x = h; seen.insert(x.idx()).second; x = x.next()) {}
  }
  return loops;
}

// The seam (or material border) at x = 4 as simplified to 10% of the
// positions (8 of 81: fewer than the seam's own 9, so a frozen seam cannot
// reach it): still a seam, simplified along itself, both sides together.
void expect_seam_simplified_along_itself(bool materials) {
  SCOPED_TRACE(materials ? "material border" : "texture seam");
  test::ScratchDir dir;
  std::ofstream(dir.file("grid.obj")) << seam_grid_obj(materials);
  const auto r = test::run_meshsimp("simplify '" + dir.file("grid.obj") + "' '" + dir.file("out.obj") +
                                    "' --ratio 0.1 --strict -q --report '" + dir.file("r.json") + "'");
  ASSERT_EQ(r.code, 0) << r.err;  // --strict: the target was reached
  EXPECT_NE(test::slurp(dir.file("r.json")).find("\"target_reached\": true"), std::string::npos);
  MeshAttributes a;
  const TriMesh out = read_mesh(dir.file("out.obj"), nullptr, &a);
  ASSERT_TRUE(a.cut());
  const int u = a.find(AttributeRole::tex_u), v = a.find(AttributeRole::tex_v);
  ASSERT_GE(u, 0);
  std::set<std::uint32_t> positions;
  std::map<std::uint32_t, std::vector<int>> copies;  // position -> its wedges
  for (const auto vh : out.vertices())
    positions.insert(a.position[vh.idx()]), copies[a.position[vh.idx()]].push_back(vh.idx());
  EXPECT_LE(positions.size(), 9u);
  // The seam: exactly the positions with two wedges, all on the seam's
  // column at original grid points (they only collapse onto each other),
  // one wedge from each side with that side's value there.
  int seam_positions = 0;
  for (const auto& [position, wedges] : copies) {
    const Vec3 p = out.point(OpenMesh::VertexHandle(wedges[0]));
    if (wedges.size() == 1) {
      EXPECT_NE(p[0], 4) << p;
      continue;
    }
    ++seam_positions;
    ASSERT_EQ(wedges.size(), 2u) << p;
    EXPECT_EQ(p[0], 4);
    EXPECT_EQ(p[1], std::round(p[1]));
    std::set<double> us;
    std::set<int> materials_here;
    for (const int w : wedges) {
      EXPECT_EQ(out.point(OpenMesh::VertexHandle(w)), p);
      us.insert(a.vertex[u].values[w]);
      EXPECT_EQ(a.vertex[v].values[w], static_cast<float>(p[1] / 8.0)) << p;
      if (materials) materials_here.insert(a.material[w]);
    }
    if (materials)
      EXPECT_EQ(materials_here.size(), 2u) << p;
    else
      EXPECT_EQ(us, (std::set<double>{0.2f, static_cast<float>(0.6 + 0.2)})) << p;
  }
  EXPECT_GE(seam_positions, 2);
  EXPECT_LT(seam_positions, 9);  // simplified along itself
  // No face across the seam: each lies on one side, its texture coordinates
  // those of its side's chart at its corners (no stretching).
  for (const auto f : out.faces()) {
    int left = 0, right = 0;
    for (const auto c : out.fv_range(f)) {
      const Vec3 p = out.point(c);
      const double tu = a.vertex[u].values[c.idx()], tv = a.vertex[v].values[c.idx()];
      const bool second_chart = !materials && tu > 0.4;
      EXPECT_NEAR(tu, (second_chart ? 0.6 : 0) + p[0] / 20, 0.01) << p;
      EXPECT_NEAR(tv, p[1] / 8, 0.01) << p;
      left += p[0] < 4 || (!materials && p[0] == 4 && !second_chart);
      right += p[0] > 4 || (!materials && p[0] == 4 && second_chart);
      if (materials && p[0] == 4) left++, right++;
    }
    EXPECT_TRUE(left == 3 || right == 3) << f.idx();
  }
  // No crack: the file's surface (positions joined) has one border loop, the
  // square's outline.
  EXPECT_EQ(border_loops(dir.file("out.obj")), 1);
}

TEST(TransferAttributes, ATextureSeamIsSimplifiedAlongItselfAndStaysASeam) {
  expect_seam_simplified_along_itself(false);
}

TEST(TransferAttributes, AMaterialBorderIsSimplifiedAlongItselfAndStaysABorder) {
  expect_seam_simplified_along_itself(true);
}

// A hole the seam reaches stays open: in the cut mesh each side sees only
// part of it, so the link condition of the joined mesh must refuse closing
// it (SimplifyOptions::twins_join_manifold).
TEST(TransferAttributes, AHoleOnASeamStaysOpen) {
  test::ScratchDir dir;
  std::ofstream(dir.file("grid.obj")) << seam_grid_obj(false, true);
  ASSERT_EQ(border_loops(dir.file("grid.obj")), 2);
  for (const char* ratio : {"0.1", "0.05"}) {
    const auto r = test::run_meshsimp("simplify '" + dir.file("grid.obj") + "' '" + dir.file("out.obj") + "' --ratio " +
                                      ratio + " -q --overwrite");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(border_loops(dir.file("out.obj")), 2) << ratio;
  }
}

// --recompute-normals on a cut mesh: each position's normal is summed over
// its copies' faces (they once started from uninitialised sums: NaN and
// 1e228 on a textured bunny). A flat grid's is the plane's, on the seam too.
TEST(TransferAttributes, RecomputedNormalsOfACutMeshAreItsFacesOnBothSidesOfASeam) {
  test::ScratchDir dir;
  std::string obj = seam_grid_obj();
  for (std::size_t at = obj.find("\nv "); at != std::string::npos; at = obj.find("\nv ", at + 1)) {
    const std::size_t start = at + 1, end = obj.find('\n', start);
    const std::string line = obj.substr(start, end - start);
    obj.replace(start, end - start, line.substr(0, line.rfind(' ')) + " 0");  // z = 0: flat
  }
  std::string with_normals = "vn 0.6 0 0.8\n";  // not the faces' normal: recomputing must replace it
  for (std::size_t b = 0, e; b < obj.size(); b = e + 1) {
    e = obj.find('\n', b);
    std::string line = obj.substr(b, e - b);
    if (line.rfind("f ", 0) == 0) {
      std::string f = "f";
      for (std::size_t p = 2, q; p < line.size(); p = q + 1) {
        q = line.find(' ', p);
        if (q == std::string::npos) q = line.size();
        f += " " + line.substr(p, q - p) + "/1";
      }
      line = f;
    }
    with_normals += line + "\n";
  }
  std::ofstream(dir.file("flat.obj")) << with_normals;
  const auto r = test::run_meshsimp("simplify '" + dir.file("flat.obj") + "' '" + dir.file("out.obj") +
                                    "' --ratio 0.3 --recompute-normals -q");
  ASSERT_EQ(r.code, 0) << r.err;
  MeshAttributes a;
  const TriMesh out = read_mesh(dir.file("out.obj"), nullptr, &a);
  ASSERT_TRUE(a.cut());
  const int nx = a.find(AttributeRole::normal_x), nz = a.find(AttributeRole::normal_z);
  ASSERT_GE(nz, 0);
  for (const auto v : out.vertices()) {
    EXPECT_NEAR(a.vertex[nx].values[v.idx()], 0, 1e-6) << v.idx();
    EXPECT_NEAR(std::abs(a.vertex[nz].values[v.idx()]), 1, 1e-6) << v.idx();
  }
}

// In the engine: the copies of a position stay at one position through
// every collapse, the count is of positions (as the file is written), and
// the writer's twin groups are the reader's again (none here).
TEST(TransferAttributes, SeamCopiesStayTogetherAndAreCountedOnce) {
  test::ScratchDir dir;
  std::ofstream(dir.file("grid.obj")) << seam_grid_obj();
  MeshAttributes attributes;
  TriMesh mesh = read_mesh(dir.file("grid.obj"), nullptr, &attributes);
  ASSERT_EQ(mesh.n_vertices(), 90u);  // 81 positions, 9 of them cut in two
  SimplifyOptions options;
  options.target_vertices = 12;
  MeshAttributes carried;
  const SimplifyResult result = simplify_with_attributes(mesh, options, attributes, {}, &carried);
  std::map<std::uint32_t, Vec3> at;
  for (const auto v : mesh.vertices()) {
    const auto [it, first] = at.try_emplace(carried.position[v.idx()], mesh.point(v));
    if (!first) EXPECT_EQ(it->second, mesh.point(v)) << v.idx();
  }
  EXPECT_EQ(result.vertices, at.size());
  EXPECT_EQ(result.vertices, 12u);
  EXPECT_FALSE(twin_property(mesh).is_valid());
}

}  // namespace
}  // namespace meshsimp
