// SPDX-License-Identifier: Apache-2.0
// The vertex-kind rules (local_simplify/kind_rules.h): without seams or twins
// they are inactive and a frozen end decides the direction (it is kept, and
// stays where it is); two frozen ends may not collapse; a caller's seam mark
// makes them active and only lets a seam vertex go onto a seam neighbour.
#include "local_simplify/kind_rules.h"

#include <gtest/gtest.h>

#include "mesh/errors.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using HH = TriMesh::HalfedgeHandle;
using VH = TriMesh::VertexHandle;

const std::function<bool(HH)> kNoGroups = [](HH) { return true; };

TriMesh::EdgeHandle interior_edge(const TriMesh& mesh) {
  for (TriMesh::EdgeHandle e : mesh.edges()) {
    const HH h = mesh.halfedge_handle(e, 0);
    if (!mesh.is_boundary(mesh.from_vertex_handle(h)) && !mesh.is_boundary(mesh.to_vertex_handle(h))) return e;
  }
  return TriMesh::EdgeHandle();
}

TEST(KindRules, AFrozenEndIsKeptWhereItIs) {
  const TriMesh mesh = test::grid(6);
  const TriMesh::EdgeHandle e = interior_edge(mesh);
  ASSERT_TRUE(e.is_valid());
  const VH a = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)),
           b = mesh.to_vertex_handle(mesh.halfedge_handle(e, 0));
  SimplifyOptions options;
  options.frozen.assign(mesh.n_vertices(), 0);
  {
    const KindRules rules(mesh, options);
    EXPECT_FALSE(rules.active());
    KindRules::Direction d;
    ASSERT_EQ(rules.direction(e, kNoGroups, &d), Refusal::none);
    EXPECT_EQ(mesh.from_vertex_handle(d.halfedge), a);  // halfedge 0 when both may go
    EXPECT_FALSE(d.keep_a || d.keep_b);
  }
  options.frozen[a.idx()] = 1;
  {
    const KindRules rules(mesh, options);
    KindRules::Direction d;
    ASSERT_EQ(rules.direction(e, kNoGroups, &d), Refusal::none);
    EXPECT_EQ(mesh.to_vertex_handle(d.halfedge), a);
    EXPECT_TRUE(d.keep_a);
    EXPECT_FALSE(d.keep_b);
  }
  options.frozen[b.idx()] = 1;
  {
    const KindRules rules(mesh, options);
    KindRules::Direction d;
    EXPECT_EQ(rules.direction(e, kNoGroups, &d), Refusal::frozen);
  }
}

TEST(KindRules, ASeamVertexOnlyGoesOntoASeamNeighbour) {
  const TriMesh mesh = test::grid(6);
  const TriMesh::EdgeHandle e = interior_edge(mesh);
  const VH a = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)),
           b = mesh.to_vertex_handle(mesh.halfedge_handle(e, 0));
  SimplifyOptions options;
  options.vertex_kind.assign(mesh.n_vertices(), static_cast<std::uint8_t>(VertexKind::manifold));
  options.vertex_kind[a.idx()] = static_cast<std::uint8_t>(VertexKind::seam);
  {
    const KindRules rules(mesh, options);
    EXPECT_TRUE(rules.active());
    EXPECT_EQ(rules.kind(a), VertexKind::seam);
    EXPECT_EQ(rules.refusal(mesh.halfedge_handle(e, 0), kNoGroups), Refusal::vertex_kind);  // a onto b: no
    KindRules::Direction d;
    ASSERT_EQ(rules.direction(e, kNoGroups, &d), Refusal::none);
    EXPECT_EQ(mesh.to_vertex_handle(d.halfedge), a);  // b onto the seam vertex, which stays
    EXPECT_TRUE(d.keep_a);
  }
  options.vertex_kind[b.idx()] = static_cast<std::uint8_t>(VertexKind::seam);
  const KindRules rules(mesh, options);
  EXPECT_EQ(rules.refusal(mesh.halfedge_handle(e, 0), kNoGroups), Refusal::none);  // along the seam
  EXPECT_NE(rules.merged_key(a), rules.merged_key(b));
}

TEST(KindRules, WrongSizedKindsAreAnOptionError) {
  const TriMesh mesh = test::grid(2);
  SimplifyOptions options;
  options.vertex_kind.assign(mesh.n_vertices() + 1, 0);
  EXPECT_THROW(KindRules(mesh, options), OptionError);
}

}  // namespace
}  // namespace meshsimp
