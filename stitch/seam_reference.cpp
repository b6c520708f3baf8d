// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_reference.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_map>

namespace meshsimp {

namespace {

// Edge-ring distance of every vertex of a triangle soup from the seed
// vertices, up to `max_rings` (INT_MAX beyond).
std::vector<int> rings_from(std::size_t vertices, const std::vector<std::uint32_t>& triangles,
                            const std::vector<std::uint8_t>& seed, int max_rings) {
  std::vector<std::uint32_t> start(vertices + 1, 0), faces(triangles.size());
  for (std::uint32_t v : triangles) ++start[v + 1];
  for (std::size_t i = 0; i < vertices; ++i) start[i + 1] += start[i];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < triangles.size(); ++c) faces[fill[triangles[c]]++] = static_cast<std::uint32_t>(c / 3);
  std::vector<int> ring(vertices, INT_MAX);
  std::vector<std::uint32_t> frontier, next;
  for (std::uint32_t v = 0; v < vertices; ++v)
    if (seed[v]) ring[v] = 0, frontier.push_back(v);
  for (int k = 1; k <= max_rings && !frontier.empty(); ++k) {
    next.clear();
    for (std::uint32_t v : frontier)
      for (std::uint32_t i = start[v]; i < start[v + 1]; ++i)
        for (int c = 0; c < 3; ++c) {
          const std::uint32_t w = triangles[3 * faces[i] + c];
          if (ring[w] == INT_MAX) ring[w] = k, next.push_back(w);
        }
    frontier.swap(next);
  }
  return ring;
}

}  // namespace

int seam_band_rings(std::size_t regions, const std::function<RegionData(std::size_t)>& load, int wanted_rings,
                    std::size_t max_faces) {
  if (wanted_rings <= 0) return 0;
  // faces[k] = original faces whose nearest corner is k rings from a border.
  std::vector<std::size_t> faces(wanted_rings, 0);
  for (std::size_t r = 0; r < regions; ++r) {
    const RegionData region = load(r);
    std::vector<std::uint8_t> seed(region.vertex_count());
    for (std::size_t i = 0; i < seed.size(); ++i) seed[i] = region.roles[i] == kBoundary;
    const std::vector<int> ring = rings_from(region.vertex_count(), region.triangles, seed, wanted_rings);
    for (std::size_t f = 0; f < region.triangles.size(); f += 3) {
      const int k = std::min({ring[region.triangles[f]], ring[region.triangles[f + 1]], ring[region.triangles[f + 2]]});
      if (k < wanted_rings) ++faces[k];
    }
  }
  std::size_t sum = 0;
  for (int k = 0; k < wanted_rings; ++k)
    if ((sum += faces[k]) > max_faces) return k;
  return wanted_rings;
}

SeamReference seam_band(std::size_t regions, const std::function<RegionData(std::size_t)>& load, int original_rings) {
  SeamReference ref;
  std::unordered_map<std::uint64_t, std::uint32_t> index;  // global id -> reference vertex
  for (std::size_t r = 0; r < regions && original_rings > 0; ++r) {
    const RegionData region = load(r);
    std::vector<std::uint8_t> seed(region.vertex_count());
    for (std::size_t i = 0; i < seed.size(); ++i) seed[i] = region.roles[i] == kBoundary;
    const std::vector<int> ring = rings_from(region.vertex_count(), region.triangles, seed, original_rings);
    for (std::size_t f = 0; f < region.triangles.size(); f += 3) {
      const std::uint32_t* t = &region.triangles[f];
      if (std::min({ring[t[0]], ring[t[1]], ring[t[2]]}) >= original_rings) continue;
      std::array<std::uint32_t, 3> tri{};
      for (int c = 0; c < 3; ++c) {
        const auto [it, added] = index.emplace(region.ids[t[c]], static_cast<std::uint32_t>(ref.vertices.size()));
        if (added) {
          const double* p = &region.positions[3 * t[c]];
          ref.vertices.emplace_back(p[0], p[1], p[2]);
        }
        tri[c] = it->second;
      }
      ref.triangles.push_back(tri);
    }
  }
  ref.original_faces = ref.triangles.size();
  return ref;
}

void add_stitched_faces(SeamReference& ref, const MeshPiece& stitched, int stitched_rings) {
  const std::vector<int> ring =
      rings_from(stitched.vertex_count(), stitched.triangles, stitched.frozen, stitched_rings);
  const std::uint32_t base = static_cast<std::uint32_t>(ref.vertices.size());
  for (std::size_t i = 0; i < stitched.vertex_count(); ++i)
    ref.vertices.emplace_back(stitched.positions[3 * i], stitched.positions[3 * i + 1], stitched.positions[3 * i + 2]);
  for (std::size_t f = 0; f < stitched.triangles.size(); f += 3) {
    const std::uint32_t* t = &stitched.triangles[f];
    if (std::min({ring[t[0]], ring[t[1]], ring[t[2]]}) < stitched_rings) continue;
    ref.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  ref.stitched_faces = ref.triangles.size() - ref.original_faces;
}

SeamReference seam_reference(std::size_t regions, const std::function<RegionData(std::size_t)>& load,
                             const MeshPiece& stitched, int original_rings, int stitched_rings) {
  SeamReference ref = seam_band(regions, load, original_rings);
  add_stitched_faces(ref, stitched, stitched_rings);
  return ref;
}

double interior_edge_length(const MeshPiece& stitched) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < stitched.triangles.size(); f += 3)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = stitched.triangles[f + c], b = stitched.triangles[f + (c + 1) % 3];
      if (a > b || stitched.frozen[a] || stitched.frozen[b]) continue;  // each interior edge about once
      const double* p = &stitched.positions[3 * a];
      const double* q = &stitched.positions[3 * b];
      sum += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      ++n;
    }
  return n ? sum / static_cast<double>(n) : 0;
}

}  // namespace meshsimp
