// SPDX-License-Identifier: Apache-2.0
// SimplifyOptions::reference: distances measured against a given surface
// instead of the input (what the partitioned pipeline passes: region + halo).
#include <gtest/gtest.h>

#include "distance/surface_index.h"
#include "local_simplify/simplify.h"
#include "tests/support/test_meshes.h"

namespace meshsimp::test {
namespace {

TEST(SimplifyReference, TheInputItselfAsReferenceChangesNothing) {
  for (Metric metric : {Metric::amqe, Metric::smqe}) {
    const TriMesh original = icosphere(3);
    TriMesh plain = original, referenced = original;
    const SurfaceIndex index(original);
    SimplifyOptions options;
    options.metric = metric;
    options.target_vertices = 120;
    simplify(plain, options);
    options.reference = &index;
    simplify(referenced, options);
    EXPECT_EQ(positions(plain), positions(referenced)) << metric_name(metric);
    EXPECT_EQ(face_indices(plain), face_indices(referenced)) << metric_name(metric);
  }
}

// A grid at z = h measured against the plane z = 0: every collapse keeps the
// distance h, so the running estimate is h (not 0 as against itself).
TEST(SimplifyReference, ErrorsAreMeasuredAgainstTheReference) {
  const double h = 0.01;
  const TriMesh plane = grid(8, 1.0, 0.0);
  const SurfaceIndex index(plane);
  TriMesh lifted = grid(8, 1.0, h);
  SimplifyOptions options;
  options.metric = Metric::amqe;
  options.target_vertices = 30;
  options.reference = &index;
  const SimplifyResult result = simplify(lifted, options);
  EXPECT_NEAR(result.estimated_rms, h, 1e-12);
  TriMesh alone = grid(8, 1.0, h);
  options.reference = nullptr;
  EXPECT_NEAR(simplify(alone, options).estimated_rms, 0, 1e-12);
}

}  // namespace
}  // namespace meshsimp::test
