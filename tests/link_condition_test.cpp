// SPDX-License-Identifier: Apache-2.0
// The engine's thread-safe link condition (local_simplify/link_condition.h):
// a tetrahedron has no valid collapse, a flat grid's interior edges do, it is
// never looser than OpenMesh's is_collapse_ok, and link_refusal tells a
// three-edge hole from the last face of an island.
#include "local_simplify/link_condition.h"

#include <gtest/gtest.h>

#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using HH = TriMesh::HalfedgeHandle;

TEST(LinkCondition, TetrahedronHasNoValidCollapse) {
  const TriMesh mesh = test::tetrahedron();
  for (HH h : mesh.halfedges()) {
    EXPECT_FALSE(link_condition_ok(mesh, h));
    EXPECT_EQ(link_refusal(mesh, h), Refusal::link_condition);
  }
}

TEST(LinkCondition, FlatGridInteriorEdgesMayCollapse) {
  const TriMesh mesh = test::grid(6);
  std::size_t interior = 0;
  for (HH h : mesh.halfedges()) {
    const bool inside = !mesh.is_boundary(mesh.from_vertex_handle(h)) && !mesh.is_boundary(mesh.to_vertex_handle(h));
    if (!inside) continue;
    ++interior;
    EXPECT_TRUE(link_condition_ok(mesh, h)) << h.idx();
  }
  EXPECT_GT(interior, 0u);
}

TEST(LinkCondition, NeverLooserThanOpenMesh) {
  TriMesh mesh = test::grid_with_hole(8, 3, 5);
  std::size_t allowed = 0, refused = 0;
  for (HH h : mesh.halfedges()) {
    if (link_condition_ok(mesh, h)) {
      ++allowed;
      EXPECT_TRUE(mesh.is_collapse_ok(h)) << h.idx();
    } else {
      ++refused;
    }
  }
  EXPECT_GT(allowed, 0u);
  EXPECT_GT(refused, 0u);
}

TEST(LinkCondition, RefusalNamesAHoleOfThreeEdges) {
  // A 4 x 4 grid with one interior triangle removed: a hole of three edges.
  TriMesh mesh = test::grid(4);
  TriMesh::FaceHandle inner;
  for (TriMesh::FaceHandle f : mesh.faces()) {
    bool interior = true;
    for (TriMesh::VertexHandle v : mesh.fv_range(f)) interior = interior && !mesh.is_boundary(v);
    if (interior) inner = f;
  }
  ASSERT_TRUE(inner.is_valid());
  mesh.delete_face(inner, false);
  mesh.garbage_collection();
  std::size_t holes = 0;
  for (HH h : mesh.halfedges()) {
    if (!mesh.is_boundary(h)) continue;
    const bool three = mesh.next_halfedge_handle(mesh.next_halfedge_handle(mesh.next_halfedge_handle(h))) == h;
    if (!three) continue;
    ++holes;
    EXPECT_EQ(link_refusal(mesh, h), Refusal::hole_of_three);
    EXPECT_EQ(link_refusal(mesh, mesh.opposite_halfedge_handle(h)), Refusal::hole_of_three);
  }
  EXPECT_EQ(holes, 3u);
  // A lone triangle's boundary is a 3-edge loop too, but it is an island's last face.
  TriMesh lone;
  lone.add_face(lone.add_vertex(Vec3(0, 0, 0)), lone.add_vertex(Vec3(1, 0, 0)), lone.add_vertex(Vec3(0, 1, 0)));
  for (HH h : lone.halfedges()) EXPECT_EQ(link_refusal(lone, h), Refusal::link_condition);
}

}  // namespace
}  // namespace meshsimp
