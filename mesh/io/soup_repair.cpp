// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/soup_repair.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <tuple>
#include <unordered_set>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "mesh/openmesh_log.h"
#include "mesh/soup_mesh.h"

namespace meshsimp::io {

std::size_t orient_consistently(std::vector<std::array<int, 3>>& triangles) {
  struct Use {
    int lo, hi;
    std::uint32_t face;
    bool forward;  // the face walks the edge lo -> hi
    bool operator<(const Use& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
  };
  std::vector<Use> uses;
  uses.reserve(3 * triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(uses.begin(), uses.end());
  // Neighbour across each two-face edge, and whether the two agree.
  std::vector<std::array<std::pair<std::uint32_t, bool>, 3>> neighbour(
      triangles.size(), {std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}});
  std::vector<std::uint8_t> slots(triangles.size(), 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 2) {
      const Use &u = uses[i], &w = uses[i + 1];
      const bool consistent = u.forward != w.forward;
      if (slots[u.face] < 3) neighbour[u.face][slots[u.face]++] = {w.face, consistent};
      if (slots[w.face] < 3) neighbour[w.face][slots[w.face]++] = {u.face, consistent};
    }
    i = j;
  }
  std::vector<std::int8_t> flip(triangles.size(), -1);  // -1 unvisited, 0 keep, 1 flip
  std::size_t flipped = 0;
  std::vector<std::uint32_t> patch;
  for (std::uint32_t seed = 0; seed < triangles.size(); ++seed) {
    if (flip[seed] >= 0) continue;
    patch.clear();
    patch.push_back(seed);
    flip[seed] = 0;
    std::size_t flips = 0;
    for (std::size_t head = 0; head < patch.size(); ++head) {
      const std::uint32_t f = patch[head];
      for (int k = 0; k < slots[f]; ++k) {
        const auto [g, consistent] = neighbour[f][k];
        if (flip[g] >= 0) continue;
        flip[g] = static_cast<std::int8_t>(consistent ? flip[f] : 1 - flip[f]);
        flips += flip[g];
        patch.push_back(g);
      }
    }
    const bool invert = 2 * flips > patch.size();
    for (std::uint32_t f : patch) {
      if (invert) flip[f] = static_cast<std::int8_t>(1 - flip[f]);
      if (flip[f]) {
        std::swap(triangles[f][1], triangles[f][2]);
        ++flipped;
      }
    }
  }
  return flipped;
}

namespace {

struct TriangleKey {
  int a, b, c;  // sorted
  bool operator==(const TriangleKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct TriangleKeyHash {
  std::size_t operator()(const TriangleKey& k) const {
    std::uint64_t h = static_cast<std::uint32_t>(k.a);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.b);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.c);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

}  // namespace

std::vector<std::array<int, 3>> soup_triangles(const std::string& path, const SoupImporter& soup, ReadReport* report) {
  const std::size_t nv = soup.points.size();
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3& p = soup.points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
  }
  check_coordinate_range(path, soup.points);
  // Fan-triangulate, drop triangles with a repeated corner and exact
  // duplicates (same corner set, either orientation).
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(soup.starts.size());
  std::unordered_set<TriangleKey, TriangleKeyHash> seen;
  seen.reserve(soup.starts.size() * 2);
  for (std::size_t f = 0; f < soup.starts.size(); ++f) {
    const std::size_t b = soup.starts[f];
    const std::size_t e = f + 1 < soup.starts.size() ? soup.starts[f + 1] : soup.corners.size();
    for (std::size_t k = b; k < e; ++k) {
      const int v = soup.corners[k];
      if (v < 0)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) has a negative vertex index " +
                         std::to_string(v));
      if (static_cast<std::size_t>(v) >= nv)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) refers to vertex " +
                         std::to_string(v) + " but the file has only " + std::to_string(nv) + " vertices");
    }
    const std::size_t n = e - b;
    if (n < 3) {
      ++report->degenerate_faces_dropped;
      continue;
    }
    if (n > 3) ++report->polygons_triangulated;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      std::array<int, 3> t{soup.corners[b], soup.corners[b + k], soup.corners[b + k + 1]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        ++report->degenerate_faces_dropped;
        continue;
      }
      std::array<int, 3> s = t;
      std::sort(s.begin(), s.end());
      if (!seen.insert(TriangleKey{s[0], s[1], s[2]}).second) {
        ++report->duplicate_faces_dropped;
        continue;
      }
      triangles.push_back(t);
    }
  }
  if (triangles.empty()) {
    if (soup.starts.empty())
      throw InputError(path + ": not a mesh file (no faces read; " + std::to_string(nv) + " vertices)");
    throw InputError(path + ": no usable faces (all " + std::to_string(soup.starts.size()) + " faces are degenerate)");
  }
  return triangles;
}

TriMesh build_mesh(const std::string& path, const SoupImporter& soup, ReadReport* report,
                   std::vector<std::uint32_t>* source) {
  const std::size_t nv = soup.points.size();
  std::vector<std::array<int, 3>> triangles = soup_triangles(path, soup, report);
  report->faces_reoriented = orient_consistently(triangles);
  // Keep referenced vertices only, in file order.
  std::vector<int> remap(nv, -1);
  for (const auto& t : triangles)
    for (int v : t) remap[v] = 0;
  TriMesh mesh;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) ++kept;
  mesh.reserve(kept, kept * 3, triangles.size());
  std::vector<std::uint32_t> from;  // soup vertex of each mesh vertex
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) {
      remap[i] = mesh.add_vertex(soup.points[i]).idx();
      if (source) from.push_back(static_cast<std::uint32_t>(i));
    }
  report->unreferenced_vertices_removed = nv - kept;
  {
    BoundingBox box;
    for (std::size_t i = 0; i < nv; ++i)
      if (remap[i] >= 0) box.add(soup.points[i]);
    // The largest extent, not the norm: squaring 1e-300 underflows to 0.
    const double extent = (box.hi - box.lo).max();
    if (extent > 0 && extent < kMinExtent) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", extent);
      throw InputError(path + ": the mesh is too small: largest bounding-box extent " + buf +
                       "; meshsimp supports extents from 1e-18 (scale the mesh)");
    }
  }
  // Faces OpenMesh cannot link get copies of some corners (add_face_with_copies);
  // copies made for a failed attempt but not used in the end are dropped below.
  std::size_t spare_copies = 0;
  for (const auto& t : triangles) {
    const OpenMesh::VertexHandle v[3] = {OpenMesh::VertexHandle(remap[t[0]]), OpenMesh::VertexHandle(remap[t[1]]),
                                         OpenMesh::VertexHandle(remap[t[2]])};
    const FaceCopies added = add_face_with_copies(mesh, v);
    if (!added.split) continue;
    ++report->nonmanifold_faces_split;
    for (int k = 0; k < 3; ++k) {
      if (added.copies[k].is_valid() && !(added.used & (1 << k))) ++spare_copies;
      if (source && added.copies[k].is_valid() && static_cast<std::size_t>(added.copies[k].idx()) >= from.size()) {
        from.resize(added.copies[k].idx() + 1);
        from[added.copies[k].idx()] = from[v[k].idx()];
      }
    }
  }
  if (spare_copies == 0) {
    if (source) *source = std::move(from);
    return mesh;
  }
  // Rebuild without the unused copies; the same faces in the same order link
  // the same way.
  TriMesh compact;
  compact.reserve(mesh.n_vertices() - spare_copies, mesh.n_edges(), mesh.n_faces());
  std::vector<int> index(mesh.n_vertices(), -1);
  if (source) source->clear();
  for (const auto vh : mesh.vertices())
    if (!mesh.is_isolated(vh)) {
      index[vh.idx()] = compact.add_vertex(mesh.point(vh)).idx();
      if (source) source->push_back(from[vh.idx()]);
    }
  for (const auto fh : mesh.faces()) {
    OpenMesh::VertexHandle corners[3];
    int k = 0;
    for (const auto fv : mesh.fv_range(fh)) corners[k++] = OpenMesh::VertexHandle(index[fv.idx()]);
    add_face_quietly(compact, corners[0], corners[1], corners[2]);
  }
  return compact;
}

void refine_positions(SoupImporter* soup, const Precheck& check) {
  if (check.positions.empty() || check.positions.size() != soup->points.size()) return;
  for (std::size_t i = 0; i < check.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double ours = check.positions[i][c];
      const double theirs = soup->points[i][c];
      // OpenMesh parsed to float: ours, rounded to float, must be within one
      // float ulp of theirs (decimal->double->float may round differently
      // from decimal->float in the last bit).
      const float rounded = static_cast<float>(ours);
      if (rounded != static_cast<float>(theirs) &&
          std::nextafter(rounded, static_cast<float>(theirs)) != static_cast<float>(theirs))
        return;
    }
  for (std::size_t i = 0; i < check.positions.size(); ++i) soup->points[i] = check.positions[i];
}

}  // namespace meshsimp::io
