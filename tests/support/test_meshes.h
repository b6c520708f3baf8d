// SPDX-License-Identifier: Apache-2.0
// Hand-built meshes and mesh checks shared by the tests. Everything here is exact (integer or simple rational
// coordinates where possible) so the tests can pin behaviour bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {
namespace test {

using VH = TriMesh::VertexHandle;

// A test data file (tests/data/...), read with OpenMesh directly so these tests
// do not depend on meshsimp::read_mesh.
inline TriMesh load(const std::string& name) {
  TriMesh mesh;
  const std::string path = std::string(MESHSIMP_TEST_DATA) + "/" + name;
  if (!OpenMesh::IO::read_mesh(mesh, path)) ADD_FAILURE() << "cannot read " << path;
  return mesh;
}

// An n x n grid of quads in the plane z = z, spanning [0, size]^2, each quad
// split along its (i, j)-(i+1, j+1) diagonal. (n+1)^2 vertices, 2 n^2 faces,
// normals +z. Cells (i, j) with skip(i, j) true are left out (holes).
template <class Skip>
TriMesh grid(int n, double size, double z, Skip skip) {
  TriMesh mesh;
  std::vector<VH> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Vec3(size * i / n, size * j / n, z)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (skip(i, j)) continue;
      const VH a = v[j * (n + 1) + i], b = v[j * (n + 1) + i + 1], c = v[(j + 1) * (n + 1) + i + 1],
               d = v[(j + 1) * (n + 1) + i];
      mesh.add_face(a, b, c);
      mesh.add_face(a, c, d);
    }
  // Drop vertices no face uses (inside a hole).
  for (VH vh : mesh.vertices())
    if (mesh.is_isolated(vh)) mesh.delete_vertex(vh, false);
  mesh.garbage_collection();
  return mesh;
}
inline TriMesh grid(int n, double size = 1.0, double z = 0.0) {
  return grid(n, size, z, [](int, int) { return false; });
}

// The n x n grid with the cells [lo, hi)^2 removed: one square hole.
inline TriMesh grid_with_hole(int n, int lo, int hi, double size = 1.0) {
  return grid(n, size, 0.0, [=](int i, int j) { return i >= lo && i < hi && j >= lo && j < hi; });
}

// Regular tetrahedron, outward normals.
inline TriMesh tetrahedron() {
  TriMesh mesh;
  const VH a = mesh.add_vertex(Vec3(1, 1, 1)), b = mesh.add_vertex(Vec3(1, -1, -1)),
           c = mesh.add_vertex(Vec3(-1, 1, -1)), d = mesh.add_vertex(Vec3(-1, -1, 1));
  mesh.add_face(a, b, c);
  mesh.add_face(a, c, d);
  mesh.add_face(a, d, b);
  mesh.add_face(b, d, c);
  return mesh;
}

// The tetrahedron on corners p[0..3] with faces kTetrahedronFaces: outward
// normals for the unit corner tetrahedron (the default corners).
constexpr int kTetrahedronFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
inline std::array<Vec3, 4> unit_corners() { return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}; }
inline TriMesh corner_tetrahedron(const std::array<Vec3, 4>& p = unit_corners()) {
  TriMesh mesh;
  VH v[4];
  for (int k = 0; k < 4; ++k) v[k] = mesh.add_vertex(p[k]);
  for (const auto& f : kTetrahedronFaces) mesh.add_face(v[f[0]], v[f[1]], v[f[2]]);
  return mesh;
}

// Axis-aligned closed cube [0, size]^3, each face an n x n grid (outward
// normals), 6 n^2 + 2 vertices.
inline TriMesh cube(int n, double size = 1.0) {
  TriMesh mesh;
  std::map<std::array<int, 3>, VH> index;
  auto vertex = [&](std::array<int, 3> c) {
    auto it = index.find(c);
    if (it != index.end()) return it->second;
    const VH v = mesh.add_vertex(Vec3(size * c[0] / n, size * c[1] / n, size * c[2] / n));
    index.emplace(c, v);
    return v;
  };
  // For each axis and side: the two in-face axes (u, w) ordered so u x w points outward.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      int u = (axis + 1) % 3, w = (axis + 2) % 3;
      if (side == 0) std::swap(u, w);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto corner = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * n;
            c[u] = i + di;
            c[w] = j + dj;
            return vertex(c);
          };
          const VH a = corner(0, 0), b = corner(1, 0), c = corner(1, 1), d = corner(0, 1);
          mesh.add_face(a, b, c);
          mesh.add_face(a, c, d);
        }
    }
  return mesh;
}

// Icosphere: an icosahedron subdivided 1:4 `levels` times, vertices projected
// onto the sphere. 10 * 4^levels + 2 vertices, outward normals.
inline TriMesh icosphere(int levels, double radius = 1.0, Vec3 center = Vec3(0, 0, 0)) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p{{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                      {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& x : p) x.normalize();
  std::vector<std::array<int, 3>> f{{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      Vec3 m = p[a] + p[b];
      m.normalize();
      p.push_back(m);
      return mid[key] = static_cast<int>(p.size() - 1);
    };
    std::vector<std::array<int, 3>> g;
    for (auto& [a, b, c] : f) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  TriMesh mesh;
  std::vector<VH> v;
  for (const Vec3& x : p) v.push_back(mesh.add_vertex(center + radius * x));
  for (auto& [a, b, c] : f) mesh.add_face(v[a], v[b], v[c]);
  return mesh;
}

// Appends `other` to `mesh` as a separate island.
inline void append(TriMesh& mesh, const TriMesh& other) {
  std::vector<VH> map(other.n_vertices());
  for (VH v : other.vertices()) map[v.idx()] = mesh.add_vertex(other.point(v));
  for (auto f : other.faces()) {
    std::vector<VH> c;
    for (VH v : other.fv_range(f)) c.push_back(map[v.idx()]);
    mesh.add_face(c);
  }
}

// Two disjoint islands: a grid and, above it, an icosphere.
inline TriMesh two_islands() {
  TriMesh mesh = grid(6);
  append(mesh, icosphere(1, 0.25, Vec3(0.5, 0.5, 1.0)));
  return mesh;
}

// --- checks ---------------------------------------------------------------

inline std::vector<Vec3> positions(const TriMesh& mesh) {
  std::vector<Vec3> p;
  for (VH v : mesh.vertices()) p.push_back(mesh.point(v));
  return p;
}

inline std::vector<std::array<int, 3>> face_indices(const TriMesh& mesh) {
  std::vector<std::array<int, 3>> f;
  for (auto fh : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (VH v : mesh.fv_range(fh)) c[k++] = v.idx();
    f.push_back(c);
  }
  return f;
}

inline double bbox_diagonal(const TriMesh& mesh) {
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (VH v : mesh.vertices()) lo.minimize(mesh.point(v)), hi.maximize(mesh.point(v));
  return (hi - lo).norm();
}

// Connected components (by faces) as lists of vertex indices.
inline std::vector<std::vector<int>> components(const TriMesh& mesh) {
  std::vector<int> label(mesh.n_vertices(), -1);
  std::vector<std::vector<int>> result;
  for (VH seed : mesh.vertices()) {
    if (label[seed.idx()] >= 0 || mesh.is_isolated(seed)) continue;
    const int id = static_cast<int>(result.size());
    result.emplace_back();
    std::vector<VH> stack{seed};
    label[seed.idx()] = id;
    while (!stack.empty()) {
      const VH v = stack.back();
      stack.pop_back();
      result[id].push_back(v.idx());
      for (VH w : mesh.vv_range(v))
        if (label[w.idx()] < 0) label[w.idx()] = id, stack.push_back(w);
    }
  }
  return result;
}

// Number of boundary loops.
inline int boundary_loops(const TriMesh& mesh) {
  std::set<int> seen;
  int loops = 0;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen.count(h.idx())) continue;
    ++loops;
    auto g = h;
    do {
      seen.insert(g.idx());
      g = mesh.next_halfedge_handle(g);
    } while (g != h);
  }
  return loops;
}

// Number of pairs of faces with the same corner set (back-to-back "pillows").
inline int duplicate_faces(const TriMesh& mesh) {
  std::set<std::array<int, 3>> seen;
  int duplicates = 0;
  for (auto f : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (VH v : mesh.fv_range(f)) c[k++] = v.idx();
    std::sort(c.begin(), c.end());
    duplicates += !seen.insert(c).second;
  }
  return duplicates;
}

inline Vec3 original_normal_at(const SurfaceIndex& original, const Vec3& p) {
  const auto& ov = original.vertices();
  const auto& t = original.triangles()[original.closest(p).triangle];
  return OpenMesh::cross(ov[t[1]] - ov[t[0]], ov[t[2]] - ov[t[0]]);
}

// Manifold, no degenerate face, no isolated vertex, no more back-to-back face
// pairs than `allowed_duplicates` (beethoven.ply has 2 such pillows in its
// input), and no flipped face. A face is flipped when its normal disagrees
// (dot <= 0) with the original's face nearest to its centroid AND with the
// nearest original faces of at least 5 of 6 further points inside it (corners
// and edge midpoints pulled 10% toward the centroid): on coarse outputs a big
// face's centroid may project onto another fold of the surface, and those
// faces agree almost everywhere else. Returns the number of flipped faces
// (also reported as a failure).
inline int expect_valid_surface(const TriMesh& mesh, const SurfaceIndex& original, const std::string& what,
                                int allowed_duplicates = 0) {
  for (VH v : mesh.vertices()) {
    EXPECT_TRUE(mesh.is_manifold(v)) << what << ": non-manifold vertex " << v.idx();
    EXPECT_FALSE(mesh.is_isolated(v)) << what << ": isolated vertex " << v.idx();
  }
  for (auto e : mesh.edges()) {
    // Each edge has 1 or 2 faces: not both halfedges on the boundary.
    EXPECT_FALSE(mesh.is_boundary(mesh.halfedge_handle(e, 0)) && mesh.is_boundary(mesh.halfedge_handle(e, 1)))
        << what << ": edge " << e.idx() << " has no face";
  }
  EXPECT_LE(duplicate_faces(mesh), allowed_duplicates) << what << ": back-to-back face pairs";
  std::map<std::array<int, 3>, int> corner_set_count;
  for (auto f : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (VH v : mesh.fv_range(f)) c[k++] = v.idx();
    std::sort(c.begin(), c.end());
    ++corner_set_count[c];
  }
  int flipped = 0;
  for (auto f : mesh.faces()) {
    std::array<Vec3, 3> x;
    std::array<int, 3> id{};
    int k = 0;
    for (VH v : mesh.fv_range(f)) id[k] = v.idx(), x[k++] = mesh.point(v);
    EXPECT_TRUE(id[0] != id[1] && id[1] != id[2] && id[0] != id[2]) << what << ": repeated corner in face " << f.idx();
    const Vec3 n = OpenMesh::cross(x[1] - x[0], x[2] - x[0]);
    const double edges2 = (x[1] - x[0]).sqrnorm() + (x[2] - x[1]).sqrnorm() + (x[0] - x[2]).sqrnorm();
    EXPECT_GT(n.norm(), 1e-9 * edges2) << what << ": degenerate face " << f.idx();
    std::array<int, 3> sorted = id;
    std::sort(sorted.begin(), sorted.end());
    if (corner_set_count[sorted] > 1) continue;  // one face of a pillow always disagrees: counted above
    const Vec3 centroid = (x[0] + x[1] + x[2]) / 3.0;
    if (OpenMesh::dot(n, original_normal_at(original, centroid)) > 0) continue;
    int disagree = 0;
    for (const Vec3& p : {x[0], x[1], x[2], (x[0] + x[1]) / 2, (x[1] + x[2]) / 2, (x[2] + x[0]) / 2})
      disagree += !(OpenMesh::dot(n, original_normal_at(original, 0.9 * p + 0.1 * centroid)) > 0);
    if (disagree >= 5) {
      ++flipped;
      ADD_FAILURE() << what << ": face " << f.idx() << " (" << x[0] << "; " << x[1] << "; " << x[2]
                    << ") is flipped against the original (" << disagree << "/6 samples disagree)";
    }
  }
  return flipped;
}

}  // namespace test
}  // namespace meshsimp
