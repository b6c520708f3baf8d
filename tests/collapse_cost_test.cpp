// SPDX-License-Identifier: Apache-2.0
// The collapse costs behind one interface (local_simplify/collapse_cost.h):
// a collapse that keeps a flat grid on its plane costs nothing under qem,
// amqe and smqe, one that lifts the new vertex off it costs something under
// each and raises the running estimate; every cost keeps per-vertex
// distances (qem's bound the searches of the checks at the top of the queue).
#include "local_simplify/collapse_cost.h"

#include <gtest/gtest.h>

#include "distance/surface_index.h"
#include "local_simplify/placement.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

TEST(CollapseCost, FlatCollapseIsFreeAndLiftedCostsUnderEveryMetric) {
  TriMesh mesh = test::grid(6);
  const SurfaceIndex original(mesh);
  const SimplifyOptions options;
  const std::vector<Quadric> quadrics = vertex_quadrics(mesh, options.boundary_weight);
  std::vector<Vec3> points;
  std::vector<double> weights;
  for (TriMesh::VertexHandle v : mesh.vertices()) {
    points.push_back(mesh.point(v));
    double w = 0;
    for (TriMesh::FaceHandle f : mesh.vf_range(v)) w += mesh.calc_face_area(f) / 3;
    weights.push_back(w);
  }
  WorkCounters work;
  const CostInputs in{mesh, options, original, quadrics, mesh.n_faces(), 1.0, points, weights, work};
  // An interior edge near the middle.
  TriMesh::HalfedgeHandle h;
  for (TriMesh::HalfedgeHandle x : mesh.halfedges())
    if (!mesh.is_boundary(mesh.from_vertex_handle(x)) && !mesh.is_boundary(mesh.to_vertex_handle(x))) h = x;
  ASSERT_TRUE(h.is_valid());
  const TriMesh::EdgeHandle e = mesh.edge_handle(h);
  const TriMesh::VertexHandle a = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)),
                              b = mesh.to_vertex_handle(mesh.halfedge_handle(e, 0));
  std::vector<PostFace> post;
  std::vector<TriMesh::FaceHandle> pre;
  collapse_kernel(mesh, mesh.halfedge_handle(e, 0), post, pre);
  const Vec3 middle = 0.5 * (mesh.point(a) + mesh.point(b));
  for (Metric metric : {Metric::qem, Metric::amqe, Metric::smqe}) {
    SCOPED_TRACE(metric_name(metric));
    const std::unique_ptr<CollapseCost> cost = make_collapse_cost(metric, in);
    cost->start(mesh.n_faces(), false);
    ASSERT_NE(cost->vertex_distance2(), nullptr);
    EXPECT_NEAR(cost->rms(), 0.0, 1e-12);  // the sampled distances: zero up to the index's rounding
    Candidate flat;
    Vec3 p = middle;
    ASSERT_EQ(cost->evaluate(a, b, post, pre, false, &p, &flat), Refusal::none);
    EXPECT_NEAR(flat.cost, 0.0, 1e-12);
    EXPECT_EQ(p, middle);  // not movable: the placement stays
    Candidate lifted;
    p = middle + Vec3(0, 0, 0.05);
    ASSERT_EQ(cost->evaluate(a, b, post, pre, false, &p, &lifted), Refusal::none);
    EXPECT_GT(lifted.cost, 1e-6);
    EXPECT_GT(cost->rms_after(lifted), cost->rms_after(flat));
  }
}

TEST(CollapseCost, QemKeepsTheNewVertexsDistanceToTheOriginal) {
  TriMesh mesh = test::grid(6);
  const SurfaceIndex original(mesh);
  const SimplifyOptions options;
  const std::vector<Quadric> quadrics = vertex_quadrics(mesh, options.boundary_weight);
  const std::vector<Vec3> points;
  const std::vector<double> weights;
  WorkCounters work;
  const CostInputs in{mesh, options, original, quadrics, mesh.n_faces(), 1.0, points, weights, work};
  TriMesh::HalfedgeHandle h;
  for (TriMesh::HalfedgeHandle x : mesh.halfedges())
    if (!mesh.is_boundary(mesh.from_vertex_handle(x)) && !mesh.is_boundary(mesh.to_vertex_handle(x))) h = x;
  ASSERT_TRUE(h.is_valid());
  const std::unique_ptr<CollapseCost> cost = make_collapse_cost(Metric::qem, in);
  cost->start(mesh.n_faces(), false);
  const TriMesh::VertexHandle kept = mesh.to_vertex_handle(h);
  Candidate c;
  c.valid = true;
  c.halfedge = h;
  c.position = 0.5 * (mesh.point(kept) + mesh.point(mesh.from_vertex_handle(h))) + Vec3(0, 0, 0.05);
  std::vector<PostFace> post;
  std::vector<TriMesh::FaceHandle> pre;
  collapse_kernel(mesh, h, post, pre);
  cost->before_collapse(c, post, pre);
  mesh.collapse(h);
  mesh.set_point(kept, c.position);
  std::vector<TriMesh::FaceHandle> touched;
  cost->after_collapse(kept, c, touched);
  EXPECT_NEAR((*cost->vertex_distance2())[kept.idx()], 0.05 * 0.05, 1e-12);
}

TEST(CollapseCost, RmsOfAnAreaLessMeshIsZeroOnlyWithNoError) {
  EXPECT_EQ(rms_of(4, 1), 2);
  EXPECT_EQ(rms_of(-1e-18, 1), 0);  // rounding below zero
  EXPECT_EQ(rms_of(0, 0), 0);
  EXPECT_EQ(rms_of(1, 0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace meshsimp
