// SPDX-License-Identifier: Apache-2.0
// The collapse engine (local_simplify/simplify.h) on tiny hand-built meshes and
// the bundled data: exact targets, valid output (manifold, no degenerate or
// flipped face), planarity and corners of flat grids, frozen vertices, the
// boundary that SMQE keeps and AMQE loses (thesis 4.4, fig. 4.18), thread-count
// determinism, stop conditions and option errors, and golden audit traces.
//
// Speed: AMQE/SMQE on the 2.5k-6.5k-vertex data meshes cost seconds per run,
// so the data-mesh validity runs reach 2% by continuing from the 10% result,
// fandisk with smqe is left out, and the frozen-vertex run on beethoven uses
// the cheap lattice (min_subdivision 0, max_subdivision 1). The full matrix
// (every metric, direct 10% and 2% runs from the input) runs only with
// MESHSIMP_SLOW_TESTS=1.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "audit/mesh_check.h"
#include "distance/surface_index.h"
#include "local_simplify/face_lattice.h"
#include "local_simplify/simplify.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using test::VH;

const Metric kMetrics[] = {Metric::qem, Metric::amqe, Metric::smqe};

SimplifyOptions options(Metric metric, std::size_t target_vertices) {
  SimplifyOptions o;
  o.metric = metric;
  o.target_vertices = target_vertices;
  return o;
}

// The cheap lattice for the data meshes (see the file comment).
SimplifyOptions fast_options(Metric metric, std::size_t target_vertices) {
  SimplifyOptions o = options(metric, target_vertices);
  o.min_subdivision = 0;
  o.max_subdivision = 1;
  return o;
}

bool slow_tests() {
  const char* e = std::getenv("MESHSIMP_SLOW_TESTS");
  return e && std::string(e) == "1";
}

double total_area(const TriMesh& mesh) {
  double a = 0;
  for (auto f : mesh.faces()) a += mesh.calc_face_area(f);
  return a;
}

// Attaches the input vertex index as a property; it is permuted with the
// vertices by simplify's garbage collection.
OpenMesh::VPropHandleT<int> tag_vertices(TriMesh& mesh) {
  OpenMesh::VPropHandleT<int> prop;
  mesh.add_property(prop, "test:original_index");
  for (VH v : mesh.vertices()) mesh.property(prop, v) = v.idx();
  return prop;
}

// Simplifies `mesh` in place and checks the exact target and a valid,
// unflipped output against `original` (default: the mesh itself).
void expect_exact_and_valid(TriMesh& mesh, const SimplifyOptions& o, const std::string& what,
                            const TriMesh* original = nullptr) {
  const SurfaceIndex index(original ? *original : mesh);
  const int input_duplicates = test::duplicate_faces(original ? *original : mesh);
  const SimplifyResult r = simplify(mesh, o);
  EXPECT_EQ(r.stop, StopReason::target_vertices) << what;
  EXPECT_EQ(r.vertices, o.target_vertices) << what;
  EXPECT_EQ(mesh.n_vertices(), o.target_vertices) << what;
  EXPECT_EQ(mesh.n_faces(), r.faces) << what;
  EXPECT_EQ(r.input_vertices - r.vertices, r.collapses) << what;
  EXPECT_TRUE(std::isfinite(r.estimated_rms) && r.estimated_rms >= 0) << what;
  test::expect_valid_surface(mesh, index, what, input_duplicates);
}

// ---------------------------------------------------------------------------
// (a) exact targets, valid output

TEST(Simplify, ReachesExactTargetWithValidOutputOnHandBuiltMeshes) {
  for (Metric m : kMetrics) {
    const std::string name = metric_name(m);
    for (std::size_t target : {40u, 12u, 6u}) {
      TriMesh sphere = test::icosphere(2);  // 162 vertices
      expect_exact_and_valid(sphere, options(m, target), name + " icosphere -> " + std::to_string(target));
      // A closed genus-0 surface stays closed: F = 2V - 4.
      EXPECT_EQ(sphere.n_faces(), 2 * target - 4) << name;
      EXPECT_EQ(test::boundary_loops(sphere), 0) << name;
    }
    const std::pair<std::function<TriMesh()>, std::vector<std::size_t>> shapes[] = {
        {[] { return test::cube(4); }, {30, 8}},
        {[] { return test::grid(12); }, {40, 8}},
        {[] { return test::two_islands(); }, {12}}};
    const char* shape_names[] = {"cube", "grid", "two islands"};
    for (int s = 0; s < 3; ++s)
      for (std::size_t target : shapes[s].second) {
        TriMesh mesh = shapes[s].first();
        expect_exact_and_valid(mesh, options(m, target), name + " " + shape_names[s] + " -> " + std::to_string(target));
      }
  }
}

TEST(Simplify, ATetrahedronCannotLoseAnyVertex) {
  for (Metric m : kMetrics) {
    TriMesh mesh = test::tetrahedron();
    const SimplifyResult r = simplify(mesh, options(m, 1));
    EXPECT_EQ(r.vertices, 4u) << metric_name(m);
    EXPECT_EQ(r.faces, 4u) << metric_name(m);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_EQ(r.stop, StopReason::no_valid_collapse);
    EXPECT_FALSE(target_reached(r.stop));
    // Each of the 6 edges would fold two faces onto each other.
    EXPECT_EQ(r.refused[static_cast<std::size_t>(Refusal::link_condition)], 6u) << metric_name(m);
    std::size_t total = 0;
    for (std::size_t n : r.refused) total += n;
    EXPECT_EQ(total, 6u) << metric_name(m);
  }
}

TEST(Simplify, EveryEdgeBetweenFrozenVerticesIsRefusedAsFrozen) {
  for (Metric m : kMetrics) {
    TriMesh mesh = test::icosphere(0);  // 12 vertices, 30 edges
    SimplifyOptions o = options(m, 3);
    o.frozen.assign(mesh.n_vertices(), 1);
    const SimplifyResult r = simplify(mesh, o);
    EXPECT_EQ(r.collapses, 0u) << metric_name(m);
    EXPECT_EQ(r.stop, StopReason::no_valid_collapse);
    EXPECT_EQ(r.refused[static_cast<std::size_t>(Refusal::frozen)], 30u) << metric_name(m);
    EXPECT_STREQ(refusal_name(Refusal::frozen), "frozen");
  }
}

TEST(Simplify, IslandsKeepAtLeastATetrahedronEach) {
  for (Metric m : kMetrics) {
    TriMesh mesh = test::two_islands();
    simplify(mesh, options(m, 1));
    const auto parts = test::components(mesh);
    ASSERT_EQ(parts.size(), 2u) << metric_name(m);
    for (const auto& p : parts) EXPECT_GE(p.size(), 3u) << metric_name(m);
  }
}

// Data meshes at 10% and then 2% (continuing from the 10% result when
// `chained`, else directly from the input), checked against the true original.
// Default options: with min_subdivision 0 (corner-only AMQE on the first
// collapses) fandisk comes out with faces folded flat onto the surface
// upside down, which corner samples cannot see.
void data_mesh_targets(const std::string& file, Metric m, bool chained) {
  const TriMesh original = test::load(file);
  const std::size_t n = original.n_vertices();
  const std::size_t t10 = (n + 5) / 10, t2 = (2 * n + 50) / 100;
  const std::string what = file + " " + metric_name(m);
  TriMesh mesh = original;
  SimplifyOptions o = options(m, t10);
  expect_exact_and_valid(mesh, o, what + " 10%", &original);
  o.target_vertices = t2;
  if (chained) {
    expect_exact_and_valid(mesh, o, what + " 10% -> 2%", &original);
  } else {
    TriMesh direct = original;
    expect_exact_and_valid(direct, o, what + " 2%", &original);
  }
}

// These caught faces folded over the original (beethoven qem and smqe, fandisk
// amqe at 10%) when the engine only compared each face with its current normal;
// the engine now also checks each post-kernel face against the original.
TEST(Simplify, BeethovenAt10And2PercentIsValid) {
  for (Metric m : kMetrics) data_mesh_targets("beethoven.ply", m, true);
}

// See BeethovenAt10And2PercentIsValid.
TEST(Simplify, FandiskAt10And2PercentIsValid) {
  data_mesh_targets("fandisk.off", Metric::qem, true);
  data_mesh_targets("fandisk.off", Metric::amqe, true);
  if (slow_tests()) data_mesh_targets("fandisk.off", Metric::smqe, true);  // ~25 s
}

TEST(Simplify, SlowDataMeshMatrixWithDefaultOptions) {
  if (!slow_tests()) GTEST_SKIP() << "set MESHSIMP_SLOW_TESTS=1 (several minutes)";
  for (const char* file : {"beethoven.ply", "fandisk.off"})
    for (Metric m : kMetrics) data_mesh_targets(file, m, false);
}

// ---------------------------------------------------------------------------
// (b) flat grids stay flat; QEM and SMQE keep the square's corners

TEST(Simplify, FlatGridStaysExactlyPlanar) {
  for (Metric m : kMetrics)
    for (int n : {8, 12})
      for (std::size_t target : {30u, 6u, 4u}) {
        TriMesh mesh = test::grid(n);
        simplify(mesh, options(m, target));
        for (VH v : mesh.vertices()) EXPECT_LE(std::abs(mesh.point(v)[2]), 1e-12) << metric_name(m);
        for (auto f : mesh.faces()) EXPECT_GT(mesh.calc_face_normal(f)[2], 0.0) << metric_name(m) << ": flipped";
      }
}

TEST(Simplify, FlatGridKeepsItsCornersAndAreaWithQemAndSmqe) {
  // AMQE does not: see AmqeLosesTheBoundarySmqeKeepsIt.
  for (Metric m : {Metric::qem, Metric::smqe})
    for (int n : {8, 12, 16})
      for (std::size_t target : {30u, 12u, 6u, 4u}) {
        TriMesh mesh = test::grid(n);
        simplify(mesh, options(m, target));
        const std::string what =
            std::string(metric_name(m)) + " grid " + std::to_string(n) + " -> " + std::to_string(target);
        for (Vec3 corner : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)}) {
          double nearest = 1e300;
          for (VH v : mesh.vertices()) nearest = std::min(nearest, (mesh.point(v) - corner).norm());
          // Bit-exact when the grid coordinates are dyadic (n = 8, 16); within
          // the eigen-solver's rounding otherwise.
          EXPECT_LE(nearest, n == 12 ? 1e-12 : 0.0) << what << ": corner " << corner;
        }
        EXPECT_NEAR(total_area(mesh), 1.0, 1e-12) << what;
        for (VH v : mesh.vertices()) {
          if (!mesh.is_boundary(v)) continue;
          const Vec3 p = mesh.point(v);
          const double to_border = std::min({std::abs(p[0]), std::abs(p[1]), std::abs(1 - p[0]), std::abs(1 - p[1])});
          EXPECT_LE(to_border, 1e-12) << what << ": boundary vertex off the square's border " << p;
        }
      }
}

// ---------------------------------------------------------------------------
// (c) frozen vertices

void expect_frozen_kept(const TriMesh& input, Metric m, std::size_t target, bool fast, std::uint64_t seed) {
  TriMesh mesh = input;
  const auto prop = tag_vertices(mesh);
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> frozen(mesh.n_vertices(), 0);
  std::size_t count = 0;
  for (auto& f : frozen)
    if (rng() % 5 == 0) f = 1, ++count;
  SimplifyOptions o = fast ? fast_options(m, target) : options(m, target);
  o.frozen = frozen;
  std::vector<CollapseRecord> trace;
  o.audit = [&](const CollapseRecord& c) { trace.push_back(c); };
  const SimplifyResult r = simplify(mesh, o);
  const std::string what = std::string(metric_name(m)) + " " + std::to_string(input.n_vertices()) + " vertices";
  EXPECT_GT(r.collapses, input.n_vertices() / 3) << what << ": the test should actually simplify";
  std::map<int, Vec3> survivors;
  for (VH v : mesh.vertices()) {
    const int id = mesh.property(prop, v);
    ASSERT_GE(id, 0);
    ASSERT_LT(id, static_cast<int>(input.n_vertices()));
    EXPECT_TRUE(survivors.emplace(id, mesh.point(v)).second) << what << ": property duplicated";
  }
  std::size_t kept = 0;
  for (VH v : input.vertices()) {
    if (!frozen[v.idx()]) continue;
    const auto it = survivors.find(v.idx());
    if (it == survivors.end()) {
      ADD_FAILURE() << what << ": frozen vertex " << v.idx() << " removed";
      continue;
    }
    EXPECT_EQ(it->second, input.point(v)) << what << ": frozen vertex " << v.idx() << " moved";
    ++kept;
  }
  EXPECT_EQ(kept, count);
  for (const CollapseRecord& c : trace) {
    EXPECT_FALSE(frozen[c.removed]) << what << ": frozen vertex " << c.removed << " in a record as removed";
    if (frozen[c.kept]) {
      EXPECT_EQ(c.position, input.point(VH(c.kept))) << what;
    }
  }
}

// A planar hexagon fan: centre 0, rim 1..6. With the rim frozen the only
// collapses are centre -> rim vertex, and each would join that rim vertex to
// three rim vertices it does not touch (in a region, another region may hold
// those edges already: the stitched mesh would get four faces on an edge).
TriMesh hexagon_fan() {
  TriMesh mesh;
  std::vector<VH> v{mesh.add_vertex(Vec3(0, 0, 0))};
  for (int i = 0; i < 6; ++i) v.push_back(mesh.add_vertex(Vec3(std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), 0)));
  for (int i = 0; i < 6; ++i) mesh.add_face(v[0], v[1 + i], v[1 + (i + 1) % 6]);
  return mesh;
}

TEST(Simplify, ACollapseNeverJoinsTwoFrozenVertices) {
  for (Metric m : kMetrics) {
    TriMesh mesh = hexagon_fan();
    SimplifyOptions o = options(m, 6);
    o.frozen = {0, 1, 1, 1, 1, 1, 1};
    const SimplifyResult r = simplify(mesh, o);
    EXPECT_EQ(r.collapses, 0u) << metric_name(m);
    EXPECT_EQ(mesh.n_vertices(), 7u) << metric_name(m);
    // Control: with one rim vertex free, the centre and that vertex may merge.
    TriMesh free_one = hexagon_fan();
    o.frozen = {0, 1, 1, 0, 1, 1, 1};
    EXPECT_EQ(simplify(free_one, o).collapses, 1u) << metric_name(m);
  }
}

TEST(Simplify, FrozenVerticesNeverMoveNorDisappear) {
  for (Metric m : kMetrics) {
    expect_frozen_kept(test::grid(12), m, 50, false, 1);
    expect_frozen_kept(test::icosphere(2), m, 40, false, 2);
  }
  const TriMesh beethoven = test::load("beethoven.ply");
  expect_frozen_kept(beethoven, Metric::qem, 600, true, 3);
  expect_frozen_kept(beethoven, Metric::amqe, 600, true, 4);
  if (slow_tests()) expect_frozen_kept(beethoven, Metric::smqe, 600, true, 5);
}

// ---------------------------------------------------------------------------
// (d) SMQE keeps the boundary that AMQE loses (thesis 4.4, fig. 4.18): the
// forward term alone is zero for any in-plane shrinking of a flat mesh, so
// AMQE cuts corners and gives up area; the reverse term of SMQE charges every
// original vertex left uncovered.

struct BoundaryOutcome {
  double area = 0;
  int corners = 0;      // of the square, kept exactly
  double backward = 0;  // max distance of an original vertex to the result
};

BoundaryOutcome boundary_outcome(const TriMesh& input, Metric m, std::size_t target) {
  TriMesh mesh = input;
  EXPECT_EQ(simplify(mesh, options(m, target)).vertices, target);
  BoundaryOutcome out;
  out.area = total_area(mesh);
  for (Vec3 corner : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)})
    for (VH v : mesh.vertices())
      if (mesh.point(v) == corner) ++out.corners;
  const SurfaceIndex result(mesh);
  for (VH v : input.vertices())
    out.backward = std::max(out.backward, std::sqrt(result.closest(input.point(v)).distance2));
  return out;
}

TEST(Simplify, AmqeLosesTheBoundarySmqeKeepsIt) {
  struct Case {
    const char* name;
    TriMesh mesh;
    std::size_t target;
  };
  Case cases[] = {{"grid 8 -> 6", test::grid(8), 6},
                  {"grid 16 -> 12", test::grid(16), 12},
                  {"grid 16 with a 2x2 hole -> 12", test::grid_with_hole(16, 7, 9), 12}};
  for (Case& c : cases) {
    const double area = total_area(c.mesh);
    const BoundaryOutcome amqe = boundary_outcome(c.mesh, Metric::amqe, c.target);
    const BoundaryOutcome smqe = boundary_outcome(c.mesh, Metric::smqe, c.target);
    std::printf("  %s: area %.6f of %.6f (amqe) vs %.6f (smqe); corners %d vs %d; backward max %.4f vs %.2g\n", c.name,
                amqe.area, area, smqe.area, amqe.corners, smqe.corners, amqe.backward, smqe.backward);
    // SMQE: the whole square, every corner, every original vertex covered.
    EXPECT_NEAR(smqe.area, area, 1e-12) << c.name;
    EXPECT_EQ(smqe.corners, 4) << c.name;
    EXPECT_LE(smqe.backward, 1e-12) << c.name;
    // AMQE: loses at least a quarter of the area (40% when it sampled only
    // edge midpoints early on, before kOneSidedMinLevel), a corner, and
    // leaves original vertices a tenth of the square away.
    EXPECT_LT(amqe.area, 0.75 * area) << c.name;
    EXPECT_LE(amqe.corners, 2) << c.name;
    EXPECT_GT(amqe.backward, 0.1) << c.name;
  }
  // The hole itself survives with both (the link condition never closes a
  // boundary loop): two loops.
  for (Metric m : {Metric::amqe, Metric::smqe}) {
    TriMesh mesh = test::grid_with_hole(16, 7, 9);
    simplify(mesh, options(m, 12));
    EXPECT_EQ(test::boundary_loops(mesh), 2) << metric_name(m);
  }
}

// ---------------------------------------------------------------------------
// (e) determinism across thread counts

struct ThreadRun {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> faces;
  std::vector<CollapseRecord> trace;
};

ThreadRun run_with_threads(const TriMesh& input, SimplifyOptions o, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  TriMesh mesh = input;
  ThreadRun run;
  o.audit = [&](const CollapseRecord& c) { run.trace.push_back(c); };
  simplify(mesh, o);
  run.points = test::positions(mesh);
  run.faces = test::face_indices(mesh);
  return run;
}

TEST(Simplify, OutputDoesNotDependOnTheThreadCount) {
  const TriMesh bunny = read_mesh(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply");
  TriMesh bumpy = test::icosphere(2);
  for (VH v : bumpy.vertices()) bumpy.set_point(v, bumpy.point(v) * (1 + 0.05 * std::sin(7 * bumpy.point(v)[0])));
  for (Metric m : {Metric::amqe, Metric::smqe})
    for (const TriMesh* mesh : std::vector<const TriMesh*>{&bunny, &bumpy}) {
      const SimplifyOptions o = options(m, mesh == &bunny ? 100 : 40);
      const ThreadRun one = run_with_threads(*mesh, o, 1), two = run_with_threads(*mesh, o, 2);
      ASSERT_GT(one.trace.size(), 100u);  // bunny: 528 -> ~112 (no valid collapse left), bumpy: 162 -> 40
      EXPECT_EQ(one.points, two.points) << metric_name(m);  // bit-identical
      EXPECT_EQ(one.faces, two.faces) << metric_name(m);
      ASSERT_EQ(one.trace.size(), two.trace.size());
      for (std::size_t i = 0; i < one.trace.size(); ++i) {
        EXPECT_EQ(one.trace[i].removed, two.trace[i].removed) << i;
        EXPECT_EQ(one.trace[i].kept, two.trace[i].kept) << i;
        EXPECT_EQ(one.trace[i].position, two.trace[i].position) << i;
        EXPECT_EQ(one.trace[i].cost, two.trace[i].cost) << i;
      }
    }
  // Ties everywhere (a flat grid: every AMQE cost is 0) are broken by edge
  // index, not by which thread finished first.
  const SimplifyOptions o = options(Metric::amqe, 20);
  EXPECT_EQ(run_with_threads(test::grid(10), o, 1).points, run_with_threads(test::grid(10), o, 2).points);
}

// ---------------------------------------------------------------------------
// (f) stop conditions and option errors

TEST(Simplify, FaceTarget) {
  for (Metric m : kMetrics) {
    TriMesh sphere = test::icosphere(2);  // 320 faces, every collapse removes 2
    SimplifyOptions o;
    o.metric = m;
    o.target_faces = 100;
    SimplifyResult r = simplify(sphere, o);
    EXPECT_EQ(r.stop, StopReason::target_faces);
    EXPECT_EQ(r.faces, 100u);
    EXPECT_EQ(sphere.n_faces(), 100u);
    EXPECT_EQ(r.vertices, 52u);     // V = F/2 + 2
    TriMesh grid = test::grid(10);  // 200 faces; boundary collapses remove 1
    o.target_faces = 51;
    r = simplify(grid, o);
    EXPECT_EQ(r.stop, StopReason::target_faces);
    EXPECT_TRUE(r.faces == 51u || r.faces == 50u) << r.faces;
    EXPECT_EQ(grid.n_faces(), r.faces);
  }
}

TEST(Simplify, RatioTarget) {
  for (Metric m : kMetrics) {
    TriMesh sphere = test::icosphere(2);  // 162 vertices
    SimplifyOptions o;
    o.metric = m;
    o.target_ratio = 0.1;
    SimplifyResult r = simplify(sphere, o);
    EXPECT_EQ(r.stop, StopReason::target_vertices);
    EXPECT_EQ(r.vertices, 16u);  // round(16.2)
    // The larger of ratio and vertex target wins.
    TriMesh again = test::icosphere(2);
    o.target_vertices = 40;
    EXPECT_EQ(simplify(again, o).vertices, 40u);
    // Ratio 1 is allowed and does nothing.
    TriMesh same = test::icosphere(2);
    SimplifyOptions one;
    one.metric = m;
    one.target_ratio = 1;
    r = simplify(same, one);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_EQ(same.n_vertices(), 162u);
  }
}

TEST(Simplify, MaxErrorStopsEarlyWithinTheBound) {
  for (Metric m : kMetrics) {
    const TriMesh input = test::icosphere(2);
    TriMesh unbounded = input;
    const SimplifyResult full = simplify(unbounded, options(m, 8));
    ASSERT_GT(full.estimated_rms, 0.0);
    std::vector<std::vector<CollapseRecord>> traces;
    std::size_t previous = 0;
    for (double fraction : {0.02, 0.1, 0.5}) {
      const double bound = fraction * full.estimated_rms;
      TriMesh mesh = input;
      SimplifyOptions o;  // max_error as the only stop condition
      o.metric = m;
      o.max_error = bound;
      traces.emplace_back();
      o.audit = [&](const CollapseRecord& c) { traces.back().push_back(c); };
      const SimplifyResult r = simplify(mesh, o);
      const std::string what = std::string(metric_name(m)) + " max_error " + std::to_string(bound);
      EXPECT_EQ(r.stop, StopReason::max_error) << what;
      EXPECT_LE(r.estimated_rms, bound) << what;
      EXPECT_GT(r.vertices, 8u) << what;
      EXPECT_LT(r.vertices, 162u) << what;
      // A looser bound continues the same collapse sequence further.
      if (previous) {
        EXPECT_LE(r.vertices, previous) << what;
      }
      previous = r.vertices;
    }
    for (std::size_t k = 1; k < traces.size(); ++k) {
      ASSERT_GE(traces[k].size(), traces[k - 1].size());
      for (std::size_t i = 0; i < traces[k - 1].size(); ++i) {
        EXPECT_EQ(traces[k][i].removed, traces[k - 1][i].removed);
        EXPECT_EQ(traces[k][i].position, traces[k - 1][i].position);
      }
    }
  }
}

TEST(Simplify, AmqeRunningEstimateMatchesAFullRecomputation) {
  // estimated_rms = sqrt(D / A) at the engine's final subdivision level
  // (floor(log4(F_o / F)) clamped to [max(min, 2), max]: amqe, having no
  // reverse term, samples at least level 2).
  for (std::size_t target : {100u, 30u, 12u}) {
    const TriMesh input = test::icosphere(2);
    TriMesh mesh = input;
    const SimplifyOptions o = options(Metric::amqe, target);
    const SimplifyResult r = simplify(mesh, o);
    int level = 0;
    while (level < o.max_subdivision && r.faces * (std::size_t(4) << (2 * level)) <= input.n_faces()) ++level;
    level = std::max(level, std::max(o.min_subdivision, 2));
    const SurfaceIndex index(input);
    const ForwardError e = forward_error(mesh, index, level);
    EXPECT_NEAR(r.estimated_rms, std::sqrt(e.amqe), 1e-9 * std::sqrt(e.amqe)) << target << " vertices, level " << level;
  }
}

TEST(Simplify, OptionErrors) {
  const TriMesh input = test::grid(4);
  auto expect_option_error = [&](SimplifyOptions o, const std::string& what) {
    TriMesh mesh = input;
    EXPECT_THROW(simplify(mesh, o), OptionError) << what;
    EXPECT_EQ(mesh.n_vertices(), input.n_vertices()) << what << ": mesh changed before the error";
  };
  SimplifyOptions none;
  expect_option_error(none, "no stop condition");
  SimplifyOptions o = options(Metric::amqe, 10);
  o.target_ratio = 1.5;
  expect_option_error(o, "ratio > 1");
  o.target_ratio = -0.1;
  expect_option_error(o, "ratio < 0");
  o = options(Metric::smqe, 10);
  o.frozen.assign(input.n_vertices() + 1, 0);
  expect_option_error(o, "frozen mask too long");
  o.frozen.assign(3, 1);
  expect_option_error(o, "frozen mask too short");
  o = options(Metric::qem, 10);
  o.max_error = -1;
  expect_option_error(o, "negative max error");
  o = options(Metric::amqe, 10);
  o.min_subdivision = 3;
  o.max_subdivision = 2;
  expect_option_error(o, "min > max subdivision");
  EXPECT_THROW(parse_metric("QEM"), OptionError);
  EXPECT_EQ(parse_metric("smqe"), Metric::smqe);
  // An empty frozen mask is fine, so is one of the right size.
  TriMesh mesh = input;
  o = options(Metric::amqe, 10);
  o.frozen.assign(input.n_vertices(), 0);
  EXPECT_NO_THROW(simplify(mesh, o));
}

// ---------------------------------------------------------------------------
// (g) golden audit traces
//
// tests/data/golden/<name>.txt holds the CollapseRecord sequence of a run:
// "removed kept x y z cost" per line (%.17g). Indices must match exactly,
// positions within 1e-9 of the mesh's bounding-box diagonal, costs within
// 1e-9 relative (plus 1e-12 of the largest cost, for costs that are rounding
// noise around 0).
//
// To regenerate after an intentional change of the collapse order or costs:
//   MESHSIMP_UPDATE_GOLDEN=1 ./build/meshsimp_tests --gtest_filter='SimplifyGolden.*'
// then review `git diff --stat tests/data/golden` and commit the files.

std::string golden_path(const std::string& name) {
  return std::string(MESHSIMP_TEST_DATA) + "/golden/" + name + ".txt";
}

void check_golden(const std::string& name, const TriMesh& input, const SimplifyOptions& options_in) {
  TriMesh mesh = input;
  SimplifyOptions o = options_in;
  std::vector<CollapseRecord> trace;
  o.audit = [&](const CollapseRecord& c) { trace.push_back(c); };
  const SimplifyResult r = simplify(mesh, o);
  const char* update = std::getenv("MESHSIMP_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::ofstream out(golden_path(name));
    ASSERT_TRUE(out) << "cannot write " << golden_path(name);
    out << "# meshsimp golden audit trace: " << name << " (" << metric_name(o.metric) << ", " << r.input_vertices
        << " -> " << r.vertices << " vertices, stop: " << stop_reason_name(r.stop) << ")\n";
    out << "# removed kept x y z cost\n";
    char line[256];
    for (const CollapseRecord& c : trace) {
      std::snprintf(line, sizeof line, "%u %u %.17g %.17g %.17g %.17g\n", c.removed, c.kept, c.position[0],
                    c.position[1], c.position[2], c.cost);
      out << line;
    }
    std::printf("  wrote %s (%zu records)\n", golden_path(name).c_str(), trace.size());
    return;
  }
  std::ifstream in(golden_path(name));
  ASSERT_TRUE(in) << golden_path(name) << " missing: run with MESHSIMP_UPDATE_GOLDEN=1 to create it";
  std::vector<CollapseRecord> want;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    CollapseRecord c{};
    s >> c.removed >> c.kept >> c.position[0] >> c.position[1] >> c.position[2] >> c.cost;
    ASSERT_FALSE(s.fail()) << "bad golden line: " << line;
    want.push_back(c);
  }
  double max_cost = 0;
  for (const CollapseRecord& c : want) max_cost = std::max(max_cost, std::abs(c.cost));
  const double scale = test::bbox_diagonal(input);
  ASSERT_EQ(trace.size(), want.size()) << name << ": number of collapses";
  int failures = 0;
  for (std::size_t i = 0; i < want.size() && failures < 5; ++i) {
    const CollapseRecord &g = trace[i], &w = want[i];
    const bool same = g.removed == w.removed && g.kept == w.kept && (g.position - w.position).norm() <= 1e-9 * scale &&
                      std::abs(g.cost - w.cost) <= 1e-9 * std::abs(w.cost) + 1e-12 * max_cost;
    if (!same) {
      ++failures;
      ADD_FAILURE() << name << ": collapse " << i << " is " << g.removed << " -> " << g.kept << " at " << g.position
                    << " cost " << g.cost << ", golden " << w.removed << " -> " << w.kept << " at " << w.position
                    << " cost " << w.cost;
    }
  }
}

// A saddle z = x y / 4 over an 8 x 8 grid: every cost distinct and non-zero.
TriMesh saddle_grid() {
  TriMesh mesh = test::grid(8);
  for (VH v : mesh.vertices()) {
    Vec3 p = mesh.point(v);
    p[2] = p[0] * p[1] / 4;
    mesh.set_point(v, p);
  }
  return mesh;
}

TEST(SimplifyGolden, BunnyRes4To100) {
  // Read with meshsimp::read_mesh (it repairs the file's non-manifold faces);
  // a change of the reader's repairs changes this trace too.
  const TriMesh bunny = read_mesh(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply");
  check_golden("bunny_res4_amqe_100", bunny, options(Metric::amqe, 100));
  check_golden("bunny_res4_smqe_100", bunny, options(Metric::smqe, 100));
}

TEST(SimplifyGolden, SaddleGridTo10) {
  check_golden("saddle8_amqe_10", saddle_grid(), options(Metric::amqe, 10));
  check_golden("saddle8_smqe_10", saddle_grid(), options(Metric::smqe, 10));
}

// --no-self-intersections on a non-manifold scan: bun_zipper_res4 (1 crossing
// pair as read) to 10% wrote 10 crossing pairs with the default options
// (`meshsimp check`). With the rule none is added: every collapse after which
// a moved face would cross another is refused, and the fitting pass is off.
TEST(Simplify, NoSelfIntersectionsAddsNoCrossingPair) {
  const std::string input = std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply";
  const std::size_t before = check_mesh(read_triangle_soup(input)).self_intersecting_pairs;
  auto crossing_pairs = [&](bool rule, SimplifyResult* result) {
    TriMesh mesh = read_mesh(input);
    SimplifyOptions o;
    o.target_ratio = 0.1;
    // qem without the fit: the default run no longer crosses on this scan
    // (0 pairs since faces may not turn against the original), qem still does.
    o.metric = Metric::qem;
    o.no_self_intersections = rule;
    *result = simplify(mesh, o);
    const std::string out = test::scratch_path("nsi_" + std::to_string(rule) + ".off");
    write_mesh(mesh, out);
    const std::size_t pairs = check_mesh(read_triangle_soup(out)).self_intersecting_pairs;
    std::remove(out.c_str());
    return pairs;
  };
  SimplifyResult plain, ruled;  // both stop near 58-60 vertices for 45: the scan's non-manifold floor
  const std::size_t without = crossing_pairs(false, &plain), with = crossing_pairs(true, &ruled);
  EXPECT_GT(without, before) << "the case no longer shows what the rule prevents";
  EXPECT_LE(with, before);
}

// Issue 13 item 13: smqe on one vertex of high valence. An OBJ n-gon, which
// the reader fan-splits from its first corner, took 3 s at n = 1000, 15 s at
// 2000 and over 120 s at 5000 at 48528d1: every collapse re-evaluated at once
// the edges whose neighbourhood changed, among them the hub's two border
// edges, whose kernels hold all n faces and n reverse samples (n^2 pairs),
// so the work grew as n^3. Counted, not timed, at n and 2n: the candidates
// costed grow linearly (lazy re-evaluation: the hub's edges are costed again
// only when they reach the top of the queue), and the reverse-sample work per
// kernel face stays flat, i.e. it is linear in the kernel size. What stays
// quadratic in n is inherent to the fan: every kernel at the hub holds the
// hub's n faces (as its ring), and the hub's interior edges, refused by the
// link condition, are looked at again after every collapse (cheaply: no
// kernel is built for them).
TriMesh fan_split_ngon(int n) {
  TriMesh mesh;
  std::vector<VH> v;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    v.push_back(mesh.add_vertex(Vec3(std::cos(a), std::sin(a), 0)));
  }
  for (int i = 1; i + 1 < n; ++i) mesh.add_face(v[0], v[i], v[i + 1]);
  return mesh;
}

TEST(Simplify, HighValenceFanWorkIsLinearInTheKernels) {
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  std::vector<SimplifyResult::Work> work;
  for (const int n : {300, 600}) {
    TriMesh mesh = fan_split_ngon(n);
    SimplifyOptions o;  // plain smqe
    o.target_ratio = 0.1;
    const SimplifyResult r = simplify(mesh, o);
    EXPECT_EQ(r.vertices, static_cast<std::size_t>(n / 10)) << n;
    work.push_back(r.work);
    std::printf("n=%d: %llu evaluations, %llu kernels, %llu kernel faces, %llu reverse pairs\n", n,
                static_cast<unsigned long long>(r.work.evaluations), static_cast<unsigned long long>(r.work.kernels),
                static_cast<unsigned long long>(r.work.kernel_faces),
                static_cast<unsigned long long>(r.work.reverse_pairs));
  }
  const auto growth = [&](std::uint64_t SimplifyResult::Work::*count) {
    return static_cast<double>(work[1].*count) / static_cast<double>(work[0].*count);
  };
  EXPECT_LT(growth(&SimplifyResult::Work::kernels), 2.5);  // n = 300: 1295, 600: 2567
  const double pairs_per_face = growth(&SimplifyResult::Work::reverse_pairs) / growth(&SimplifyResult::Work::kernel_faces);
  EXPECT_LT(pairs_per_face, 1.25);  // 7.9 and 8.4 pairs per kernel face
  EXPECT_LT(growth(&SimplifyResult::Work::reverse_pairs), 5.0);  // 4.2: n kernels of n faces
}

}  // namespace
}  // namespace meshsimp
