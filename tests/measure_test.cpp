// Metro-style distance: exact cases (identical meshes, an offset square, a
// mesh against a subset of itself) and determinism across thread counts.
#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <tbb/global_control.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "audit/measure.h"
#include "tests/support/cli_runner.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

TriMesh load(const std::string& name) {
  TriMesh mesh;
  const std::string path = std::string(MESHSIMP_TEST_DATA) + "/" + name;
  if (!OpenMesh::IO::read_mesh(mesh, path)) ADD_FAILURE() << "cannot read " << path;
  return mesh;
}

// Unit square in the plane z = z0, split into two triangles.
TriMesh square(double z0, int subdivisions = 1) {
  TriMesh mesh;
  const int n = subdivisions;
  std::vector<TriMesh::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Vec3(double(i) / n, double(j) / n, z0)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = v[j * (n + 1) + i], b = v[j * (n + 1) + i + 1], c = v[(j + 1) * (n + 1) + i + 1],
                 d = v[(j + 1) * (n + 1) + i];
      mesh.add_face(a, b, c);
      mesh.add_face(a, c, d);
    }
  return mesh;
}

using test::bbox_diagonal;

TEST(Measure, IdenticalMeshesAreAtDistanceZero) {
  const TriMesh mesh = load("fandisk.off");
  const MeshDistance d = measure_distance(mesh, mesh);
  const double tol = 1e-12 * bbox_diagonal(mesh);
  for (const OneSidedDistance* s : {&d.forward, &d.backward}) {
    EXPECT_LE(s->max, tol);
    EXPECT_LE(s->mean, tol);
    EXPECT_LE(s->rms, tol);
    EXPECT_LE(s->area_integral2, tol * tol);
    // Default budget: 10 x the larger face count, within rounding.
    EXPECT_NEAR(static_cast<double>(s->samples), 10.0 * mesh.n_faces(), 2.0);
  }
  EXPECT_LE(d.hausdorff, tol);
  EXPECT_LE(d.quadratic_error, tol * tol);
  EXPECT_NEAR(d.bbox_diagonal, bbox_diagonal(mesh), 1e-12);
}

TEST(Measure, OffsetSquareIsAtDistanceH) {
  for (const double h : {0.25, 1e-3, 3.0}) {
    for (const int sub : {1, 4}) {
      const TriMesh a = square(0.0, sub), b = square(h, 1);
      MeasureOptions options;
      options.samples = 5000;
      const MeshDistance d = measure_distance(a, b, options);
      for (const OneSidedDistance* s : {&d.forward, &d.backward}) {
        EXPECT_NEAR(s->max, h, 1e-12);
        EXPECT_NEAR(s->mean, h, 1e-12);
        EXPECT_NEAR(s->rms, h, 1e-12);
        EXPECT_NEAR(s->area, 1.0, 1e-12);
        EXPECT_NEAR(s->area_integral2, h * h, 1e-12);
        EXPECT_NEAR(static_cast<double>(s->samples), 5000.0, 1.0);
      }
      EXPECT_NEAR(d.hausdorff, h, 1e-12);
      EXPECT_NEAR(d.rms, h, 1e-12);
      EXPECT_NEAR(d.mean, h, 1e-12);
      EXPECT_NEAR(d.quadratic_error, h * h, 1e-12);
      EXPECT_NEAR(d.bbox_diagonal, std::sqrt(2.0), 1e-12);

      const SurfaceIndex index(b);
      for (double x : vertex_distances(a, index)) EXPECT_NEAR(x, h, 1e-12);
    }
  }
}

TEST(Measure, SamplingComposition) {
  const TriMesh a = square(0.0, 10), b = square(0.5, 1);
  const SurfaceIndex index(b);
  MeasureOptions options;
  // 121 vertices; the remaining 879 go half to edges, half to faces.
  EXPECT_EQ(one_sided_distance(a, index, 1000, options).samples, 1000u);
  options.sample_vertices = false;
  EXPECT_EQ(one_sided_distance(a, index, 1000, options).samples, 1000u);
  options.sample_edges = false;
  const OneSidedDistance faces_only = one_sided_distance(a, index, 1000, options);
  EXPECT_EQ(faces_only.samples, 1000u);
  EXPECT_NEAR(faces_only.area_integral2, 0.25, 1e-12);
  options.sample_faces = false;
  options.sample_edges = true;
  const OneSidedDistance edges_only = one_sided_distance(a, index, 1000, options);
  EXPECT_EQ(edges_only.samples, 1000u);
  EXPECT_EQ(edges_only.area_integral2, 0.0);  // only face samples estimate the integral
}

// A surface that is part of another: every sample of the part lies on the
// whole (distance 0); the whole has samples away from the part.
TEST(Measure, SubsetIsAtZeroForwardAndPositiveBackward) {
  const TriMesh full = load("fandisk.off");
  double x_mid = 0;
  for (auto v : full.vertices()) x_mid += full.point(v)[0];
  x_mid /= static_cast<double>(full.n_vertices());
  TriMesh part;
  std::vector<TriMesh::VertexHandle> map(full.n_vertices());
  for (auto f : full.faces()) {
    Vec3 centroid(0, 0, 0);
    for (auto v : f.vertices()) centroid += full.point(v) / 3.0;
    if (centroid[0] > x_mid) continue;
    std::vector<TriMesh::VertexHandle> corners;
    for (auto v : f.vertices()) {
      if (!map[v.idx()].is_valid()) map[v.idx()] = part.add_vertex(full.point(v));
      corners.push_back(map[v.idx()]);
    }
    part.add_face(corners);
  }
  ASSERT_GT(part.n_faces(), full.n_faces() / 5);
  ASSERT_LT(part.n_faces(), full.n_faces());
  const MeshDistance d = measure_distance(part, full);
  const double diag = bbox_diagonal(full);
  EXPECT_LE(d.forward.max, 1e-12 * diag);
  EXPECT_LE(d.forward.rms, 1e-12 * diag);
  EXPECT_GT(d.backward.max, 0.05 * diag);
  EXPECT_GT(d.backward.mean, 0.0);
  EXPECT_GT(d.backward.area, d.forward.area);
  EXPECT_EQ(d.hausdorff, d.backward.max);
}

TEST(Measure, BitIdenticalForAnyThreadCount) {
  const TriMesh a = load("fandisk.off");
  TriMesh b = a;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-3 * bbox_diagonal(a));
  for (auto v : b.vertices()) b.point(v) += Vec3(noise(rng), noise(rng), noise(rng));

  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return measure_distance(a, b);
  };
  const MeshDistance one = run(1), two = run(2), four = run(4);
  for (const MeshDistance* other : {&two, &four}) {
    for (auto pair : {std::make_pair(&one.forward, &other->forward), std::make_pair(&one.backward, &other->backward)}) {
      EXPECT_EQ(pair.first->max, pair.second->max);
      EXPECT_EQ(pair.first->mean, pair.second->mean);
      EXPECT_EQ(pair.first->rms, pair.second->rms);
      EXPECT_EQ(pair.first->area_integral2, pair.second->area_integral2);
      EXPECT_EQ(pair.first->area, pair.second->area);
      EXPECT_EQ(pair.first->samples, pair.second->samples);
    }
    EXPECT_EQ(one.hausdorff, other->hausdorff);
    EXPECT_EQ(one.quadratic_error, other->quadratic_error);
  }
  EXPECT_GT(one.hausdorff, 0.0);
  // A different seed moves the face samples, not the answer by much.
  MeasureOptions reseeded;
  reseeded.seed = 42;
  const MeshDistance other_seed = measure_distance(a, b, reseeded);
  EXPECT_NE(other_seed.forward.mean, one.forward.mean);
  EXPECT_NEAR(other_seed.forward.mean, one.forward.mean, 0.02 * one.forward.mean);
  EXPECT_NEAR(other_seed.forward.rms, one.forward.rms, 0.02 * one.forward.rms);
}

TEST(Measure, ProgressReachesOne) {
  const TriMesh a = square(0.0, 20), b = square(0.1, 3);
  MeasureOptions options;
  double last = -1;
  bool monotone = true;
  options.progress = [&](double f) {
    if (f < last) monotone = false;
    last = f;
  };
  measure_distance(a, b, options);
  EXPECT_TRUE(monotone);
  EXPECT_DOUBLE_EQ(last, 1.0);
}

// ---- the `meshsimp measure` command ----

using meshsimp::test::slurp;

std::string scratch(const std::string& name) { return meshsimp::test::scratch_path("measure_" + name); }

using CliRun = meshsimp::test::RunResult;
CliRun measure_cli(const std::string& args) { return meshsimp::test::run_meshsimp("measure " + args); }

const std::string kFandisk = std::string(MESHSIMP_TEST_DATA) + "/fandisk.off";
const std::string kBunny = std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply";

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

TEST(MeasureCli, JsonSchema) {
  const CliRun r = measure_cli("--json -q --samples 20000 '" + kBunny + "' '" + kBunny + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(keys(j), (std::set<std::string>{"a", "b", "forward", "backward", "hausdorff", "rms", "mean",
                                            "bbox_diagonal", "quadratic_error", "relative"}));
  for (const char* side : {"forward", "backward"}) {
    EXPECT_EQ(keys(j[side]), (std::set<std::string>{"max", "mean", "rms", "samples", "area"}));
    EXPECT_NEAR(j[side]["samples"].get<double>(), 20000.0, 1.0);
    EXPECT_LE(j[side]["max"].get<double>(), 1e-12);
  }
  EXPECT_EQ(keys(j["relative"]), (std::set<std::string>{"hausdorff", "rms", "mean"}));
  EXPECT_EQ(j["a"], kBunny);
  EXPECT_GT(j["bbox_diagonal"].get<double>(), 0.0);
}

TEST(MeasureCli, ReportAndColoredOutputs) {
  const std::string report = scratch("report.json"), colored = scratch("colored.ply");
  std::remove(report.c_str());
  std::remove(colored.c_str());
  const std::string pair = " '" + kFandisk + "' '" + kBunny + "'";  // unrelated shapes: large distances
  const CliRun table = measure_cli("-q --samples 20000 --report '" + report + "' --colored '" + colored + "'" + pair);
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("Hausdorff distance"), std::string::npos) << table.out;
  const nlohmann::json written = nlohmann::json::parse(slurp(report));
  const CliRun json = measure_cli("-q --json --samples 20000" + pair);
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(written, nlohmann::json::parse(json.out));  // same numbers: deterministic
  EXPECT_DOUBLE_EQ(written["relative"]["hausdorff"].get<double>(),
                   written["hausdorff"].get<double>() / written["bbox_diagonal"].get<double>());

  const std::string ply = slurp(colored);
  const std::string header = ply.substr(0, ply.find("end_header"));
  for (const char* property : {"property uchar red", "property uchar green", "property uchar blue",
                               "property float quality"})
    EXPECT_NE(header.find(property), std::string::npos) << property << " missing in\n" << header;

  // Existing outputs are refused without --overwrite, replaced with it.
  EXPECT_EQ(measure_cli("-q --samples 20000 --report '" + report + "'" + pair).code, 4);
  EXPECT_EQ(measure_cli("-q --samples 20000 --colored '" + colored + "'" + pair).code, 4);
  EXPECT_EQ(measure_cli("-q --samples 20000 --overwrite --report '" + report + "'" + pair).code, 0);
  // An input is never an output; the coloured mesh must be PLY.
  EXPECT_EQ(measure_cli("-q --overwrite --colored '" + kBunny + "'" + pair).code, 4);
  EXPECT_EQ(measure_cli("-q --colored '" + scratch("x.obj") + "'" + pair).code, 2);
  EXPECT_EQ(measure_cli("-q '" + kFandisk + "' '" + scratch("missing.ply") + "'").code, 3);
  EXPECT_EQ(measure_cli("-q '" + kFandisk + "'").code, 2);
  std::remove(report.c_str());
  std::remove(colored.c_str());
}

}  // namespace
}  // namespace meshsimp
