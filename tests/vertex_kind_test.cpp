// SPDX-License-Identifier: Apache-2.0
// The vertex-kind table (local_simplify/vertex_kind.h) on tiny hand-built
// meshes: a boundary strip collapses along its border, a non-manifold "book"
// of three pages on one spine and two octahedra sharing a vertex stay
// connected through the reader's twins, a seam only collapses along itself,
// a copy of a pinched vertex may leave it within its own piece.
#include "local_simplify/vertex_kind.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "audit/mesh_check.h"
#include "local_simplify/kind_rules.h"
#include "local_simplify/simplify.h"
#include "mesh/io/mesh_io.h"
#include "mesh/twin_vertices.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using Triangles = std::vector<std::array<int, 3>>;
using VH = TriMesh::VertexHandle;

void write_off(const std::string& path, const std::vector<Vec3>& points, const Triangles& triangles) {
  std::ofstream out(path);
  out.precision(17);
  out << "OFF\n" << points.size() << " " << triangles.size() << " 0\n";
  for (const Vec3& p : points) out << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& t : triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

// Components of a soup by shared vertex indices.
int soup_components(const TriangleSoup& soup) {
  std::vector<int> parent(soup.points.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::set<int> used;
  for (const auto& t : soup.triangles) {
    for (int v : t) used.insert(v);
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::set<int> roots;
  for (int v : used) roots.insert(find(v));
  return static_cast<int>(roots.size());
}

// Components of a soup by faces joined across an edge (as `meshsimp check`
// counts them): two pieces touching at a point are two.
int edge_components(const TriangleSoup& soup) {
  std::vector<int> parent(soup.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<std::pair<int, int>, int> first_face;
  for (int f = 0; f < static_cast<int>(soup.triangles.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto& t = soup.triangles[f];
      const auto [it, added] =
          first_face.emplace(std::pair{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}, f);
      if (!added) parent[find(f)] = find(it->second);
    }
  int n = 0;
  for (int f = 0; f < static_cast<int>(parent.size()); ++f) n += find(f) == f;
  return n;
}

// Edges with three or more faces.
int complex_edges(const TriangleSoup& soup) {
  std::map<std::pair<int, int>, int> faces;
  for (const auto& t : soup.triangles)
    for (int k = 0; k < 3; ++k) ++faces[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  int n = 0;
  for (const auto& [e, count] : faces) n += count > 2;
  return n;
}

struct FileRun {
  SimplifyResult result;
  TriangleSoup written;
};

// Through the file reader (weld, twins) and writer (twins merged), as the CLI does.
FileRun simplify_file(const std::vector<Vec3>& points, const Triangles& triangles, std::size_t target_vertices) {
  test::ScratchDir dir;
  write_off(dir.file("in.off"), points, triangles);
  TriMesh mesh = read_mesh(dir.file("in.off"));
  SimplifyOptions options;
  options.target_vertices = target_vertices;
  options.metric = Metric::qem;
  FileRun run;
  run.result = simplify(mesh, options);
  write_mesh(mesh, dir.file("out.off"));
  run.written = read_triangle_soup(dir.file("out.off"));
  return run;
}

TEST(VertexKind, TablePinsWhoMayCollapseOntoWhom) {
  using K = VertexKind;
  const K all[] = {K::manifold, K::border, K::seam, K::twin, K::locked};
  // Manifold onto anything, nothing from locked.
  for (K to : all) EXPECT_TRUE(can_collapse(K::manifold, to)) << vertex_kind_name(to);
  for (K to : all) EXPECT_FALSE(can_collapse(K::locked, to)) << vertex_kind_name(to);
  EXPECT_TRUE(can_collapse(K::border, K::border));
  EXPECT_TRUE(can_collapse(K::border, K::twin));
  EXPECT_FALSE(can_collapse(K::border, K::seam));
  EXPECT_TRUE(can_collapse(K::seam, K::seam));
  EXPECT_TRUE(can_collapse(K::seam, K::locked));
  EXPECT_FALSE(can_collapse(K::seam, K::manifold));
  EXPECT_FALSE(can_collapse(K::seam, K::border));
  EXPECT_TRUE(can_collapse(K::twin, K::twin));
  // A copy may leave its group onto a plain neighbour (kind_rules.h says where).
  EXPECT_TRUE(can_collapse(K::twin, K::manifold));
  EXPECT_TRUE(can_collapse(K::twin, K::border));
  EXPECT_FALSE(can_collapse(K::twin, K::seam));
  EXPECT_FALSE(can_collapse(K::twin, K::locked));
  EXPECT_TRUE(keeps_position(K::twin) && keeps_position(K::seam) && keeps_position(K::locked));
  EXPECT_FALSE(keeps_position(K::manifold) || keeps_position(K::border));
}

// A strip of 8 quads: every vertex is on the border, so every collapse runs
// along a boundary edge (an interior edge joins two border vertices: the
// link condition refuses it). The strip reaches its target as one loop.
TEST(VertexKind, BoundaryStripCollapsesAlongItsBorder) {
  TriMesh strip = test::grid(8, 1.0, 0.0, [](int, int j) { return j > 0; });  // one row of cells
  ASSERT_EQ(strip.n_vertices(), 18u);
  SimplifyOptions options;
  options.target_vertices = 6;
  std::vector<CollapseRecord> trace;
  options.audit = [&](const CollapseRecord& c) { trace.push_back(c); };
  TriMesh mesh = strip;
  const SimplifyResult r = simplify(mesh, options);
  EXPECT_EQ(r.stop, StopReason::target_vertices);
  EXPECT_EQ(mesh.n_vertices(), 6u);
  EXPECT_EQ(test::boundary_loops(mesh), 1);
  for (VH v : mesh.vertices()) EXPECT_TRUE(mesh.is_boundary(v));
  // Each collapse joined two vertices of one side of the strip (y = 0 or 1).
  for (const CollapseRecord& c : trace)
    EXPECT_EQ(strip.point(VH(c.removed))[1], strip.point(VH(c.kept))[1]) << c.removed << " -> " << c.kept;
}

// Three flat pages, each 2 x 3 cells, bound on a spine of 4 vertices along
// z: every spine edge has three faces. The reader keeps the third page's
// spine as twins of the first two's; the spine collapses as a whole and the
// written mesh is one piece whose spine keeps its three pages.
TEST(VertexKind, BookOfThreePagesStaysBoundOnItsSpine) {
  std::vector<Vec3> points;
  Triangles triangles;
  for (int z = 0; z <= 3; ++z) points.emplace_back(0, 0, z);  // spine 0..3
  for (int page = 0; page < 3; ++page) {
    const double a = 2 * M_PI * page / 3;
    const Vec3 d(std::cos(a), std::sin(a), 0);
    const int base = static_cast<int>(points.size());
    for (int r = 1; r <= 2; ++r)
      for (int z = 0; z <= 3; ++z) points.push_back(d * r + Vec3(0, 0, z));
    auto at = [&](int r, int z) { return r == 0 ? z : base + (r - 1) * 4 + z; };
    for (int r = 0; r < 2; ++r)
      for (int z = 0; z < 3; ++z) {
        triangles.push_back({at(r, z), at(r + 1, z), at(r + 1, z + 1)});
        triangles.push_back({at(r, z), at(r + 1, z + 1), at(r, z + 1)});
      }
  }
  ASSERT_EQ(points.size(), 28u);
  const FileRun run = simplify_file(points, triangles, 12);
  EXPECT_EQ(run.result.input_vertices, 28u);  // the twins count once
  EXPECT_EQ(run.result.stop, StopReason::target_vertices);
  EXPECT_EQ(run.result.vertices, 12u);
  EXPECT_EQ(run.written.points.size(), 12u);
  EXPECT_EQ(soup_components(run.written), 1);
  EXPECT_GE(complex_edges(run.written), 1);  // the spine still binds three pages
  int spine = 0;  // the spine collapsed along itself, as one with its twins
  for (const Vec3& p : run.written.points) spine += p[0] == 0 && p[1] == 0;
  EXPECT_LT(spine, 4);
  EXPECT_GE(spine, 2);
}

// A flat 5 x 5 grid with a fin of 1 x 2 cells standing on one of its
// interior edges: that edge is the fin's only tie (three faces). Collapsing
// it would leave the fin touching the grid at one point, two pieces in the
// written file (it did: 40 -> 20 vertices gave two edge-connected pieces).
// The spine's last edge is refused; the grid and the fin shrink around it.
TEST(VertexKind, FinOnOneEdgeStaysJoinedAlongAnEdge) {
  std::vector<Vec3> points;
  Triangles triangles;
  const int n = 5;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.emplace_back(i, j, 0);
  auto grid = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      triangles.push_back({grid(i, j), grid(i + 1, j), grid(i + 1, j + 1)});
      triangles.push_back({grid(i, j), grid(i + 1, j + 1), grid(i, j + 1)});
    }
  int fin[2][3];  // [x - 2][z]: the fin's corners, z = 0 on the grid's edge (2, 2) - (3, 2)
  for (int z = 0; z <= 2; ++z)
    for (int x = 2; x <= 3; ++x) {
      if (z == 0) {
        fin[x - 2][z] = grid(x, 2);
      } else {
        fin[x - 2][z] = static_cast<int>(points.size());
        points.emplace_back(x, 2, 0.8 * z);
      }
    }
  for (int z = 0; z < 2; ++z) {
    triangles.push_back({fin[0][z], fin[1][z], fin[1][z + 1]});
    triangles.push_back({fin[0][z], fin[1][z + 1], fin[0][z + 1]});
  }
  ASSERT_EQ(points.size(), 40u);
  TriangleSoup input;
  input.points = points;
  input.triangles = triangles;
  ASSERT_EQ(edge_components(input), 1);
  ASSERT_EQ(complex_edges(input), 1);
  const FileRun run = simplify_file(points, triangles, 20);
  EXPECT_EQ(edge_components(run.written), 1);
  EXPECT_EQ(complex_edges(run.written), 1);  // the tie is still there
  EXPECT_EQ(soup_components(run.written), 1);
  EXPECT_EQ(run.result.stop, StopReason::target_vertices);
  EXPECT_EQ(run.written.points.size(), 20u);
}

// Two octahedra sharing one corner: the reader copies it (a vertex with two
// closed fans), the copies never move and are written as one vertex, so the
// pair stays one piece while each octahedron loses a vertex (a bipyramid:
// below it the link condition's valence rule stops a closed solid).
TEST(VertexKind, BowtieVertexKeepsTheTwoSolidsJoined) {
  std::vector<Vec3> points = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  Triangles triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  // The second octahedron, centred at (2, 0, 0): its corner (-1, 0, 0) is the first's (1, 0, 0).
  const int base = 6;
  for (int i = 0; i < 6; ++i) points.push_back(points[i] + Vec3(2, 0, 0));
  for (int f = 0; f < 8; ++f) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) t[k] = triangles[f][k] == 1 ? 0 : base + triangles[f][k];
    triangles.push_back(t);
  }
  points[base + 1] = Vec3(1e3, 1e3, 1e3);  // the second's own copy of the shared corner is not used
  const FileRun run = simplify_file(points, triangles, 9);
  EXPECT_EQ(run.result.input_vertices, 11u);
  EXPECT_EQ(run.result.stop, StopReason::target_vertices);
  EXPECT_EQ(run.written.points.size(), 9u);
  EXPECT_EQ(run.written.triangles.size(), 12u);  // two bipyramids
  EXPECT_EQ(soup_components(run.written), 1);
  bool shared_corner = false;
  for (const Vec3& p : run.written.points) shared_corner |= p == Vec3(1, 0, 0);
  EXPECT_TRUE(shared_corner);
}

// A ring of 7 cells (3 x 3 without its centre and one corner), each cut
// into 2 x 2 squares: the cells beside the missing corner touch at one
// lattice point only, which the reader copies (two fans of one piece). A copy
// may leave that vertex onto a plain neighbour of its own fan: the piece
// still meets the vertex through the other copy, and no written edge is
// shared. (Where the copies lie in pieces of their own, they stay:
// BowtieVertexKeepsTheTwoSolidsJoined.)
TEST(VertexKind, APinchedCopyMayLeaveItsVertexWithinItsPiece) {
  constexpr int k = 2;
  std::vector<Vec3> points;
  Triangles triangles;
  std::map<std::pair<int, int>, int> index;
  auto at = [&](int x, int y) {
    const auto [it, added] = index.emplace(std::pair{x, y}, static_cast<int>(points.size()));
    if (added) points.emplace_back(x, y, 0);
    return it->second;
  };
  for (const auto& [ci, cj] : std::vector<std::pair<int, int>>{{1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}})
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        const int x = ci * k + a, y = cj * k + b;
        triangles.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
        triangles.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
      }
  test::ScratchDir dir;
  write_off(dir.file("pinch.off"), points, triangles);
  const TriMesh mesh = read_mesh(dir.file("pinch.off"));
  const SimplifyOptions options;
  const KindRules rules(mesh, options);
  const auto no_groups = [](TriMesh::HalfedgeHandle) { return true; };
  std::vector<VH> copies;
  for (VH v : mesh.vertices())
    if (rules.kind(v) == VertexKind::twin) copies.push_back(v);
  ASSERT_EQ(copies.size(), 2u);
  EXPECT_EQ(mesh.point(copies[0]), Vec3(k, k, 0));
  int may_leave = 0;
  for (VH c : copies)
    for (TriMesh::HalfedgeHandle h : mesh.voh_range(c))
      may_leave += rules.kind(mesh.to_vertex_handle(h)) != VertexKind::twin && rules.refusal(h, no_groups) == Refusal::none;
  EXPECT_GT(may_leave, 0);
}

// bun_zipper_res4 (70 non-manifold edges in the file): with every copy pinned
// it stopped at 56 vertices for 45 (no valid collapse left). Copies leaving
// their vertex let it reach the target, with no more non-manifold edges or
// edge-connected pieces than the input and no inconsistent edge.
TEST(VertexKind, NonManifoldScanReachesItsTargetWithoutNewDefects) {
  const std::string input = std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply";
  test::ScratchDir dir;
  TriMesh mesh = read_mesh(input);
  SimplifyOptions options;
  options.target_vertices = 45;
  options.metric = Metric::qem;
  const SimplifyResult r = simplify(mesh, options);
  EXPECT_EQ(r.stop, StopReason::target_vertices);
  EXPECT_EQ(r.vertices, 45u);
  write_mesh(mesh, dir.file("out.ply"));
  const CheckResult before = check_mesh(read_triangle_soup(input)), after = check_mesh(read_triangle_soup(dir.file("out.ply")));
  EXPECT_EQ(after.vertices, 45u);
  EXPECT_GT(before.nonmanifold_edges, 0u);
  EXPECT_LE(after.nonmanifold_edges, before.nonmanifold_edges);
  EXPECT_LE(after.components, before.components);
  EXPECT_EQ(after.inconsistent_edges, 0u);
  EXPECT_EQ(after.degenerate_faces, 0u);
}

// A seam across a grid (the caller's vertex_kind): a seam vertex is only
// ever removed onto another seam vertex.
TEST(VertexKind, SeamVertexCollapsesOnlyAlongTheSeam) {
  TriMesh mesh = test::grid(8);
  std::vector<std::uint8_t> kinds(mesh.n_vertices(), static_cast<std::uint8_t>(VertexKind::manifold));
  std::vector<bool> seam(mesh.n_vertices(), false);
  for (VH v : mesh.vertices())
    if (std::abs(mesh.point(v)[0] - 0.5) < 1e-12)
      kinds[v.idx()] = static_cast<std::uint8_t>(VertexKind::seam), seam[v.idx()] = true;
  SimplifyOptions options;
  options.target_vertices = 20;
  options.vertex_kind = kinds;
  std::vector<CollapseRecord> trace;
  options.audit = [&](const CollapseRecord& c) { trace.push_back(c); };
  const SimplifyResult r = simplify(mesh, options);
  EXPECT_EQ(r.stop, StopReason::target_vertices);
  int seam_collapses = 0;
  for (const CollapseRecord& c : trace) {
    if (!seam[c.removed]) continue;
    ++seam_collapses;
    EXPECT_TRUE(seam[c.kept]) << c.removed << " -> " << c.kept;
  }
  EXPECT_GT(seam_collapses, 0);
}

}  // namespace
}  // namespace meshsimp
