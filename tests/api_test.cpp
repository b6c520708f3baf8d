// SPDX-License-Identifier: Apache-2.0
// The public facade (include/meshsimp/meshsimp.h, api/meshsimp.cpp): the
// command's results from arrays and files, and its errors as typed exceptions.
#include "meshsimp/meshsimp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// An octahedron: 6 vertices, 8 outward faces.
Mesh octahedron() {
  return {{1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1},
          {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5}};
}

TEST(Api, ArraysFromReadGiveTheFileRunsBytes) {
  test::ScratchDir dir;
  Options options;
  options.vertices = 150;
  options.measure = true;
  // OFF: a file run carries the input's confidence and intensity into a
  // PLY; arrays hold positions and faces only.
  const Report from_file = simplify_file(kData + "/bun_zipper_res4.ply", dir.file("file.off"), options);
  const Simplified from_arrays = simplify(read(kData + "/bun_zipper_res4.ply"), options);
  write(from_arrays.mesh, dir.file("arrays.off"));
  EXPECT_EQ(bytes(dir.file("arrays.off")), bytes(dir.file("file.off")));
  EXPECT_EQ(from_arrays.mesh.vertex_count(), 150u);
  EXPECT_EQ(from_arrays.report.vertices, 150u);
  EXPECT_EQ(from_arrays.report.collapses, from_file.collapses);
  ASSERT_TRUE(from_arrays.report.distance && from_file.distance);
  EXPECT_EQ(from_arrays.report.distance->hausdorff, from_file.distance->hausdorff);
  EXPECT_GT(from_file.distance->hausdorff, 0);
}

TEST(Api, ArraysGetTheReadersChecksAndRepairs) {
  Options options;
  options.ratio = 0.5;
  Mesh bad = octahedron();
  bad.triangles[5] = 6;
  EXPECT_THROW(simplify(bad, options), InputError);
  bad = octahedron();
  bad.positions[4] = std::numeric_limits<double>::quiet_NaN();
  try {
    simplify(bad, options);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh arrays: vertex 1"), std::string::npos) << e.what();
  }
  bad = octahedron();
  bad.triangles.pop_back();
  EXPECT_THROW(simplify(bad, options), InputError);
  // A repeated face is dropped and counted, as in a file.
  Mesh repeated = octahedron();
  repeated.triangles.insert(repeated.triangles.end(), {0, 2, 4});
  const Simplified out = simplify(repeated, options);
  EXPECT_EQ(out.report.repairs.duplicate_faces_dropped, 1u);
  EXPECT_EQ(out.report.input_faces, 8u);
}

TEST(Api, ImpossibleOptionsAreOptionErrors) {
  Options none;
  EXPECT_THROW(simplify(octahedron(), none), OptionError);
  Options metric;
  metric.ratio = 0.5;
  metric.metric = "fast";
  EXPECT_THROW(simplify(octahedron(), metric), OptionError);
  Options fit;
  fit.ratio = 0.5;
  fit.fit = 21;
  EXPECT_THROW(simplify(octahedron(), fit), OptionError);
  Options ratio;
  ratio.ratio = 1.5;
  EXPECT_THROW(simplify(octahedron(), ratio), OptionError);
  Options flips;
  flips.ratio = 0.5;
  flips.flip_rounds = 21;
  EXPECT_THROW(simplify(octahedron(), flips), OptionError);
  Options preset;
  preset.ratio = 0.5;
  preset.preset = "quick";
  EXPECT_THROW(simplify(octahedron(), preset), OptionError);
}

// Options::preset is the command's --preset: the same bytes, and an option
// set overrides the preset's as one given on the command line does.
TEST(Api, FastPresetGivesTheCommandsBytes) {
  test::ScratchDir dir;
  const std::string input = kData + "/bun_zipper_res4.ply";
  auto cli = [&](const std::string& out, const std::string& args) {
    const test::RunResult r =
        test::run_meshsimp("simplify '" + input + "' '" + dir.file(out) + "' --vertices 120 -q " + args);
    EXPECT_EQ(r.code, 0) << r.err;
    return bytes(dir.file(out));
  };
  Options options;
  options.vertices = 120;
  const Report accurate = simplify_file(input, dir.file("accurate.off"), options);
  EXPECT_EQ(accurate.preset, "accurate");
  EXPECT_EQ(accurate.qem_until, 3);
  EXPECT_EQ(accurate.fit, 8);
  EXPECT_EQ(accurate.flip_rounds, 3);
  options.preset = "fast";
  const Report fast = simplify_file(input, dir.file("fast.off"), options);
  EXPECT_EQ(fast.preset, "fast");
  EXPECT_EQ(fast.qem_until, 1.3);
  EXPECT_EQ(fast.fit, 3);
  EXPECT_EQ(fast.flip_rounds, 1);
  EXPECT_EQ(bytes(dir.file("fast.off")), cli("cli_fast.off", "--preset fast"));
  options.fit = 5;
  const Report fit5 = simplify_file(input, dir.file("fast_fit5.off"), options);
  EXPECT_EQ(fit5.fit, 5);
  EXPECT_EQ(fit5.qem_until, 1.3);
  EXPECT_EQ(bytes(dir.file("fast_fit5.off")), cli("cli_fast_fit5.off", "--preset fast --fit 5"));
  EXPECT_NE(bytes(dir.file("fast.off")), bytes(dir.file("accurate.off")));
  EXPECT_NE(bytes(dir.file("fast_fit5.off")), bytes(dir.file("fast.off")));
}

// A wavy 24 x 24 grid whose colour steps from dark to light across x = 0.5 (uchar RGB).
std::string coloured_grid(const test::ScratchDir& dir) {
  const std::string path = dir.file("coloured.ply");
  std::ofstream out(path);
  constexpr int kCells = 24, n = kCells + 1;
  out << "ply\nformat ascii 1.0\nelement vertex " << n * n
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nelement face "
      << 2 * kCells * kCells << "\nproperty list uchar int vertex_indices\nend_header\n";
  out.precision(17);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = static_cast<double>(i) / kCells, y = static_cast<double>(j) / kCells;
      const int c = x < 0.5 ? 20 : 235;
      out << x << ' ' << y << ' ' << 0.05 * std::sin(5 * x) * std::cos(4 * y) << ' ' << c << ' ' << c << ' ' << c
          << '\n';
    }
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const int a = j * n + i;
      out << "3 " << a << ' ' << a + 1 << ' ' << a + n + 1 << "\n3 " << a << ' ' << a + n + 1 << ' ' << a + n << '\n';
    }
  return path;
}

// Options::attribute_weight is --attribute-weight: the command's bytes in
// core and out of core, other bytes than unweighed; what the input lacks
// (and arrays, which carry no attributes) is refused before any work.
TEST(Api, AttributeWeightGivesTheCommandsBytes) {
  test::ScratchDir dir;
  const std::string input = coloured_grid(dir);
  auto cli = [&](const std::string& out, const std::string& args) {
    const test::RunResult r =
        test::run_meshsimp("simplify '" + input + "' '" + dir.file(out) + "' --vertices 60 -q " + args);
    EXPECT_EQ(r.code, 0) << r.err;
    return bytes(dir.file(out));
  };
  Options options;
  options.vertices = 60;
  simplify_file(input, dir.file("plain.ply"), options);
  options.attribute_weight = "color=0.01";
  simplify_file(input, dir.file("weighed.ply"), options);
  EXPECT_EQ(bytes(dir.file("weighed.ply")), cli("cli_weighed.ply", "--attribute-weight color=0.01"));
  EXPECT_EQ(bytes(dir.file("plain.ply")), cli("cli_plain.ply", ""));
  EXPECT_NE(bytes(dir.file("weighed.ply")), bytes(dir.file("plain.ply")));
  run_job(input, dir.file("job"), dir.file("job.ply"), options, 300);
  EXPECT_EQ(bytes(dir.file("job.ply")),
            cli("cli_job.ply", "--attribute-weight color=0.01 --job '" + dir.file("cli_job") + "' --region-faces 300"));

  EXPECT_THROW(simplify(read(input), options), OptionError);  // arrays carry no colours
  options.attribute_weight = "normal=1";
  try {
    simplify_file(input, dir.file("normals.ply"), options);
    ADD_FAILURE() << "a weight on normals the input lacks was accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find(input + " has no normals"), std::string::npos) << e.what();
  }
  EXPECT_THROW(run_job(input, dir.file("normals_job"), dir.file("normals_job.ply"), options, 300), OptionError);
  EXPECT_FALSE(test::file_exists(dir.file("normals_job")));
  options.attribute_weight = "colour=-1";
  EXPECT_THROW(simplify_file(input, dir.file("bad.ply"), options), OptionError);
  options.attribute_weight = "color=0";  // weighs nothing: geometry only, arrays too
  EXPECT_EQ(simplify(read(input), options).report.vertices, 60u);
}

TEST(Api, ProgressRisesToOne) {
  Options options;
  options.vertices = 150;
  std::vector<double> seen;
  options.progress = [&seen](double f) { seen.push_back(f); };
  simplify(read(kData + "/bun_zipper_res4.ply"), options);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
}

TEST(Api, MeasureOfAMeshAgainstItselfIsZero) {
  const Mesh bunny = read(kData + "/bun_zipper_res4.ply");
  const Distance d = measure(bunny, bunny);
  EXPECT_LT(d.hausdorff, 1e-12 * d.bbox_diagonal);
  EXPECT_GT(d.bbox_diagonal, 0);
}

TEST(Api, WriteErrorsAreOutputErrors) {
  test::ScratchDir dir;
  EXPECT_THROW(write(octahedron(), dir.file("missing/out.ply")), OutputError);
  EXPECT_THROW(write(octahedron(), dir.file("out.xyz")), OutputError);
  EXPECT_THROW(read(dir.file("none.ply")), InputError);
}

TEST(Api, RunJobReachesTheTarget) {
  test::ScratchDir dir;
  Options options;
  options.ratio = 0.1;
  const JobReport r = run_job(kData + "/fandisk.off", dir.file("job"), dir.file("out.ply"), options, 1500);
  EXPECT_GT(r.regions, 1u);
  EXPECT_EQ(r.regions_computed, r.regions);
  EXPECT_EQ(read(dir.file("out.ply")).vertex_count(), r.vertices);
  EXPECT_LE(r.vertices, r.input_vertices / 10 + 1);
  EXPECT_TRUE(r.target_reached);
}

// A tetrahedron cannot lose a vertex: the report says so, rule by rule.
TEST(Api, AMissedTargetIsReportedWithItsRefusals) {
  Mesh tetra;
  tetra.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  tetra.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  Options options;
  options.vertices = 2;
  const Simplified s = simplify(tetra, options);
  EXPECT_FALSE(s.report.target_reached);
  EXPECT_EQ(s.report.refused.at("link condition"), 6u);
  EXPECT_EQ(s.report.refused.at("face flip"), 0u);
  options.vertices = 4;
  EXPECT_TRUE(simplify(tetra, options).report.target_reached);
}

}  // namespace
}  // namespace meshsimp
