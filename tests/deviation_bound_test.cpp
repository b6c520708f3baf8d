// SPDX-License-Identifier: Apache-2.0
// The guaranteed two-sided bound (local_simplify/deviation_bound.h) and
// SimplifyOptions::max_deviation: what it allows, what it refuses, and that
// the measured Hausdorff distance of a bounded run stays under it.
#include "local_simplify/deviation_bound.h"

#include <gtest/gtest.h>

#include <cmath>

#include "audit/measure.h"
#include "distance/surface_index.h"
#include "local_simplify/simplify.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using test::grid;

// A tent over the unit square: four faces meeting at an apex of height h.
TriMesh tent(double h) {
  TriMesh mesh;
  const auto a = mesh.add_vertex(Vec3(0, 0, 0)), b = mesh.add_vertex(Vec3(1, 0, 0)),
             c = mesh.add_vertex(Vec3(1, 1, 0)), d = mesh.add_vertex(Vec3(0, 1, 0)),
             apex = mesh.add_vertex(Vec3(0.5, 0.5, h));
  mesh.add_face(a, b, apex);
  mesh.add_face(b, c, apex);
  mesh.add_face(c, d, apex);
  mesh.add_face(d, a, apex);
  return mesh;
}

// Flattening the tent (its four faces become the square's two triangles)
// moves the apex's point of the original 0.1 away from the new surface: it
// is allowed under a bound above that and refused under one below.
TEST(DeviationBound, FlatteningATentIsAllowedOnlyAboveItsHeight) {
  const TriMesh original = tent(0.1);
  const SurfaceIndex index(original);
  const std::vector<std::uint32_t> removed{0, 1, 2, 3};
  const std::vector<DeviationBound::Face> flat{{0, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}},
                                               {1, {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}}};
  DeviationBound below(index, 0.099);
  EXPECT_FALSE(below.allows(removed, flat, {}));
  DeviationBound above(index, 0.12);
  EXPECT_TRUE(above.allows(removed, flat, {}));
  above.commit();
  // The flat square now certifies the tent; lifting it back is within 0.12 too,
  // but a face 0.2 above the square is not (its points are out).
  const std::vector<DeviationBound::Face> lifted{{0, {Vec3(0, 0, 0.2), Vec3(1, 0, 0.2), Vec3(1, 1, 0.2)}},
                                                 {1, {Vec3(0, 0, 0.2), Vec3(1, 1, 0.2), Vec3(0, 1, 0.2)}}};
  EXPECT_FALSE(above.allows({0, 1}, lifted, {}));
}

// A 16 x 16 grid with a bump of height 0.05 at its centre: under a bound of
// 0.02 the bump stays (the run stops, saying the bound stopped it) and the
// measured Hausdorff distance is under 0.02; under 0.2 it reaches 8 vertices.
TEST(DeviationBound, SimplifyStopsAtTheBoundAndMeasureAgrees) {
  TriMesh input = grid(16);
  for (auto v : input.vertices()) {
    Vec3 p = input.point(v);
    const double r2 = (p[0] - 0.5) * (p[0] - 0.5) + (p[1] - 0.5) * (p[1] - 0.5);
    p[2] = 0.05 * std::exp(-r2 / 0.01);
    input.set_point(v, p);
  }
  for (double bound : {0.02, 0.2}) {
    TriMesh mesh = input;
    SimplifyOptions o;
    o.target_vertices = 8;
    o.max_deviation = bound;
    o.fit_iterations = 8;  // as the CLI: the bound turns the fit off
    const SimplifyResult r = simplify(mesh, o);
    const MeshDistance d = measure_distance(input, mesh);
    EXPECT_LE(d.hausdorff, bound) << bound;
    EXPECT_EQ(r.unproved_steps, 0u);
    if (bound < 0.05) {
      EXPECT_EQ(r.stop, StopReason::max_deviation);
      EXPECT_GT(r.vertices, 8u);
      EXPECT_GT(r.refused[static_cast<std::size_t>(Refusal::deviation)], 0u);
      EXPECT_GT(d.hausdorff, 0.5 * bound) << "the bound should be used, not only kept";
    } else {
      EXPECT_EQ(r.stop, StopReason::target_vertices);
      EXPECT_EQ(r.vertices, 8u);
    }
  }
}

// A non-manifold scan (twin groups collapse as one vertex): still under the
// bound, each group step proved.
TEST(DeviationBound, NonManifoldScanStaysUnderTheBound) {
  const TriMesh input = read_mesh(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply");
  const double bound = 0.01 * test::bbox_diagonal(input);
  TriMesh mesh = input;
  SimplifyOptions o;
  o.target_ratio = 0.1;
  o.max_deviation = bound;
  const SimplifyResult r = simplify(mesh, o);
  EXPECT_LT(r.vertices, r.input_vertices / 2);
  EXPECT_EQ(r.unproved_steps, 0u);
  EXPECT_LE(measure_distance(input, mesh).hausdorff, bound);
}

TEST(DeviationBound, AloneIsAStopConditionButNotWithAReference) {
  TriMesh mesh = grid(4);
  SimplifyOptions o;
  o.max_deviation = 0.05;
  const SimplifyResult r = simplify(mesh, o);  // a flat grid: the bound allows collapses inside it
  EXPECT_EQ(r.stop, StopReason::max_deviation);
  EXPECT_LT(r.vertices, 25u);
  const SurfaceIndex reference(grid(4));
  TriMesh other = grid(4);
  o.reference = &reference;
  EXPECT_THROW(simplify(other, o), OptionError);
  o.reference = nullptr;
  o.max_deviation = -1;
  EXPECT_THROW(simplify(other, o), OptionError);
}

}  // namespace
}  // namespace meshsimp
