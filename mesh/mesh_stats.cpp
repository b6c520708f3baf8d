// SPDX-License-Identifier: Apache-2.0
#include "mesh/mesh_stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "mesh/bounding_box.h"

namespace meshsimp {

namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

// Deleted elements (status deleted, before garbage collection) are skipped
// everywhere: OpenMesh's element ranges skip them.
MeshStats compute_stats(const TriMesh& mesh) {
  MeshStats s;
  for (const auto vh : mesh.vertices()) {
    ++s.vertices;
    if (mesh.is_isolated(vh)) ++s.isolated_vertices;
  }
  const BoundingBox box = bounding_box(mesh);
  if (!box.empty) s.bbox_min = box.lo, s.bbox_max = box.hi;
  s.bbox_diagonal = box.diagonal();

  for (const auto eh : mesh.edges()) {
    ++s.edges;
    if (mesh.is_boundary(eh)) ++s.boundary_edges;
  }

  // Boundary loops: cycles of boundary halfedges (those without a face),
  // where the successor of boundary halfedge h (u -> v) is the outgoing
  // boundary halfedge of v that closes the same face fan as h: found by
  // rotating from opposite(h) through the faces around v. For a manifold
  // boundary vertex this is next_halfedge(h); at a non-manifold vertex
  // OpenMesh's next_halfedge links the fans in arbitrary order, which would
  // merge the two loops of a bowtie into one figure-eight, so we do not use it.
  // Non-manifold vertices: OpenMesh cannot hold non-manifold edges (the reader
  // gives such faces their own vertex copies), so the one non-manifold
  // configuration left is a vertex whose faces form more than one fan (two
  // cones touching at their tips, a "bowtie"). Each open fan contributes one
  // outgoing boundary halfedge, so we count the vertices with more than one
  // outgoing boundary halfedge. (A vertex whose several fans are all closed
  // cannot be represented by OpenMesh's halfedge structure at all.)
  auto successor = [&mesh](TriMesh::HalfedgeHandle h) {
    TriMesh::HalfedgeHandle g = mesh.opposite_halfedge_handle(h);  // leaves to_vertex(h), has a face
    for (std::size_t guard = 0; guard < mesh.n_halfedges(); ++guard) {
      g = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(g));
      if (mesh.is_boundary(g)) return g;
    }
    return mesh.next_halfedge_handle(h);  // corrupt connectivity: fall back
  };
  std::vector<char> visited(mesh.n_halfedges(), 0);
  std::vector<int> outgoing_boundary(mesh.n_vertices(), 0);
  for (const auto heh : mesh.halfedges()) {
    if (!mesh.is_boundary(heh)) continue;
    ++outgoing_boundary[mesh.from_vertex_handle(heh).idx()];
    if (visited[heh.idx()]) continue;
    ++s.boundary_loops;
    TriMesh::HalfedgeHandle h = heh;
    // A valid mesh always closes the loop; the bound only guards corrupt input.
    for (std::size_t steps = 0; !visited[h.idx()] && steps < mesh.n_halfedges(); ++steps) {
      visited[h.idx()] = 1;
      h = successor(h);
    }
  }
  for (int count : outgoing_boundary)
    if (count > 1) ++s.nonmanifold_vertices;

  // Components: union-find over faces, joined across every edge with faces on
  // both sides (vertex-only contact does not connect). Isolated vertices are
  // not components.
  std::vector<int> parent(mesh.n_faces());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto eh : mesh.edges()) {
    const auto f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0));
    const auto f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1));
    if (!f0.is_valid() || !f1.is_valid()) continue;
    const int a = find_root(parent, f0.idx()), b = find_root(parent, f1.idx());
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }

  const double degenerate_area = degenerate_area_limit(s.bbox_diagonal);
  for (const auto fh : mesh.faces()) {
    ++s.faces;
    if (find_root(parent, fh.idx()) == fh.idx()) ++s.components;
    auto h = mesh.halfedge_handle(fh);
    const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
    s.area += area;
    if (!(area > degenerate_area)) ++s.degenerate_faces;
  }
  return s;
}

}  // namespace meshsimp
