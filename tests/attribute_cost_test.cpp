// SPDX-License-Identifier: Apache-2.0
// local_simplify/attribute_cost (--attribute-weight): a colour that is linear
// over a plane costs nothing to collapse, a colour step does; on a flat grid
// (every collapse free for the geometry) a weighed colour keeps the step's
// vertices, so the output's colour error falls; the running RMS estimate and
// --max-error stay geometric; the option's text is checked.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "audit/measure_attributes.h"
#include "local_simplify/attribute_cost.h"
#include "local_simplify/simplify_attributes.h"
#include "mesh/bounding_box.h"
#include "mesh/errors.h"

namespace meshsimp {
namespace {

TriMesh grid(int n) {
  TriMesh mesh;
  std::vector<TriMesh::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Vec3(double(i) / n, double(j) / n, 0)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.add_face(v[a], v[a + 1], v[a + n + 2]);
      mesh.add_face(v[a], v[a + n + 2], v[a + n + 1]);
    }
  return mesh;
}

// uchar RGB from a field of the position (0..255, the same in every channel but blue = 0).
MeshAttributes colours(const TriMesh& mesh, double (*field)(const Vec3&)) {
  MeshAttributes a;
  for (const char* name : {"red", "green", "blue"})
    a.vertex.push_back({name, "uchar", attribute_role(name), {}});
  for (const auto v : mesh.vertices()) {
    const double x = field(mesh.point(v));
    a.vertex[0].values.push_back(x);
    a.vertex[1].values.push_back(255 - x);
    a.vertex[2].values.push_back(0);
  }
  return a;
}

double ramp(const Vec3& p) { return 255 * p[0]; }
// A colour that changes from vertex to vertex (a hash of the grid position): every collapse costs colour.
double noise(const Vec3& p) {
  const long i = std::lround(p[0] * 20), j = std::lround(p[1] * 20);
  return static_cast<double>((i * 7919 + j * 104729 + i * j * 31) % 256);
}
// A step a little off the grid's columns (x = 0.45 .. 0.55 is one column of cells at n = 10).
double step(const Vec3& p) { return p[0] < 0.52 ? 0.0 : 255.0; }

TEST(AttributeCost, ALinearColourIsFreeAStepCosts) {
  const TriMesh mesh = grid(10);
  SimplifyOptions options;
  const AttributeWeights w = parse_attribute_weights("color=1");
  weigh_attributes(colours(mesh, ramp), w, bounding_box(mesh).diagonal(), "grid", &options);
  ASSERT_EQ(options.attribute_weights.size(), 3u);
  const AttributeQuadrics linear(mesh, options);
  weigh_attributes(colours(mesh, step), w, bounding_box(mesh).diagonal(), "grid", &options);
  const AttributeQuadrics stepped(mesh, options);
  // Interior vertices 5,5 and 6,5 (x = 0.5 and 0.6: across the step), and 2,5 - 3,5 (both left of it).
  const auto at = [](int i, int j) { return TriMesh::VertexHandle(j * 11 + i); };
  for (const Vec3 p : {Vec3(0.5, 0.5, 0), Vec3(0.55, 0.5, 0), Vec3(0.6, 0.5, 0)}) {
    EXPECT_NEAR(linear.delta(at(5, 5), at(6, 5), p), 0, 1e-12);
    EXPECT_GT(stepped.delta(at(5, 5), at(6, 5), p), 1e-3);
  }
  EXPECT_NEAR(stepped.delta(at(2, 5), at(3, 5), Vec3(0.25, 0.5, 0)), 0, 1e-12);
  // Weighs linearly.
  weigh_attributes(colours(mesh, step), parse_attribute_weights("color=2"), bounding_box(mesh).diagonal(), "grid",
                   &options);
  const AttributeQuadrics twice(mesh, options);
  EXPECT_NEAR(twice.delta(at(5, 5), at(6, 5), Vec3(0.5, 0.5, 0)),
              2 * stepped.delta(at(5, 5), at(6, 5), Vec3(0.5, 0.5, 0)), 1e-12);
}

struct Output {
  TriMesh mesh;
  MeshAttributes carried;
  SimplifyResult result;
};

Output simplify_grid(const MeshAttributes& attributes, const std::string& weights, Metric metric, double max_error) {
  Output r{grid(20), {}, {}};
  SimplifyOptions options;
  options.metric = metric;
  options.target_vertices = 60;
  options.max_error = max_error;
  if (!weights.empty())
    weigh_attributes(attributes, parse_attribute_weights(weights), bounding_box(r.mesh).diagonal(), "grid", &options);
  r.result = simplify_with_attributes(r.mesh, options, attributes, {}, &r.carried);
  return r;
}

TEST(AttributeCost, AWeighedColourKeepsAStepOnAFlatGrid) {
  const TriMesh fine = grid(20);
  const MeshAttributes a = colours(fine, step);
  for (const Metric metric : {Metric::qem, Metric::smqe}) {
    const Output plain = simplify_grid(a, "", metric, std::numeric_limits<double>::infinity());
    const Output weighed = simplify_grid(a, "color=1", metric, std::numeric_limits<double>::infinity());
    ASSERT_EQ(plain.result.stop, StopReason::target_vertices);
    ASSERT_EQ(weighed.result.stop, StopReason::target_vertices);
    const double e_plain = measure_color(fine, a, plain.mesh, plain.carried).rms;
    const double e_weighed = measure_color(fine, a, weighed.mesh, weighed.carried).rms;
    EXPECT_LT(e_weighed, 0.7 * e_plain) << metric_name(metric) << ": plain " << e_plain << " weighed " << e_weighed;
    // Flat: the geometry is exact either way, and the running estimate is of geometry only.
    EXPECT_NEAR(weighed.result.estimated_rms, 0, 1e-12) << metric_name(metric);
  }
}

TEST(AttributeCost, MaxErrorAndTheEstimateStayGeometric) {
  // Every collapse of the flat grid is free for the geometry and costs
  // colour; the colour's cost must not count against --max-error.
  const MeshAttributes a = colours(grid(20), noise);
  for (const Metric metric : {Metric::qem, Metric::smqe}) {
    const Output r = simplify_grid(a, "color=1", metric, 1e-9);
    EXPECT_EQ(r.result.stop, StopReason::target_vertices) << metric_name(metric);
    EXPECT_NEAR(r.result.estimated_rms, 0, 1e-12) << metric_name(metric);
  }
}

TEST(AttributeCost, TheOptionTextIsChecked) {
  const AttributeWeights w = parse_attribute_weights("uv=0.5,color=2,normal=0");
  EXPECT_EQ(w.color, 2);
  EXPECT_EQ(w.uv, 0.5);
  EXPECT_EQ(w.normal, 0);
  EXPECT_FALSE(parse_attribute_weights("color=0").any());
  for (const char* bad : {"", "color", "color=", "color=-1", "color=x", "color=1e999", "colors=1", "color=1,,uv=1"})
    EXPECT_THROW(parse_attribute_weights(bad), OptionError) << bad;
  // A weight for what the mesh does not carry is refused, naming the file.
  SimplifyOptions options;
  try {
    weigh_attributes(colours(grid(2), ramp), parse_attribute_weights("normal=1"), 1, "in.ply", &options);
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("in.ply has no normals"), std::string::npos) << e.what();
  }
  // Zero weights leave the options geometry-only.
  weigh_attributes(colours(grid(2), ramp), parse_attribute_weights("color=0"), 1, "in.ply", &options);
  EXPECT_TRUE(options.attribute_weights.empty());
  EXPECT_TRUE(options.attribute_values.empty());
}

}  // namespace
}  // namespace meshsimp
