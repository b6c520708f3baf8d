// SPDX-License-Identifier: Apache-2.0
// Metro-style distance: exact cases (identical meshes, an offset square, a
// mesh against a subset of itself) and determinism across thread counts.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
    // Default budget: 10 x the larger face count, less the vertex count
    // (Metro's plan takes it off twice, see sample_budget).
    EXPECT_EQ(s->samples, 10 * mesh.n_faces() - mesh.n_vertices());
    EXPECT_EQ(s->vertex_samples + s->edge_samples + s->face_samples, s->samples);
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
      }
      EXPECT_EQ(d.forward.samples, 5000u - a.n_vertices());
      EXPECT_EQ(d.backward.samples, 5000u - b.n_vertices());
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
  // Metro's plan: 121 vertices; R = 10000 - 121 = 9879 left, density 9879 per
  // unit area, so floor(L * sqrt(9879)) = floor(36.1421 * 99.393) = 3592 edge
  // samples for the total edge length L = 22 * 1 + 100 * sqrt(0.02); the faces
  // get R - 121 - 3592 = 6166.
  OneSidedDistance all = one_sided_distance(a, index, 10000, options);
  EXPECT_EQ(all.vertex_samples, 121u);
  EXPECT_EQ(all.edge_samples, 3592u);
  EXPECT_EQ(all.face_samples, 6166u);
  EXPECT_EQ(all.samples, 121u + 3592u + 6166u);
  const SampleBudget budget = sample_budget(10000, 121, 22 + 100 * std::sqrt(0.02), 1.0, options);
  EXPECT_EQ(budget.vertices, 121u);
  EXPECT_EQ(budget.edges, 3592u);
  EXPECT_EQ(budget.faces, 6166u);
  // A small budget: the edge share is capped at R, nothing is left for faces.
  all = one_sided_distance(a, index, 1000, options);
  EXPECT_EQ(all.edge_samples, 879u);
  EXPECT_EQ(all.face_samples, 0u);
  options.sample_vertices = false;  // nothing to take off twice: R = 10000
  all = one_sided_distance(a, index, 10000, options);
  EXPECT_EQ(all.vertex_samples, 0u);
  EXPECT_EQ(all.edge_samples, 3614u);  // floor(36.1421 * 100)
  EXPECT_EQ(all.face_samples, 10000u - 3614u);
  options.sample_edges = false;
  const OneSidedDistance faces_only = one_sided_distance(a, index, 1000, options);
  EXPECT_EQ(faces_only.samples, 1000u);
  EXPECT_EQ(faces_only.face_samples, 1000u);
  EXPECT_NEAR(faces_only.area_integral2, 0.25, 1e-12);
  options.sample_faces = false;
  options.sample_edges = true;
  const OneSidedDistance edges_only = one_sided_distance(a, index, 1000, options);
  EXPECT_EQ(edges_only.samples, 1000u);
  EXPECT_EQ(edges_only.edge_samples, 1000u);
  EXPECT_EQ(edges_only.area_integral2, 0.0);  // only face samples estimate the integral
}

// One right triangle at distances that grow linearly across it (a tilted
// plane above it): the mean and the RMS over Metro's composition have closed
// forms, so this pins how many samples of each kind there are and where
// they are. Vertices: d at the corners. Edges: k lattice points j / (k + 1).
// Faces: the mean of d over the triangle is d at the centroid, of d^2
// (d0^2 + d1^2 + d2^2 + d0 d1 + d1 d2 + d2 d0) / 6.
TEST(Measure, TinyTriangleMatchesClosedForm) {
  TriMesh a;
  const Vec3 p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
  a.add_face(a.add_vertex(p0), a.add_vertex(p1), a.add_vertex(p2));
  // B: a large quad in the plane z = s (x + c), above every point of A.
  const double s = 0.5, c = 0.1;
  TriMesh b;
  auto plane = [&](double x, double y) { return b.add_vertex(Vec3(x, y, s * (x + c))); };
  const auto q0 = plane(-3, -3), q1 = plane(4, -3), q2 = plane(4, 4), q3 = plane(-3, 4);
  b.add_face(q0, q1, q2);
  b.add_face(q0, q2, q3);
  auto d = [&](const Vec3& p) { return s * (p[0] + c) / std::sqrt(1 + s * s); };

  const SurfaceIndex index(b);
  const MeasureOptions options;
  // R = 100000, density 200000: floor((2 + sqrt 2) * sqrt 200000) = 1526 edge samples.
  const std::size_t n = 100003, edge_samples = 1526;
  const OneSidedDistance got = one_sided_distance(a, index, n, options);
  ASSERT_EQ(got.vertex_samples, 3u);
  ASSERT_EQ(got.edge_samples, edge_samples);
  ASSERT_EQ(got.face_samples, 100000u - 3u - edge_samples);

  double sum = 0, sum2 = 0, max = 0;
  auto add = [&](double x, double weight) {
    sum += weight * x;
    sum2 += weight * x * x;
    max = std::max(max, x);
  };
  const Vec3 corners[3] = {p0, p1, p2};
  for (const Vec3& p : corners) add(d(p), 1);
  // Edge counts: the length-proportional floor-prefix split of 152 over the
  // edges in OpenMesh's order, read back from the mesh.
  std::vector<double> lengths;
  for (auto e : a.edges()) lengths.push_back(a.calc_edge_length(e));
  double total = 0, prefix = 0;
  for (double l : lengths) total += l;
  std::size_t previous = 0;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    prefix += lengths[i];
    const std::size_t upto = i + 1 == lengths.size()
                                 ? edge_samples
                                 : static_cast<std::size_t>(std::floor(double(edge_samples) * (prefix / total)));
    const std::size_t k = upto - previous;
    previous = upto;
    const auto h = a.halfedge_handle(a.edge_handle(static_cast<int>(i)), 0);
    const Vec3 u = a.point(a.from_vertex_handle(h)), v = a.point(a.to_vertex_handle(h));
    for (std::size_t j = 1; j <= k; ++j) add(d(u + (double(j) / double(k + 1)) * (v - u)), 1);
  }
  const double d0 = d(p0), d1 = d(p1), d2 = d(p2);
  const double faces = static_cast<double>(got.face_samples);
  sum += faces * (d0 + d1 + d2) / 3;
  sum2 += faces * (d0 * d0 + d1 * d1 + d2 * d2 + d0 * d1 + d1 * d2 + d2 * d0) / 6;
  max = std::max({max, d0, d1, d2});
  const double count = static_cast<double>(got.samples);
  EXPECT_NEAR(got.max, max, 1e-12);
  // The face part is a stratified random estimate (one point per stratum of
  // ~1e-5 of the area): its standard error is ~1e-5 of the value, so 5e-4 is
  // ~50 of them. The old plan (half of R on the edges) was 2.3% off here.
  EXPECT_NEAR(got.mean, sum / count, 5e-4 * got.mean);
  EXPECT_NEAR(got.rms, std::sqrt(sum2 / count), 5e-4 * got.rms);
}

TEST(Measure, TwoSidedRmsIsTheQuadraticMean) {
  EXPECT_DOUBLE_EQ(two_sided_rms(3, 4), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(two_sided_rms(2, 2), 2.0);
  EXPECT_DOUBLE_EQ(two_sided_rms(0, 1), std::sqrt(0.5));
  const TriMesh a = square(0.0, 4), b = square(0.2, 1);
  TriMesh c = b;  // a bent copy of b: the two directions differ
  c.point(c.vertex_handle(0))[2] = 0.6;
  const MeshDistance m = measure_distance(a, c);
  ASSERT_NE(m.forward.rms, m.backward.rms);
  EXPECT_DOUBLE_EQ(m.rms, two_sided_rms(m.forward.rms, m.backward.rms));
  EXPECT_DOUBLE_EQ(m.max_rms, std::max(m.forward.rms, m.backward.rms));
  EXPECT_LT(m.rms, m.max_rms);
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
  EXPECT_EQ(keys(j), (std::set<std::string>{"a", "b", "forward", "backward", "hausdorff", "rms", "max_rms", "mean",
                                            "bbox_diagonal", "quadratic_error", "relative"}));
  for (const char* side : {"forward", "backward"}) {
    EXPECT_EQ(keys(j[side]), (std::set<std::string>{"max", "mean", "rms", "samples", "vertex_samples", "edge_samples",
                                                    "face_samples", "area"}));
    EXPECT_EQ(j[side]["samples"].get<std::size_t>(), j[side]["vertex_samples"].get<std::size_t>() +
                                                         j[side]["edge_samples"].get<std::size_t>() +
                                                         j[side]["face_samples"].get<std::size_t>());
    EXPECT_GT(j[side]["edge_samples"].get<std::size_t>(), 0u);
    EXPECT_GT(j[side]["face_samples"].get<std::size_t>(), 0u);
    EXPECT_LE(j[side]["max"].get<double>(), 1e-12);
  }
  EXPECT_EQ(keys(j["relative"]), (std::set<std::string>{"hausdorff", "rms", "max_rms", "mean"}));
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
  const double f = written["forward"]["rms"], b = written["backward"]["rms"];
  EXPECT_DOUBLE_EQ(written["rms"].get<double>(), std::sqrt((f * f + b * b) / 2));
  EXPECT_DOUBLE_EQ(written["max_rms"].get<double>(), std::max(f, b));
  EXPECT_NE(table.out.find("two-sided RMS"), std::string::npos) << table.out;

  const std::string ply = slurp(colored);
  const std::string header = ply.substr(0, ply.find("end_header"));
  for (const char* property :
       {"property uchar red", "property uchar green", "property uchar blue", "property float quality"})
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
