// SPDX-License-Identifier: Apache-2.0
#include "audit/measure_attributes.h"

#include <gtest/gtest.h>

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
}

}  // namespace
}  // namespace meshsimp
