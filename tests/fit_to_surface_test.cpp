// SPDX-License-Identifier: Apache-2.0
// The fitting pass (local_simplify/fit_to_surface.h) and the collapse
// schedule (SimplifyOptions::qem_until) on hand-built meshes: a coarse sphere
// moves toward the fine one and its measured two-sided distance falls, an
// exact fit stays put, frozen vertices never move, no face turns past the
// limit, the thread count changes no bit, bad arguments are refused.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

#include "audit/measure.h"
#include "distance/surface_index.h"
#include "local_simplify/fit_to_surface.h"
#include "local_simplify/simplify.h"
#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

// An original's vertices with a third of their faces' area each: the reverse
// samples simplify() passes.
void vertex_samples(const TriMesh& mesh, std::vector<Vec3>& points, std::vector<double>& weights) {
  points.clear();
  weights.clear();
  for (auto v : mesh.vertices()) {
    points.push_back(mesh.point(v));
    double w = 0;
    for (auto f : mesh.vf_range(v)) w += mesh.calc_face_area(f) / 3;
    weights.push_back(w);
  }
}

// An original surface with its index and reverse samples, as simplify() passes them.
struct Original {
  explicit Original(TriMesh m) : mesh(std::move(m)), index(mesh) { vertex_samples(mesh, points, weights); }
  TriMesh mesh;
  SurfaceIndex index;
  std::vector<Vec3> points;
  std::vector<double> weights;
};

double max_turn_deg(const TriMesh& before, const TriMesh& after) {
  double worst = 0;
  for (auto f : before.faces()) {
    const Vec3 a = before.calc_face_normal(f), b = after.calc_face_normal(f);
    worst = std::max(worst, std::acos(std::clamp(OpenMesh::dot(a, b), -1.0, 1.0)) * 180 / M_PI);
  }
  return worst;
}

TEST(FitToSurface, CoarseSphereMovesOntoTheFineOne) {
  // The level-1 icosphere's vertices lie on the unit sphere and its faces
  // inside it: the best fit pushes every vertex out, past the sphere.
  const Original fine(test::icosphere(4));
  TriMesh coarse = test::icosphere(1);
  const TriMesh start = coarse;
  const double before = measure_distance(fine.mesh, coarse).rms;

  const FitResult r = fit_to_surface(coarse, fine.index, fine.points, fine.weights, FitOptions{});
  const double after = measure_distance(fine.mesh, coarse).rms;

  EXPECT_LT(r.energy_after, 0.5 * r.energy_before);
  EXPECT_LT(after, 0.75 * before) << "two-sided rms " << before << " -> " << after;
  EXPECT_EQ(r.vertices_moved, coarse.n_vertices());
  EXPECT_GE(r.iterations, 1);
  for (auto v : coarse.vertices()) EXPECT_GT(coarse.point(v).norm(), 1.0) << "vertex " << v.idx();
  EXPECT_LE(max_turn_deg(start, coarse), FitOptions{}.max_normal_angle_deg);
}

TEST(FitToSurface, ExactFitStaysPut) {
  // A grid already on the plane it samples: no solve can lower a zero energy.
  const Original plane(test::grid(8));
  TriMesh mesh = plane.mesh;
  const FitResult r = fit_to_surface(mesh, plane.index, plane.points, plane.weights, FitOptions{});
  EXPECT_EQ(r.energy_before, 0.0);
  EXPECT_EQ(test::positions(mesh), test::positions(plane.mesh));
}

TEST(FitToSurface, FrozenVerticesNeverMove) {
  const Original fine(test::icosphere(4));
  TriMesh coarse = test::icosphere(1);
  const TriMesh start = coarse;
  FitOptions o;
  o.frozen.assign(coarse.n_vertices(), 0);
  for (std::size_t i = 0; i < o.frozen.size(); i += 2) o.frozen[i] = 1;
  fit_to_surface(coarse, fine.index, fine.points, fine.weights, o);
  std::size_t moved = 0;
  for (auto v : coarse.vertices()) {
    if (o.frozen[v.idx()])
      EXPECT_EQ(coarse.point(v), start.point(v)) << "frozen vertex " << v.idx() << " moved";
    else
      moved += coarse.point(v) != start.point(v);
  }
  EXPECT_GT(moved, 0u);
}

// A lone triangle floating above a frozen grid, the original there a much
// smaller triangle in its plane: every sample pulls the lone triangle's free
// corners onto the small one. The shape rule alone is scale-free, so the
// triangle shrank toward a point (area 1e-15 of the squared diagonal, a face
// `meshsimp check` counts as degenerate; dragon_vrip_res2 at 1% wrote 5
// such lone triangles). No face may fall below degenerate_area_limit.
TEST(FitToSurface, ALoneTriangleIsNotShrunkToAPoint) {
  auto with_triangle = [](double size) {
    TriMesh mesh = test::grid(4);
    const Vec3 c(0.5, 0.5, 1);
    const auto a = mesh.add_vertex(c + Vec3(-size, -size, 0)), b = mesh.add_vertex(c + Vec3(size, -size, 0)),
               d = mesh.add_vertex(c + Vec3(0, size, 0));
    mesh.add_face(a, b, d);
    return mesh;
  };
  const Original original(with_triangle(1e-9));
  TriMesh mesh = with_triangle(1e-3);
  FitOptions o;
  o.iterations = 20;
  o.min_gain = 0;
  o.frozen.assign(mesh.n_vertices(), 1);
  for (int k = 1; k <= 3; ++k) o.frozen[mesh.n_vertices() - k] = 0;
  const double limit = degenerate_area_limit(std::sqrt(3.0));  // the bounding box: unit cube
  const FitResult r = fit_to_surface(mesh, original.index, original.points, original.weights, o);
  const TriMesh::FaceHandle lone(static_cast<int>(mesh.n_faces() - 1));
  EXPECT_GT(mesh.calc_face_area(lone), limit) << "energy " << r.energy_before << " -> " << r.energy_after;
  EXPECT_GT(r.vertices_moved, 0u);  // it did move toward the small triangle, within the floor
}

// With the quartic term (FitOptions::quartic_weight) each solve's model
// has more curvature along the residual than plain reweighting's
// w (1 + 2 q d^2), which overshot: on the cube fitted to a sphere every
// other full step raised the energy and was taken back, each costing a
// refresh (14 refreshes for 6 solves; now 9). On the sphere none is.
TEST(FitToSurface, QuarticStepsAreMostlyKept) {
  for (const auto& [name, fine_mesh, coarse_mesh] :
       {std::tuple{"sphere", test::icosphere(4), test::icosphere(1)},
        std::tuple{"cube on sphere", test::icosphere(4), test::cube(2, 1.2)}}) {
    const Original fine(fine_mesh);
    TriMesh coarse = coarse_mesh;
    FitOptions o;
    o.iterations = 6;
    o.min_gain = 0;
    o.quartic_weight = 2;
    const FitResult r = fit_to_surface(coarse, fine.index, fine.points, fine.weights, o);
    EXPECT_EQ(r.iterations, o.iterations) << name;
    EXPECT_LE(r.refreshes, r.iterations + 1 + r.iterations / 3) << name;  // at most one step in three taken back
    EXPECT_LT(r.energy_after, 0.5 * r.energy_before) << name;
  }
}

TEST(FitToSurface, ThreadCountChangesNoBit) {
  const Original fine(test::icosphere(4));
  std::vector<std::vector<Vec3>> results;
  for (int threads : {1, 2, 4}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    TriMesh coarse = test::icosphere(2);
    fit_to_surface(coarse, fine.index, fine.points, fine.weights, FitOptions{});
    results.push_back(test::positions(coarse));
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

TEST(FitToSurface, RefusesMismatchedArguments) {
  const TriMesh fine = test::icosphere(2);
  const SurfaceIndex original(fine);
  TriMesh coarse = test::icosphere(1);
  EXPECT_THROW(fit_to_surface(coarse, original, {Vec3(0, 0, 0)}, {}, FitOptions{}), OptionError);
  FitOptions o;
  o.frozen.assign(3, 0);
  EXPECT_THROW(fit_to_surface(coarse, original, {}, {}, o), OptionError);
}

// The schedule's two ends: a switch point at the target is plain qem (the
// accurate metric takes over when nothing is left to do), one above the
// input's vertex count is the accurate metric from the start.
TEST(CollapseSchedule, EndsAreThePlainMetrics) {
  const TriMesh sphere = test::icosphere(3);
  auto run = [&](Metric metric, double qem_until) {
    TriMesh m = sphere;
    SimplifyOptions o;
    o.metric = metric;
    o.target_vertices = 100;
    o.qem_until = qem_until;
    simplify(m, o);
    return test::positions(m);
  };
  EXPECT_EQ(run(Metric::smqe, 1.004), run(Metric::qem, 0));  // round(100 * 1.004) = 100: switch at the end
  EXPECT_EQ(run(Metric::smqe, 1e6), run(Metric::smqe, 0));   // switch point above the input: never qem
  const auto mixed = run(Metric::smqe, 2);
  EXPECT_NE(mixed, run(Metric::qem, 0));
  EXPECT_NE(mixed, run(Metric::smqe, 0));
}

TEST(CollapseSchedule, WithFitReachesTheTargetValidAndDeterministic) {
  const TriMesh sphere = test::icosphere(4);
  const SurfaceIndex original(sphere);
  std::vector<std::vector<Vec3>> results;
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    TriMesh m = sphere;
    SimplifyOptions o;
    o.target_vertices = 200;
    o.qem_until = 2;
    o.fit_iterations = 4;
    const SimplifyResult r = simplify(m, o);
    EXPECT_EQ(r.vertices, 200u);
    EXPECT_EQ(test::expect_valid_surface(m, original, "schedule + fit"), 0);
    results.push_back(test::positions(m));
  }
  EXPECT_EQ(results[0], results[1]);
}

// The fit's quartic term (SimplifyOptions::fit_quartic) on three real meshes
// at 3% of their vertices, with the command's default schedule and fit:
// plain least squares leaves the largest distance to a few samples; the
// term pulls it in (measured: Hausdorff -18% beethoven, -19% bones, -29%
// fandisk; two-sided RMS +2%, +2%, -2%). Pinned: at least 10% lower
// Hausdorff in each, RMS at most 5% higher.
TEST(CollapseSchedule, FitQuarticTermLowersTheHausdorffDistance) {
  for (const char* name : {"beethoven.ply", "bones.off", "fandisk.off"}) {
    const TriMesh input = test::load(name);
    auto run = [&](double quartic) {
      TriMesh m = input;
      SimplifyOptions o;
      o.target_ratio = 0.03;
      o.qem_until = 3;
      o.fit_iterations = 8;
      o.fit_quartic = quartic;
      simplify(m, o);
      m.garbage_collection();
      return measure_distance(input, m);
    };
    const MeshDistance plain = run(0), quartic = run(SimplifyOptions{}.fit_quartic);
    EXPECT_LT(quartic.hausdorff, 0.9 * plain.hausdorff) << name;
    EXPECT_LT(quartic.rms, 1.05 * plain.rms) << name;
  }
}

}  // namespace
}  // namespace meshsimp
