// SPDX-License-Identifier: Apache-2.0
#include "mesh/mesh_stats.h"

#include <gtest/gtest.h>

#include "mesh/io/mesh_io.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using VH = OpenMesh::VertexHandle;

using test::corner_tetrahedron;

TEST(MeshStats, Tetrahedron) {
  const MeshStats s = compute_stats(corner_tetrahedron());
  EXPECT_EQ(s.vertices, 4u);
  EXPECT_EQ(s.faces, 4u);
  EXPECT_EQ(s.edges, 6u);
  EXPECT_EQ(s.boundary_edges, 0u);
  EXPECT_EQ(s.boundary_loops, 0u);
  EXPECT_EQ(s.components, 1u);
  EXPECT_EQ(s.nonmanifold_vertices, 0u);
  EXPECT_EQ(s.degenerate_faces, 0u);
  EXPECT_EQ(s.isolated_vertices, 0u);
  EXPECT_EQ(s.bbox_min, Vec3(0, 0, 0));
  EXPECT_EQ(s.bbox_max, Vec3(1, 1, 1));
  EXPECT_DOUBLE_EQ(s.bbox_diagonal, std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(s.area, 1.5 + std::sqrt(3.0) / 2);
}

TEST(MeshStats, SquareOfTwoTriangles) {
  TriMesh m;
  const VH a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(1, 1, 0)),
           d = m.add_vertex(Vec3(0, 1, 0));
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  const MeshStats s = compute_stats(m);
  EXPECT_EQ(s.vertices, 4u);
  EXPECT_EQ(s.faces, 2u);
  EXPECT_EQ(s.edges, 5u);
  EXPECT_EQ(s.boundary_edges, 4u);
  EXPECT_EQ(s.boundary_loops, 1u);
  EXPECT_EQ(s.components, 1u);
  EXPECT_EQ(s.nonmanifold_vertices, 0u);
  EXPECT_DOUBLE_EQ(s.area, 1.0);
}

TEST(MeshStats, TwoDisjointTriangles) {
  TriMesh m;
  for (double x : {0.0, 5.0}) {
    const VH a = m.add_vertex(Vec3(x, 0, 0)), b = m.add_vertex(Vec3(x + 1, 0, 0)), c = m.add_vertex(Vec3(x, 1, 0));
    m.add_face(a, b, c);
  }
  const MeshStats s = compute_stats(m);
  EXPECT_EQ(s.components, 2u);
  EXPECT_EQ(s.boundary_loops, 2u);
  EXPECT_EQ(s.boundary_edges, 6u);
}

TEST(MeshStats, BowtieVertexIsNonManifold) {
  // Two triangles touching only at vertex 0.
  TriMesh m;
  const VH o = m.add_vertex(Vec3(0, 0, 0));
  const VH a = m.add_vertex(Vec3(1, 0, 0)), b = m.add_vertex(Vec3(1, 1, 0));
  const VH c = m.add_vertex(Vec3(-1, 0, 0)), d = m.add_vertex(Vec3(-1, -1, 0));
  m.add_face(o, a, b);
  m.add_face(o, c, d);
  const MeshStats s = compute_stats(m);
  EXPECT_EQ(s.nonmanifold_vertices, 1u);
  EXPECT_EQ(s.components, 2u);  // vertex contact does not connect faces
  EXPECT_EQ(s.boundary_loops, 2u);
}

TEST(MeshStats, DegenerateAndIsolated) {
  TriMesh m;
  const VH a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(2, 0, 0)),
           d = m.add_vertex(Vec3(0, 1, 0));
  m.add_vertex(Vec3(10, 10, 10));  // isolated
  m.add_face(a, b, d);
  m.add_face(b, c, d);
  m.add_face(a, c, b);  // collinear: zero area
  const MeshStats s = compute_stats(m);
  EXPECT_EQ(s.degenerate_faces, 1u);
  EXPECT_EQ(s.isolated_vertices, 1u);
  EXPECT_EQ(s.vertices, 5u);
  EXPECT_EQ(s.bbox_max, Vec3(10, 10, 10));
}

TEST(MeshStats, DeletedElementsAreSkipped) {
  TriMesh m = corner_tetrahedron();
  m.delete_face(OpenMesh::FaceHandle(3), false);
  const MeshStats s = compute_stats(m);
  EXPECT_EQ(s.faces, 3u);
  EXPECT_EQ(s.boundary_loops, 1u);
  EXPECT_EQ(s.boundary_edges, 3u);
  EXPECT_EQ(s.components, 1u);
}

TEST(MeshStats, BundledMeshes) {
  const std::string data = MESHSIMP_TEST_DATA;
  const MeshStats bones = compute_stats(read_mesh(data + "/bones.off"));
  EXPECT_EQ(bones.components, 26u);
  EXPECT_EQ(bones.boundary_loops, 0u);
  const MeshStats fandisk = compute_stats(read_mesh(data + "/fandisk.off"));
  EXPECT_EQ(fandisk.components, 1u);
  EXPECT_EQ(fandisk.boundary_edges, 0u);
  EXPECT_EQ(fandisk.nonmanifold_vertices, 0u);
  EXPECT_EQ(fandisk.edges, 6475u + 12946u - 2u);  // Euler, genus 0
  const MeshStats beethoven = compute_stats(read_mesh(data + "/beethoven.ply"));
  EXPECT_EQ(beethoven.components, 3u);
}

}  // namespace
}  // namespace meshsimp
