// SPDX-License-Identifier: Apache-2.0
#include "audit/measure_attributes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mesh/errors.h"
#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace meshsimp {
namespace {

TriMesh square() {
  TriMesh m;
  const auto a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(1, 1, 0)),
             d = m.add_vertex(Vec3(0, 1, 0));
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  return m;
}

MeshAttributes colored(std::vector<double> red, std::vector<double> green) {
  MeshAttributes a;
  a.vertex.push_back({"red", "uchar", AttributeRole::red, std::move(red)});
  a.vertex.push_back({"green", "uchar", AttributeRole::green, std::move(green)});
  a.vertex.push_back({"blue", "float", AttributeRole::blue, {0, 0, 0, 0}});
  return a;
}

TEST(MeasureAttributes, ColourErrorIsTheRgbDistanceAtClosestPointsBothWays) {
  const TriMesh m = square();
  const MeshAttributes red = colored({255, 255, 255, 255}, {0, 0, 0, 0});
  const MeshAttributes green = colored({0, 0, 0, 0}, {255, 255, 255, 255});
  const ColorError same = measure_color(m, red, m, red, 100);
  EXPECT_LT(same.max, 1e-9);  // barycentric rounding only
  // Everywhere (255, 0, 0) against (0, 255, 0): 255 * sqrt(2).
  const ColorError apart = measure_color(m, red, m, green, 100);
  EXPECT_NEAR(apart.forward.rms, 255 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(apart.backward.max, 255 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(apart.forward.samples, 104u);  // 4 vertices + 100 face samples
  // Red falling linearly from x = 0 to x = 1 against uniform 0: mean square
  // over the square is 255^2 / 3; the vertices add 2 x 255^2 + 2 x 0.
  const MeshAttributes ramp = colored({255, 0, 0, 255}, {0, 0, 0, 0});
  const MeshAttributes black = colored({0, 0, 0, 0}, {0, 0, 0, 0});
  const ColorError r = measure_color(m, ramp, m, black, 20000);
  EXPECT_NEAR(r.forward.rms, 255 / std::sqrt(3.0), 2.0);
  EXPECT_EQ(r.forward.max, 255);
  EXPECT_THROW(measure_color(m, ramp, m, MeshAttributes(), 10), OptionError);
}

TEST(MeasureAttributes, CliPrintsTheColourErrorAndRefusesUncolouredMeshes) {
  test::ScratchDir dir;
  const std::string a = dir.file("a.obj"), b = dir.file("b.obj"), plain = dir.file("p.obj");
  std::ofstream(a) << "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n";
  std::ofstream(b) << "v 0 0 0 0 0 0\nv 1 0 0 0 0 0\nv 0 1 0 0 0 0\nf 1 2 3\n";
  std::ofstream(plain) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto r = test::run_meshsimp("measure '" + a + "' '" + b + "' --attributes --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"color\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"max\": 255.0"), std::string::npos) << r.out;
  const auto bad = test::run_meshsimp("measure '" + a + "' '" + plain + "' --attributes -q");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("mesh B has no vertex colours"), std::string::npos) << bad.err;
  const auto none = test::run_meshsimp("measure '" + plain + "' '" + a + "' --attributes -q");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("mesh A has no vertex colours, normals or texture coordinates"), std::string::npos)
      << none.err;
  // Texture coordinates: the texture deviation (here B's texture is A's moved by 0.5 along x).
  const std::string ta = dir.file("ta.obj"), tb = dir.file("tb.obj");
  std::ofstream(ta) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
  std::ofstream(tb) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt -0.5 0\nvt 0.5 0\nvt -0.5 1\nf 1/1 2/2 3/3\n";
  const auto t = test::run_meshsimp("measure '" + ta + "' '" + tb + "' --attributes --json -q");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("\"texture_deviation\""), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("\"color\""), std::string::npos) << t.out;
}

MeshAttributes normals(const std::vector<Vec3>& n) {
  MeshAttributes a;
  const AttributeRole roles[3] = {AttributeRole::normal_x, AttributeRole::normal_y, AttributeRole::normal_z};
  const char* names[3] = {"nx", "ny", "nz"};
  for (int k = 0; k < 3; ++k) {
    a.vertex.push_back({names[k], "float", roles[k], {}});
    for (const Vec3& v : n) a.vertex.back().values.push_back(v[k]);
  }
  return a;
}

TEST(MeasureAttributes, NormalErrorIsTheAngleAtClosestPointsBothWays) {
  const TriMesh m = square();
  const Vec3 up(0, 0, 1), tilted(std::sin(0.3), 0, std::cos(0.3));
  const MeshAttributes flat = normals({up, up, up, up});
  EXPECT_LT(measure_normal(m, flat, m, flat, 100).max, 1e-6);
  // Everywhere 0.3 rad apart: the angle each way, whatever the sample.
  const ColorError apart = measure_normal(m, flat, m, normals({tilted, tilted, tilted, tilted}), 100);
  EXPECT_NEAR(apart.forward.rms, 0.3 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(apart.backward.max, 0.3 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(apart.rms, 0.3 * 180 / M_PI, 1e-6);
  // Interpolated, then renormalised: halfway between up and a normal 90
  // degrees off, 45 degrees from up (not the mean of the two angles' cosines).
  const Vec3 side(1, 0, 0);
  const MeshAttributes ramp = normals({up, side, side, up});  // x = 0: up, x = 1: side
  const ColorError r = measure_normal(m, ramp, m, flat, 20000);
  EXPECT_NEAR(r.forward.max, 90, 1e-6);
  EXPECT_GT(r.forward.rms, 40);
  EXPECT_LT(r.forward.rms, 60);
  EXPECT_THROW(measure_normal(m, flat, m, MeshAttributes(), 10), OptionError);
  // The command: with normals on both, "normal" in the JSON; B without them
  // is not measured (noted), colours still are.
  test::ScratchDir dir;
  const std::string a = dir.file("a.obj"), b = dir.file("b.obj"), plain = dir.file("p.obj");
  std::ofstream(a) << "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";
  std::ofstream(b) << "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nvn 0 1 1\nf 1//1 2//1 3//1\n";
  std::ofstream(plain) << "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n";
  const auto both = test::run_meshsimp("measure '" + a + "' '" + b + "' --attributes --json -q");
  ASSERT_EQ(both.code, 0) << both.err;
  EXPECT_NE(both.out.find("\"normal\": {"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("\"max\": 45.0"), std::string::npos) << both.out;
  const auto one = test::run_meshsimp("measure '" + a + "' '" + plain + "' --attributes --json");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(one.out.find("\"normal\": {"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("\"color\""), std::string::npos) << one.out;
  EXPECT_NE(one.err.find("mesh B has no normals"), std::string::npos) << one.err;
}

// A 10 x 10 square (two triangles) at x offset `dx`, copies at x offsets
// `dx + 100 k` for k < copies, every copy with texture coordinates (x/10, y/10)
// of the first one (overlapping charts).
TriMesh textured_squares(double dx, int copies, MeshAttributes* a) {
  TriMesh m;
  a->vertex = {{"texture_u", "float", AttributeRole::tex_u, {}}, {"texture_v", "float", AttributeRole::tex_v, {}}};
  for (int k = 0; k < copies; ++k) {
    OpenMesh::VertexHandle v[4];
    const double corner[4][2] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
    for (int i = 0; i < 4; ++i) {
      v[i] = m.add_vertex(Vec3(dx + 100 * k + corner[i][0], corner[i][1], 0));
      a->vertex[0].values.push_back(corner[i][0] / 10);
      a->vertex[1].values.push_back(corner[i][1] / 10);
    }
    m.add_face(v[0], v[1], v[2]);
    m.add_face(v[0], v[2], v[3]);
  }
  return m;
}

TEST(MeasureAttributes, TextureDeviationIsHowFarEachTexelMoved) {
  MeshAttributes a, b, twice;
  const TriMesh mesh_a = textured_squares(0, 1, &a);
  EXPECT_NEAR(measure_texture_deviation(mesh_a, a, mesh_a, a, 200).max, 0, 1e-9);
  // The same texture on a square moved 1 along x: every texel moved by 1.
  const TriMesh moved = textured_squares(1, 1, &b);
  const TextureDeviation d = measure_texture_deviation(mesh_a, a, moved, b, 200);
  EXPECT_NEAR(d.forward.rms, 1, 1e-9);
  EXPECT_NEAR(d.forward.max, 1, 1e-9);
  EXPECT_NEAR(d.backward.rms, 1, 1e-9);
  EXPECT_EQ(d.forward.outside, 0u);
  EXPECT_EQ(d.forward.samples, 4u + 200u);
  // Overlapping charts: A's texels are all on B's first copy (the nearest),
  // B's second copy is 100 away from where A shows its texels.
  const TriMesh two = textured_squares(0, 2, &twice);
  const TextureDeviation o = measure_texture_deviation(mesh_a, a, two, twice, 200);
  EXPECT_NEAR(o.forward.max, 0, 1e-9);
  EXPECT_NEAR(o.backward.max, 100, 1e-9);
  EXPECT_THROW(measure_texture_deviation(mesh_a, a, square(), MeshAttributes(), 10), OptionError);
}

}  // namespace
}  // namespace meshsimp
