// SPDX-License-Identifier: Apache-2.0
// Attributes out of core (job format 6, stitch/job_attributes.h): a coloured
// and a textured input through `simplify --job` in small regions give
// attributes within the in-core run's error bounds (`measure --attributes`),
// the colours are what the in-core fit gives on the same geometry, texture seams and material borders stay seams, and
// the bytes do not depend on threads or on a kill and resume.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "distance/surface_index.h"
#include "distance/transfer_attributes.h"
#include "local_simplify/fit_attributes.h"
#include "mesh/attributes.h"
#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

using test::file_exists;
using test::run_meshsimp;
using test::slurp;

std::string scratch(const std::string& name) { return test::scratch_path("jobattr_" + name); }

constexpr int kGrid = 60;  // 7,200 faces: 10 regions of at most 800

double wave(double x, double y) { return 0.1 * std::sin(6 * x) * std::cos(5 * y); }

// A wavy grid whose vertices carry a smooth colour (uchar RGB).
const std::string& coloured_input() {
  static const std::string path = [] {
    const std::string p = scratch("coloured.ply");
    std::ofstream out(p);
    const int n = kGrid + 1;
    out << "ply\nformat ascii 1.0\nelement vertex " << n * n
        << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nelement face "
        << 2 * kGrid * kGrid << "\nproperty list uchar int vertex_indices\nend_header\n";
    out.precision(17);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = static_cast<double>(i) / kGrid, y = static_cast<double>(j) / kGrid;
        out << x << ' ' << y << ' ' << wave(x, y) << ' ' << std::lround(127.5 + 127.5 * std::sin(4 * x)) << ' '
            << std::lround(127.5 + 127.5 * std::cos(3 * y)) << ' ' << std::lround(255 * x * y) << '\n';
      }
    for (int j = 0; j < kGrid; ++j)
      for (int i = 0; i < kGrid; ++i) {
        const int a = j * n + i;
        out << "3 " << a << ' ' << a + 1 << ' ' << a + n + 1 << "\n3 " << a << ' ' << a + n + 1 << ' ' << a + n << '\n';
      }
    return p;
  }();
  return path;
}

// The same grid as an OBJ with two texture charts (x < 0.5 at u in [0, 0.45],
// x > 0.5 at u in [0.55, 1]: a seam along x = 0.5) and two materials (a
// border along y = 0.5).
std::string textured_obj(const std::string& name, bool colours) {
  {
    const std::string p = scratch(name);
    std::ofstream(scratch("textured.mtl")) << "newmtl top\nKd 1 0 0\nnewmtl bottom\nKd 0 0 1\n";
    std::ofstream out(p);
    out.precision(17);
    out << "mtllib jobattr_textured.mtl\n";
    const int n = kGrid + 1, half = kGrid / 2;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = static_cast<double>(i) / kGrid, y = static_cast<double>(j) / kGrid;
        out << "v " << x << ' ' << y << ' ' << wave(x, y);
        // A colour finer than the output (every other vertex), on a smooth ramp.
        if (colours) out << ' ' << ((i + j) % 2 ? 0.2 : 0.8) << ' ' << x << ' ' << y;
        out << '\n';
      }
    // vt rows: chart 0 for columns 0..half, chart 1 for columns half..kGrid.
    const auto vt = [&](int chart, int i, int j) {
      return chart == 0 ? j * (half + 1) + i + 1 : n * (half + 1) + j * (kGrid - half + 1) + (i - half) + 1;
    };
    for (int chart = 0; chart < 2; ++chart)
      for (int j = 0; j < n; ++j)
        for (int i = chart == 0 ? 0 : half; i <= (chart == 0 ? half : kGrid); ++i) {
          const double x = static_cast<double>(i) / kGrid, y = static_cast<double>(j) / kGrid;
          out << "vt " << (chart == 0 ? 0.9 * x : 0.55 + 0.9 * (x - 0.5)) << ' ' << y << '\n';
        }
    for (int part = 0; part < 2; ++part) {
      out << "usemtl " << (part == 0 ? "bottom" : "top") << '\n';
      for (int j = part * half; j < (part + 1) * half; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const int chart = i < half ? 0 : 1;
          const auto c = [&](int ii, int jj) {
            return std::to_string(jj * n + ii + 1) + "/" + std::to_string(vt(chart, ii, jj));
          };
          out << "f " << c(i, j) << ' ' << c(i + 1, j) << ' ' << c(i + 1, j + 1) << '\n';
          out << "f " << c(i, j) << ' ' << c(i + 1, j + 1) << ' ' << c(i, j + 1) << '\n';
        }
    }
    return p;
  }
}

const std::string& textured_input() {
  static const std::string path = textured_obj("textured.obj", false);
  return path;
}

const std::string kRegions = " --ratio 0.05 --region-faces 800";

nlohmann::json measure(const std::string& a, const std::string& b) {
  const test::RunResult r = run_meshsimp("measure '" + a + "' '" + b + "' --attributes --json");
  EXPECT_EQ(r.code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

std::string job_output(const std::string& input, const std::string& name, int threads, const std::string& args = "") {
  const std::string out = scratch(name), dir = scratch(name + ".job");
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
  const test::RunResult r = run_meshsimp("simplify '" + input + "' '" + out + "'" + kRegions + " --job '" + dir +
                                         "' --threads " + std::to_string(threads) + " -q " + args);
  EXPECT_EQ(r.code, 0) << r.err;
  return out;
}

TEST(JobAttributes, ColoursOutOfCoreAreWithinTheInCoreBoundsAndTheInCoreFit) {
  const std::string input = coloured_input(), core = scratch("coloured_core.ply");
  ASSERT_EQ(run_meshsimp("simplify '" + input + "' '" + core + "' --ratio 0.05 -q --overwrite").code, 0);
  const std::string job = job_output(input, "coloured_job.ply", 2);
  const nlohmann::json c = measure(input, core), j = measure(input, job);
  ASSERT_TRUE(j.contains("color")) << j.dump();
  const double core_rms = c["color"]["rms"], job_rms = j["color"]["rms"];
  // Measured: in core 1.05, out of core (10 regions) 1.25 colour units, geometric RMS +29%.
  EXPECT_GT(core_rms, 0.5);
  EXPECT_LE(job_rms, 1.5 * core_rms) << "in core " << core_rms;
  EXPECT_LE(static_cast<double>(j["rms"]), 1.5 * static_cast<double>(c["rms"]));

  // The colours are the in-core fit's on the job's geometry
  // (local_simplify/fit_attributes.h): closest-point values, then the
  // least-squares fit over both surfaces, here computed in memory.
  MeshAttributes in, out;
  const TriMesh original = read_mesh(input, nullptr, &in);
  const TriMesh simplified = read_mesh(job, nullptr, &out);
  ASSERT_EQ(out.vertex.size(), 3u);
  const SurfaceIndex index(original);
  MeshAttributes expected = out;
  for (const auto v : simplified.vertices()) {
    const SurfacePoint hit = index.closest(simplified.point(v));
    std::vector<double> values;
    interpolate_attributes(index, in, hit.triangle, hit.point, &values);
    for (int k = 0; k < 3; ++k) expected.vertex[k].values[v.idx()] = clamp_to_type("uchar", values[k]);
  }
  fit_attributes(original, in, index, simplified, &expected);
  std::size_t exact = 0;
  for (const auto v : simplified.vertices()) {
    bool same = true;
    for (int k = 0; k < 3; ++k) {
      const double e = expected.vertex[k].values[v.idx()], got = out.vertex[k].values[v.idx()];
      EXPECT_LE(std::abs(e - got), 1.0) << "vertex " << v.idx() << " channel " << k;
      same = same && e == got;
    }
    exact += same;
  }
  EXPECT_GE(exact, simplified.n_vertices() * 95 / 100);  // the rest: a rounding tie (summation order)
}

TEST(JobAttributes, AttributeWeightWeighsTheRegions) {
  // simplify --job --attribute-weight: the job keeps the weight (job status),
  // the regions weigh the colours (other collapses than unweighed), and the
  // colour error stays within the in-core weighed run's bounds.
  const std::string input = coloured_input(), core = scratch("weighed_core.ply");
  const std::string weight = " --attribute-weight color=0.001";
  ASSERT_EQ(run_meshsimp("simplify '" + input + "' '" + core + "' --ratio 0.05 -q --overwrite" + weight).code, 0);
  const std::string plain = job_output(input, "unweighed_job.ply", 2);
  const std::string weighed = job_output(input, "weighed_job.ply", 2, weight);
  const test::RunResult status = run_meshsimp("job status '" + weighed + ".job' --json");
  ASSERT_EQ(status.code, 0) << status.err;
  EXPECT_EQ(nlohmann::json::parse(status.out).at("options").value("attribute_weight", ""), "color=0.001");
  EXPECT_NE(slurp(plain), slurp(weighed));
  const nlohmann::json c = measure(input, core), j = measure(input, weighed);
  EXPECT_LE(static_cast<double>(j["color"]["rms"]), 1.5 * static_cast<double>(c["color"]["rms"]));
  // What the input does not carry cannot be weighed: refused before the job starts.
  const std::string dir = scratch("weigh_normals.job");
  const test::RunResult r = run_meshsimp("simplify '" + input + "' '" + scratch("weigh_normals.ply") + "'" +
                                         kRegions + " --job '" + dir + "' --attribute-weight normal=1 -q");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("has no normals"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(dir));
}

TEST(JobAttributes, JobPartitionRefusesAWeightOnWhatTheInputLacks) {
  // `job partition --attribute-weight` names the file and the attribute
  // before it makes the job directory (it once failed in every region).
  const std::string input = coloured_input(), dir = scratch("partition_weigh_uv.job");
  std::system(("rm -rf '" + dir + "'").c_str());
  const test::RunResult r =
      run_meshsimp("job partition '" + input + "' '" + dir + "' --ratio 0.05 --region-faces 800 --attribute-weight uv=1 -q");
  EXPECT_EQ(r.code, 2) << r.err;  // an option error
  EXPECT_NE(r.err.find(input + " has no texture coordinates"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(dir));
  // What it has is weighed: the partition is made and keeps the weight.
  const test::RunResult ok = run_meshsimp("job partition '" + input + "' '" + dir +
                                          "' --ratio 0.05 --region-faces 800 --attribute-weight color=0.001 -q");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(file_exists(dir + "/manifest.h5"));
}

TEST(JobAttributes, ATexturedMeshsColoursAreTheInCoreFitOnTheJobsGeometry) {
  // A cut mesh (two charts, two materials) with `v x y z r g b` colours: out
  // of core its colours are fitted as in core, one value per position.
  const std::string input = textured_obj("textured_coloured.obj", true);
  const std::string job = job_output(input, "textured_coloured_job.obj", 2);
  MeshAttributes in, out;
  const TriMesh original = read_mesh(input, nullptr, &in);
  const TriMesh simplified = read_mesh(job, nullptr, &out);
  ASSERT_TRUE(out.cut());
  ASSERT_GE(out.find(AttributeRole::red), 0);
  const SurfaceIndex index(original);
  MeshAttributes expected = out;
  for (const auto v : simplified.vertices()) {
    const SurfacePoint hit = index.closest(simplified.point(v));
    std::vector<double> values;
    interpolate_attributes(index, in, hit.triangle, hit.point, &values);
    for (std::size_t k = 0; k < values.size(); ++k)
      if (in.vertex[k].role == AttributeRole::red || in.vertex[k].role == AttributeRole::green ||
          in.vertex[k].role == AttributeRole::blue)
        expected.vertex[k].values[v.idx()] = clamp_to_type(in.vertex[k].type, values[k]);
  }
  fit_attributes(original, in, index, simplified, &expected);
  const int red = out.find(AttributeRole::red);
  std::size_t close = 0;
  for (const auto v : simplified.vertices())
    close += std::abs(expected.vertex[red].values[v.idx()] - out.vertex[red].values[v.idx()]) <= 0.02;
  // The closest-point values of a colour alternating from vertex to vertex
  // are 0.2 or 0.8 almost everywhere; the fit's are near the mean, 0.5.
  EXPECT_GE(close, simplified.n_vertices() * 95 / 100) << "of " << simplified.n_vertices();
}

TEST(JobAttributes, TextureSeamsAndMaterialBordersStaySeamsWithinTheInCoreBounds) {
  const std::string input = textured_input(), core = scratch("textured_core.obj");
  ASSERT_EQ(run_meshsimp("simplify '" + input + "' '" + core + "' --ratio 0.05 -q --overwrite").code, 0);
  const std::string job = job_output(input, "textured_job.obj", 2);
  const nlohmann::json c = measure(input, core), j = measure(input, job);
  ASSERT_TRUE(j.contains("texture_deviation")) << j.dump();
  const double core_dev = c["texture_deviation"]["rms"], job_dev = j["texture_deviation"]["rms"];
  EXPECT_LE(job_dev, 1.5 * core_dev + 1e-4) << "in core " << core_dev;
  EXPECT_LE(static_cast<double>(j["rms"]), 1.5 * static_cast<double>(c["rms"]) + 1e-4);

  MeshAttributes a;
  const TriMesh mesh = read_mesh(job, nullptr, &a);
  ASSERT_TRUE(a.cut());
  ASSERT_EQ(a.materials.size(), 2u);
  const int u = a.find(AttributeRole::tex_u);
  ASSERT_GE(u, 0);
  // No face spans the seam (its corners' u all in one chart) or the material border.
  std::map<std::uint32_t, int> copies;
  for (const auto v : mesh.vertices()) ++copies[a.position[v.idx()]];
  std::size_t seam_positions = 0;
  for (const auto& [p, n] : copies) seam_positions += n > 1;
  EXPECT_GT(seam_positions, 4u) << "the seam and the border kept some vertices";
  for (const auto f : mesh.faces()) {
    int left = 0, right = 0;
    std::set<std::int32_t> materials;
    for (const auto v : mesh.fv_range(f)) {
      (a.vertex[u].values[v.idx()] < 0.5 ? left : right)++;
      materials.insert(a.material[v.idx()]);
    }
    EXPECT_TRUE(left == 3 || right == 3) << "face " << f.idx() << " spans the seam";
    EXPECT_EQ(materials.size(), 1u) << "face " << f.idx() << " spans the material border";
  }
  EXPECT_EQ(slurp(job_output(input, "textured_job1.obj", 1)), slurp(job)) << "1 and 2 threads differ";
}

TEST(JobAttributes, KilledColouredRunResumesToTheSameBytes) {
  const std::string input = coloured_input();
  const std::string reference_path = job_output(input, "coloured_ref.ply", 1);
  const std::string reference = slurp(reference_path);
  ASSERT_FALSE(reference.empty());
  MeshAttributes carried;
  read_mesh(reference_path, nullptr, &carried);
  ASSERT_EQ(carried.vertex.size(), 3u) << "the job's output has its colours";
  EXPECT_EQ(slurp(job_output(input, "coloured_t2.ply", 2)), reference) << "1 and 2 threads differ";
  const std::string dir = scratch("coloured_killed.job"), out = scratch("coloured_killed.ply");
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
    if (!test::killed_when_file_appears({"simplify", input, out, "--ratio", "0.05", "--region-faces", "800", "--job", dir,
                                         "--threads", "1"},
                                        dir + "/results/result_00002.h5", std::chrono::seconds(60)))
      continue;  // finished before the kill: try again
    EXPECT_FALSE(file_exists(out));
    const test::RunResult r =
        run_meshsimp("simplify '" + input + "' '" + out + "'" + kRegions + " --job '" + dir + "' --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("partition already done, resuming"), std::string::npos) << r.err;
    EXPECT_TRUE(slurp(out) == reference) << "resumed output differs";
    return;
  }
  GTEST_SKIP() << "the run always finished before it could be killed";
}

}  // namespace
}  // namespace meshsimp
