// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_rounds.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

#include "stitch/stitch.h"

namespace meshsimp {

namespace {

using Box = std::array<double, 6>;  // min xyz, max xyz

Box empty_box() {
  const double inf = std::numeric_limits<double>::infinity();
  return {inf, inf, inf, -inf, -inf, -inf};
}

void grow(Box& b, const double* p) {
  for (int k = 0; k < 3; ++k) b[k] = std::min(b[k], p[k]), b[k + 3] = std::max(b[k + 3], p[k]);
}

bool triangle_meets(const Box& b, const double* p0, const double* p1, const double* p2) {
  for (int k = 0; k < 3; ++k) {
    if (std::max({p0[k], p1[k], p2[k]}) < b[k]) return false;
    if (std::min({p0[k], p1[k], p2[k]}) > b[k + 3]) return false;
  }
  return true;
}

// A cell's region: own faces, cut-border vertices kBoundary, and the
// reference faces near it as halo.
RegionData cell_region(const MeshPiece& s, const SeamReference& band, const std::vector<std::uint32_t>& faces,
                       const std::vector<std::uint32_t>& cell_of_face, const std::vector<std::uint8_t>& shared,
                       std::uint32_t cell, double margin) {
  RegionData r;
  std::vector<std::uint32_t> local(s.vertex_count(), UINT32_MAX);
  Box box = empty_box();
  auto vertex = [&](std::uint32_t v, std::uint8_t role) {
    std::uint32_t& l = local[v];
    if (l == UINT32_MAX) {
      l = static_cast<std::uint32_t>(r.ids.size());
      r.ids.push_back(s.ids[v]);
      r.positions.insert(r.positions.end(), {s.positions[3 * v], s.positions[3 * v + 1], s.positions[3 * v + 2]});
      r.roles.push_back(role);
    }
    return l;
  };
  for (std::uint32_t f : faces)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = s.triangles[3 * f + c];
      r.triangles.push_back(vertex(v, shared[v] ? kBoundary : kInterior));
      grow(box, &s.positions[3 * v]);
    }
  for (int k = 0; k < 3; ++k) box[k] -= margin, box[k + 3] += margin;
  for (std::size_t f = 0; f < s.face_count(); ++f) {
    if (cell_of_face[f] == cell) continue;
    const std::uint32_t* t = &s.triangles[3 * f];
    if (!triangle_meets(box, &s.positions[3 * t[0]], &s.positions[3 * t[1]], &s.positions[3 * t[2]])) continue;
    for (int c = 0; c < 3; ++c) r.halo.push_back(vertex(t[c], kHaloOnly));
  }
  // Band vertices have no id here (they never reach the output).
  std::vector<std::uint32_t> band_local(band.vertices.size(), UINT32_MAX);
  for (std::size_t f = 0; f < band.original_faces; ++f) {
    const auto& t = band.triangles[f];
    const Vec3 &a = band.vertices[t[0]], &b = band.vertices[t[1]], &c = band.vertices[t[2]];
    const double pa[3] = {a[0], a[1], a[2]}, pb[3] = {b[0], b[1], b[2]}, pc[3] = {c[0], c[1], c[2]};
    if (!triangle_meets(box, pa, pb, pc)) continue;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& l = band_local[t[k]];
      if (l == UINT32_MAX) {
        l = static_cast<std::uint32_t>(r.ids.size());
        const Vec3& p = band.vertices[t[k]];
        r.ids.push_back(UINT64_MAX);
        r.positions.insert(r.positions.end(), {p[0], p[1], p[2]});
        r.roles.push_back(kHaloOnly);
      }
      r.halo.push_back(l);
    }
  }
  return r;
}

}  // namespace

std::size_t collapses_needed(std::size_t vertices, std::size_t faces, std::size_t target_vertices,
                             std::size_t target_faces, bool max_error_given) {
  if (target_vertices == 0 && target_faces == 0) return max_error_given ? SIZE_MAX : 0;
  std::size_t needed = SIZE_MAX;
  // A collapse removes one vertex and (inside the surface) two faces.
  if (target_vertices > 0) needed = std::min(needed, vertices > target_vertices ? vertices - target_vertices : 0);
  if (target_faces > 0) needed = std::min(needed, faces > target_faces ? (faces - target_faces + 1) / 2 : 0);
  return needed;
}

std::vector<std::vector<std::uint32_t>> seam_round_cells(const MeshPiece& s, std::size_t budget, double seam_width) {
  budget = std::max<std::size_t>(budget, 1);
  std::vector<std::array<double, 3>> centroid(s.face_count());
  for (std::size_t f = 0; f < s.face_count(); ++f)
    for (int k = 0; k < 3; ++k)
      centroid[f][k] = (s.positions[3 * s.triangles[3 * f] + k] + s.positions[3 * s.triangles[3 * f + 1] + k] +
                        s.positions[3 * s.triangles[3 * f + 2] + k]) /
                       3;
  std::vector<std::vector<std::uint32_t>> cells;
  std::vector<std::vector<std::uint32_t>> stack(1);
  for (std::uint32_t f = 0; f < s.face_count(); ++f) stack[0].push_back(f);
  std::vector<double> seams;
  while (!stack.empty()) {
    std::vector<std::uint32_t> list = std::move(stack.back());
    stack.pop_back();
    if (list.size() <= budget) {
      cells.push_back(std::move(list));
      continue;
    }
    Box box = empty_box();
    for (std::uint32_t f : list) grow(box, centroid[f].data());
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (box[k + 3] - box[k] > box[axis + 3] - box[axis]) axis = k;
    std::sort(list.begin(), list.end(), [&](std::uint32_t a, std::uint32_t b) {
      return centroid[a][axis] != centroid[b][axis] ? centroid[a][axis] < centroid[b][axis] : a < b;
    });
    seams.clear();
    for (std::uint32_t f : list)
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t v = s.triangles[3 * f + c];
        if (s.frozen[v]) seams.push_back(s.positions[3 * v + axis]);
      }
    std::sort(seams.begin(), seams.end());
    // The cut with the fewest seam corners near it; ties: nearest the median.
    const std::size_t n = list.size();
    std::size_t best = n / 2, best_cost = SIZE_MAX, best_offset = SIZE_MAX;
    constexpr int kCandidates = 33;
    for (int j = 0; j < kCandidates; ++j) {
      const std::size_t at = n / 4 + (n / 2) * static_cast<std::size_t>(j) / (kCandidates - 1);
      if (at == 0 || at >= n) continue;
      const double plane = (centroid[list[at - 1]][axis] + centroid[list[at]][axis]) / 2;
      const std::size_t cost =
          static_cast<std::size_t>(std::upper_bound(seams.begin(), seams.end(), plane + seam_width) -
                                   std::lower_bound(seams.begin(), seams.end(), plane - seam_width));
      const std::size_t offset = static_cast<std::size_t>(std::abs(j - kCandidates / 2));
      if (cost < best_cost || (cost == best_cost && offset < best_offset))
        best = at, best_cost = cost, best_offset = offset;
    }
    std::vector<std::uint32_t> low(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(best));
    std::vector<std::uint32_t> high(list.begin() + static_cast<std::ptrdiff_t>(best), list.end());
    // Faces of a cell in index order (the region's face order is its mesh's).
    std::sort(low.begin(), low.end());
    std::sort(high.begin(), high.end());
    stack.push_back(std::move(high));  // low is taken first
    stack.push_back(std::move(low));
  }
  return cells;
}

MeshPiece seam_round(const MeshPiece& s, const SeamReference& band, const SeamRoundOptions& options,
                     SeamRoundReport* report) {
  const auto start = std::chrono::steady_clock::now();
  double width = interior_edge_length(s);
  if (width <= 0) {
    // No interior edge: fall back to the mean of all edges.
    double sum = 0;
    for (std::size_t f = 0; f < s.triangles.size(); f += 3)
      for (int c = 0; c < 3; ++c) {
        const double* p = &s.positions[3 * s.triangles[f + c]];
        const double* q = &s.positions[3 * s.triangles[f + (c + 1) % 3]];
        sum += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      }
    width = s.triangles.empty() ? 0 : sum / static_cast<double>(s.triangles.size());
  }
  const double margin = options.margin > 0 ? options.margin : 4 * width;
  const std::vector<std::vector<std::uint32_t>> cells = seam_round_cells(s, options.budget, width);
  std::vector<std::uint32_t> cell_of_face(s.face_count());
  for (std::uint32_t c = 0; c < cells.size(); ++c)
    for (std::uint32_t f : cells[c]) cell_of_face[f] = c;
  // shared[v]: v is used by faces of two or more cells (a cut border).
  std::vector<std::uint32_t> first(s.vertex_count(), UINT32_MAX);
  std::vector<std::uint8_t> shared(s.vertex_count(), 0);
  for (std::size_t f = 0; f < s.face_count(); ++f)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = s.triangles[3 * f + c];
      if (first[v] == UINT32_MAX)
        first[v] = cell_of_face[f];
      else if (first[v] != cell_of_face[f])
        shared[v] = 1;
    }
  first.clear();
  std::size_t free_total = 0;
  for (std::size_t v = 0; v < s.vertex_count(); ++v) free_total += !shared[v];
  const std::size_t needed = collapses_needed(s.vertex_count(), s.face_count(), options.target_vertices,
                                              options.target_faces, std::isfinite(options.region.max_error));
  RegionSimplifyOptions ro = options.region;
  ro.strip_rings = 0;
  ro.keep_fraction = 0;  // max_error only: run to max_error, keep all
  if (needed != SIZE_MAX && free_total > 0)
    ro.keep_fraction = std::clamp(1.0 - static_cast<double>(needed) / static_cast<double>(free_total), 1e-9, 1.0);

  auto region = [&](std::size_t c) {
    return cell_region(s, band, cells[c], cell_of_face, shared, static_cast<std::uint32_t>(c), margin);
  };
  std::vector<RegionCurve> curves(cells.size());
  tbb::parallel_for(
      std::size_t(0), cells.size(), [&](std::size_t c) { curves[c] = region_curve(region(c), ro); },
      tbb::simple_partitioner());
  std::vector<CurveSamples> samples(cells.size());
  for (std::size_t c = 0; c < cells.size(); ++c) samples[c] = sample_curve(curves[c].costs, 1);
  const std::vector<std::size_t> k = split_by_threshold(samples, needed);
  samples.clear();
  std::vector<MeshPiece> pieces(cells.size());
  tbb::parallel_for(
      std::size_t(0), cells.size(),
      [&](std::size_t c) {
        // The replay needs the very region the curve was recorded on, halo
        // included: the halo's vertices are isolated in the region's mesh,
        // and OpenMesh's garbage collection fills their slots from the end,
        // so without them the copies made at non-manifold spots get other
        // indices than the curve's (exit 1 "region curve does not match").
        pieces[c] = replay_region(region(c), curves[c], std::min(k[c], curves[c].size()));
        curves[c] = RegionCurve{};
      },
      tbb::simple_partitioner());
  MeshPiece out = stitch_pieces(cells.size(), [&](std::size_t c) { return std::move(pieces[c]); });
  if (report) {
    SeamRoundReport r;
    r.cells = cells.size();
    for (std::size_t v = 0; v < s.vertex_count(); ++v)
      if (s.frozen[v]) ++r.seam_vertices, r.seam_vertices_kept += shared[v];
    r.input_vertices = s.vertex_count();
    r.input_faces = s.face_count();
    r.vertices = out.vertex_count();
    r.faces = out.face_count();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    *report = r;
  }
  return out;
}

}  // namespace meshsimp
