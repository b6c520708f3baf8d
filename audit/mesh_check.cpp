// SPDX-License-Identifier: Apache-2.0
#include "audit/mesh_check.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "distance/face_orientation.h"
#include "distance/surface_index.h"
#include "distance/triangle_intersect.h"
#include "mesh/bounding_box.h"
#include "mesh/union_find.h"

namespace meshsimp {

namespace {

// The soup's triangles, its points and their count, as every check reads them.
struct SoupView {
  const std::vector<std::array<int, 3>>& T;
  const std::vector<Vec3>& P;
  std::size_t nf, nv;
};

// Vertices: referenced and unreferenced; the box of the referenced ones.
BoundingBox count_vertices(const SoupView& s, CheckResult& r) {
  const auto& T = s.T;
  const auto& P = s.P;
  const std::size_t nv = s.nv;
  std::vector<char> used(nv, 0);
  for (const auto& t : T)
    for (int v : t) used[v] = 1;
  BoundingBox box;
  for (std::size_t i = 0; i < nv; ++i) {
    if (!used[i]) {
      ++r.unreferenced_vertices;
      continue;
    }
    ++r.vertices;
    box.add(P[i]);
  }
  return box;
}

// Edges: boundary, inconsistently oriented and non-manifold ones; boundary
// loops and face-connected components.
void check_edges(const SoupView& s, CheckResult& r) {
  const auto& T = s.T;
  const std::size_t nf = s.nf, nv = s.nv;
  // (lo, hi, triangle, forward), grouped.
  struct Use {
    int lo, hi;
    std::uint32_t face;
    bool forward;
    bool operator<(const Use& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
  };
  std::vector<Use> uses;
  uses.reserve(3 * nf);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = T[f][k], b = T[f][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(uses.begin(), uses.end());
  UnionFind faces(nf), boundary(nv);
  std::vector<char> on_boundary(nv, 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    ++r.edges;
    const std::size_t n = j - i;
    if (n == 1) {
      ++r.boundary_edges;
      boundary.join(uses[i].lo, uses[i].hi);
      on_boundary[uses[i].lo] = on_boundary[uses[i].hi] = 1;
    } else if (n == 2 && uses[i].forward == uses[i + 1].forward) {
      ++r.inconsistent_edges;
    } else if (n > 2) {
      ++r.nonmanifold_edges;
    }
    for (std::size_t k = i + 1; k < j; ++k) faces.join(uses[i].face, uses[k].face);
    i = j;
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (on_boundary[v] && boundary.find(static_cast<std::uint32_t>(v)) == v) ++r.boundary_loops;
  for (std::uint32_t f = 0; f < nf; ++f)
    if (faces.find(f) == f) ++r.components;
}

// Non-manifold vertices. Fans around each vertex: its triangles joined across edges through it.
void count_nonmanifold_vertices(const SoupView& s, CheckResult& r) {
  const auto& T = s.T;
  const std::size_t nf = s.nf, nv = s.nv;
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const auto& t : T)
    for (int v : t) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> incident(start[nv]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int v : T[f]) incident[fill[v]++] = f;
  std::vector<std::pair<int, std::uint32_t>> spokes;  // (other end, slot in the fan)
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t b = start[v], e = start[v + 1];
    if (e - b < 2) continue;
    spokes.clear();
    for (std::uint32_t s = b; s < e; ++s) {
      const auto& t = T[incident[s]];
      for (int k = 0; k < 3; ++k)
        if (t[k] == static_cast<int>(v)) {
          spokes.emplace_back(t[(k + 1) % 3], s - b);
          spokes.emplace_back(t[(k + 2) % 3], s - b);
        }
    }
    std::sort(spokes.begin(), spokes.end());
    UnionFind fan(e - b);
    for (std::size_t k = 1; k < spokes.size(); ++k)
      if (spokes[k].first == spokes[k - 1].first) fan.join(spokes[k].second, spokes[k - 1].second);
    std::size_t fans = 0;
    for (std::uint32_t s = 0; s < e - b; ++s)
      if (fan.find(s) == s) ++fans;
    if (fans > 1) ++r.nonmanifold_vertices;
  }
}

// Degenerate faces (degenerate_area_limit); returns the unit normals (0 for
// a zero-area face).
std::vector<Vec3> unit_normals(const SoupView& s, double diagonal, CheckResult& r) {
  const auto& T = s.T;
  const auto& P = s.P;
  const std::size_t nf = s.nf;
  const double degenerate_area = degenerate_area_limit(diagonal);
  std::vector<Vec3> normal(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Vec3 n = OpenMesh::cross(P[T[f][1]] - P[T[f][0]], P[T[f][2]] - P[T[f][0]]);
    const double len = n.norm();
    if (!(0.5 * len > degenerate_area)) ++r.degenerate_faces;
    normal[f] = len > 0 ? n / len : Vec3(0, 0, 0);
  }

  return normal;
}

// Faces whose normal opposes the reference surface at most of 4 sample points.
void count_flipped_faces(const SoupView& s, const std::vector<Vec3>& normal, const SurfaceIndex* reference,
                         const CheckOptions& options, CheckResult& r) {
  const auto& T = s.T;
  const auto& P = s.P;
  const std::size_t nf = s.nf;
  r.reference_checked = true;
  std::vector<char> flipped(nf, 0);
  tbb::parallel_for(std::size_t(0), nf, [&](std::size_t f) {
    if (OpenMesh::sqrnorm(normal[f]) == 0) return;
    flipped[f] = opposes_surface(*reference, P[T[f][0]], P[T[f][1]], P[T[f][2]]);
  });
  for (std::size_t f = 0; f < nf; ++f)
    if (flipped[f]) {
      ++r.flipped_faces;
      if (r.flipped_examples.size() < options.max_listed) r.flipped_examples.push_back(f);
    }
}

// Self-intersecting face pairs (not sharing an edge), by a uniform grid.
void find_self_intersections(const SoupView& s, const BoundingBox& box, const CheckOptions& options, CheckResult& r) {
  const auto& T = s.T;
  const auto& P = s.P;
  const std::size_t nf = s.nf;
  r.self_intersections_checked = true;
  // Uniform grid over the triangles' boxes, cells about the mean box size
  // (at most ~8 cells per triangle overall).
  std::vector<Vec3> bmin(nf), bmax(nf);
  double mean_extent = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    bmin[f] = bmax[f] = P[T[f][0]];
    for (int k = 1; k < 3; ++k) {
      bmin[f].minimize(P[T[f][k]]);
      bmax[f].maximize(P[T[f][k]]);
    }
    mean_extent += (bmax[f] - bmin[f]).max();
  }
  mean_extent /= static_cast<double>(nf);
  const Vec3 extent = box.hi - box.lo;
  double cell = std::max(mean_extent, extent.max() / 1024);
  const double volume_cells = [&] {
    double c = 1;
    for (int k = 0; k < 3; ++k) c *= std::max(1.0, extent[k] / cell);
    return c;
  }();
  if (volume_cells > 8.0 * static_cast<double>(nf)) cell *= std::cbrt(volume_cells / (8.0 * nf));
  if (!(cell > 0)) cell = 1;
  auto cell_of = [&](double x, int k) { return static_cast<std::int64_t>(std::floor((x - box.lo[k]) / cell)); };
  struct Key {
    std::int64_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>((k.x * 73856093) ^ (k.y * 19349663) ^ (k.z * 83492791));
    }
  };
  std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> grid;
  for (std::uint32_t f = 0; f < nf; ++f) {
    const std::int64_t x0 = cell_of(bmin[f][0], 0), x1 = cell_of(bmax[f][0], 0);
    const std::int64_t y0 = cell_of(bmin[f][1], 1), y1 = cell_of(bmax[f][1], 1);
    const std::int64_t z0 = cell_of(bmin[f][2], 2), z1 = cell_of(bmax[f][2], 2);
    for (std::int64_t x = x0; x <= x1; ++x)
      for (std::int64_t y = y0; y <= y1; ++y)
        for (std::int64_t z = z0; z <= z1; ++z) grid[Key{x, y, z}].push_back(f);
  }
  std::vector<const std::pair<const Key, std::vector<std::uint32_t>>*> cells;
  cells.reserve(grid.size());
  for (const auto& entry : grid)
    if (entry.second.size() > 1) cells.push_back(&entry);
  std::sort(cells.begin(), cells.end(), [](const auto* a, const auto* b) {
    return std::tie(a->first.x, a->first.y, a->first.z) < std::tie(b->first.x, b->first.y, b->first.z);
  });
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> found(cells.size());
  tbb::parallel_for(std::size_t(0), cells.size(), [&](std::size_t c) {
    const Key& key = cells[c]->first;
    const auto& list = cells[c]->second;
    for (std::size_t i = 0; i < list.size(); ++i)
      for (std::size_t j = i + 1; j < list.size(); ++j) {
        const std::uint32_t f = std::min(list[i], list[j]), g = std::max(list[i], list[j]);
        bool overlap = true;
        Vec3 meet;
        for (int k = 0; k < 3; ++k) {
          if (bmin[f][k] > bmax[g][k] || bmin[g][k] > bmax[f][k]) overlap = false;
          meet[k] = std::max(bmin[f][k], bmin[g][k]);
        }
        if (!overlap) continue;
        // Test each pair once: in the cell holding the low corner of the boxes' overlap.
        if (cell_of(meet[0], 0) != key.x || cell_of(meet[1], 1) != key.y || cell_of(meet[2], 2) != key.z) continue;
        int shared[3] = {-1, -1, -1};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (T[f][a] == T[g][b]) shared[a] = b;
        const Vec3 ta[3] = {P[T[f][0]], P[T[f][1]], P[T[f][2]]};
        const Vec3 tb[3] = {P[T[g][0]], P[T[g][1]], P[T[g][2]]};
        if (triangles_intersect(ta, tb, shared)) found[c].emplace_back(f, g);
      }
  });
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& list : found) pairs.insert(pairs.end(), list.begin(), list.end());
  std::sort(pairs.begin(), pairs.end());
  r.self_intersecting_pairs = pairs.size();
  std::vector<char> hit(nf, 0);
  for (const auto& [f, g] : pairs) {
    hit[f] = hit[g] = 1;
    if (r.intersection_examples.size() < options.max_listed) r.intersection_examples.emplace_back(f, g);
  }
  r.self_intersecting_faces = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), 1));
}

}  // namespace

CheckResult check_mesh(const TriangleSoup& soup, const SurfaceIndex* reference, const CheckOptions& options) {
  CheckResult r;
  const SoupView s{soup.triangles, soup.points, soup.triangles.size(), soup.points.size()};
  r.faces = s.nf;
  const BoundingBox box = count_vertices(s, r);
  check_edges(s, r);
  count_nonmanifold_vertices(s, r);
  const std::vector<Vec3> normal = unit_normals(s, box.diagonal(), r);
  if (reference) count_flipped_faces(s, normal, reference, options, r);
  if (options.self_intersections && s.nf > 1) find_self_intersections(s, box, options, r);
  return r;
}

}  // namespace meshsimp
