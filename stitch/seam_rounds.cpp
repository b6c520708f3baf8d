// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_rounds.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace meshsimp {

namespace {

Box empty_box() {
  const double inf = std::numeric_limits<double>::infinity();
  return {inf, inf, inf, -inf, -inf, -inf};
}

void grow(Box& b, const double* p) {
  for (int k = 0; k < 3; ++k) b[k] = std::min(b[k], p[k]), b[k + 3] = std::max(b[k + 3], p[k]);
}

bool boxes_meet(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a[k + 3] < b[k] || b[k + 3] < a[k]) return false;
  return true;
}

bool triangle_meets(const Box& b, const double* p0, const double* p1, const double* p2) {
  for (int k = 0; k < 3; ++k) {
    if (std::max({p0[k], p1[k], p2[k]}) < b[k]) return false;
    if (std::min({p0[k], p1[k], p2[k]}) > b[k + 3]) return false;
  }
  return true;
}

double distance(const double* p, const double* q) {
  return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
}

// One sampled face of a node being split: corners and which are frozen.
struct Sample {
  double corner[9];
  std::uint8_t frozen = 0;  // bit c: corner c
  double centroid(int axis) const { return (corner[axis] + corner[3 + axis] + corner[6 + axis]) / 3; }
};

// The cut of one node from its sample (in stream order): the longest axis of
// the sample's centroids first, the plane with the fewest seam corners within
// `seam_width` among 33 candidates between the 25% and 75% quantiles, ties
// nearest the median. False when no plane separates the sample (every
// centroid equal on every axis).
bool choose_cut(const std::vector<Sample>& sample, double seam_width, int* axis_out, double* plane_out) {
  const std::size_t n = sample.size();
  if (n < 2) return false;
  Box box = empty_box();
  for (const Sample& s : sample) {
    const double c[3] = {s.centroid(0), s.centroid(1), s.centroid(2)};
    grow(box, c);
  }
  int order[3] = {0, 1, 2};
  std::stable_sort(order, order + 3, [&](int a, int b) { return box[a + 3] - box[a] > box[b + 3] - box[b]; });
  std::vector<std::uint32_t> list(n);
  std::vector<double> seams;
  for (int axis : order) {
    if (!(box[axis + 3] > box[axis])) continue;
    for (std::uint32_t i = 0; i < n; ++i) list[i] = i;
    std::sort(list.begin(), list.end(), [&](std::uint32_t a, std::uint32_t b) {
      const double ca = sample[a].centroid(axis), cb = sample[b].centroid(axis);
      return ca != cb ? ca < cb : a < b;
    });
    seams.clear();
    for (const Sample& s : sample)
      for (int c = 0; c < 3; ++c)
        if (s.frozen & (1u << c)) seams.push_back(s.corner[3 * c + axis]);
    std::sort(seams.begin(), seams.end());
    std::size_t best_cost = SIZE_MAX, best_offset = SIZE_MAX;
    double best_plane = 0;
    constexpr int kCandidates = 33;
    for (int j = 0; j < kCandidates; ++j) {
      const std::size_t at = n / 4 + (n / 2) * static_cast<std::size_t>(j) / (kCandidates - 1);
      if (at == 0 || at >= n) continue;
      const double lo = sample[list[at - 1]].centroid(axis), hi = sample[list[at]].centroid(axis);
      if (!(lo < hi)) continue;  // a plane between equal centroids separates nothing
      const double plane = lo + (hi - lo) / 2;
      const std::size_t cost =
          static_cast<std::size_t>(std::upper_bound(seams.begin(), seams.end(), plane + seam_width) -
                                   std::lower_bound(seams.begin(), seams.end(), plane - seam_width));
      const std::size_t offset = static_cast<std::size_t>(std::abs(j - kCandidates / 2));
      if (cost < best_cost || (cost == best_cost && offset < best_offset))
        best_plane = plane, best_cost = cost, best_offset = offset;
    }
    if (best_cost == SIZE_MAX) {
      // Every candidate sat inside a run of equal centroids: the plane at the
      // first change after the median (or before it) still halves something.
      const std::size_t mid = n / 2;
      for (std::size_t d = 0; d < n && best_cost == SIZE_MAX; ++d)
        for (std::size_t at : {mid + d, mid - std::min(mid, d)}) {
          if (at == 0 || at >= n) continue;
          const double lo = sample[list[at - 1]].centroid(axis), hi = sample[list[at]].centroid(axis);
          if (lo < hi) {
            best_plane = lo + (hi - lo) / 2, best_cost = 0;
            break;
          }
        }
    }
    if (best_cost != SIZE_MAX) {
      *axis_out = axis;
      *plane_out = best_plane;
      return true;
    }
  }
  return false;
}

}  // namespace

void face_centroid(const MeshPiece& p, std::size_t f, double* c) {
  for (int k = 0; k < 3; ++k)
    c[k] = (p.positions[3 * p.triangles[3 * f] + k] + p.positions[3 * p.triangles[3 * f + 1] + k] +
            p.positions[3 * p.triangles[3 * f + 2] + k]) /
           3;
}

double interior_edge_length(const PieceSource& pieces) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < pieces.count; ++i) {
    const MeshPiece p = pieces.load(i);
    for (std::size_t f = 0; f < p.triangles.size(); f += 3)
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t a = p.triangles[f + c], b = p.triangles[f + (c + 1) % 3];
        if (a > b || p.frozen[a] || p.frozen[b]) continue;  // each interior edge about once
        sum += distance(&p.positions[3 * a], &p.positions[3 * b]);
        ++n;
      }
  }
  return n ? sum / static_cast<double>(n) : 0;
}

std::uint32_t SeamCells::locate(const double* centroid) const {
  std::uint32_t i = 0;
  while (nodes[i].axis >= 0) i = centroid[nodes[i].axis] < nodes[i].plane ? nodes[i].low : nodes[i].high;
  return nodes[i].cell;
}

SeamCells seam_round_cells(const PieceSource& pieces, std::size_t budget) {
  budget = std::max<std::size_t>(budget, 1);
  SeamCells t;
  // Pass 0: piece boxes, the face count, the seam distance.
  double sum = 0, all_sum = 0;
  std::size_t n = 0, all_n = 0;
  t.piece_box.assign(pieces.count, empty_box());
  for (std::size_t i = 0; i < pieces.count; ++i) {
    const MeshPiece p = pieces.load(i);
    t.most_faces_held = std::max(t.most_faces_held, p.face_count());
    for (std::size_t v = 0; v < p.vertex_count(); ++v) grow(t.piece_box[i], &p.positions[3 * v]);
    t.input_faces += p.face_count();
    for (std::size_t f = 0; f < p.triangles.size(); f += 3)
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t a = p.triangles[f + c], b = p.triangles[f + (c + 1) % 3];
        const double d = distance(&p.positions[3 * a], &p.positions[3 * b]);
        all_sum += d, ++all_n;
        if (a > b || p.frozen[a] || p.frozen[b]) continue;
        sum += d, ++n;
      }
  }
  // No interior edge: the mean of all edges.
  t.width = n ? sum / static_cast<double>(n) : all_n ? all_sum / static_cast<double>(all_n) : 0;
  t.passes = 1;

  // Node state while the tree grows; a node is "open" until counted within
  // the budget (or found unsplittable).
  struct State {
    std::size_t count = 0, estimate = 0;
    Box extent = empty_box();
    bool done = false;
  };
  t.nodes.assign(1, SeamCells::Node{});
  std::vector<State> state(1);
  state[0].estimate = t.input_faces;
  std::vector<std::uint32_t> open = {0};
  while (!open.empty()) {
    std::size_t open_faces = 0;
    for (std::uint32_t i : open) open_faces += state[i].estimate;
    const std::size_t stride = std::max<std::size_t>(1, (open_faces + 2 * budget - 1) / (2 * budget));
    std::vector<int> slot(t.nodes.size(), -1);
    for (std::size_t k = 0; k < open.size(); ++k) slot[open[k]] = static_cast<int>(k);
    std::vector<std::vector<Sample>> samples(open.size());
    std::vector<std::size_t> seen(open.size(), 0);
    std::size_t held = 0;
    for (std::size_t i = 0; i < pieces.count; ++i) {
      const MeshPiece p = pieces.load(i);
      for (std::size_t f = 0; f < p.face_count(); ++f) {
        double c[3];
        face_centroid(p, f, c);
        std::uint32_t node = 0;
        while (t.nodes[node].axis >= 0)
          node = c[t.nodes[node].axis] < t.nodes[node].plane ? t.nodes[node].low : t.nodes[node].high;
        const int k = slot[node];
        if (k < 0) continue;
        State& s = state[node];
        ++s.count;
        for (int j = 0; j < 3; ++j) grow(s.extent, &p.positions[3 * p.triangles[3 * f + j]]);
        if (seen[k]++ % stride != 0) continue;
        Sample sample;
        for (int j = 0; j < 3; ++j) {
          const std::uint32_t v = p.triangles[3 * f + j];
          std::copy_n(&p.positions[3 * v], 3, &sample.corner[3 * j]);
          if (p.frozen[v]) sample.frozen |= static_cast<std::uint8_t>(1u << j);
        }
        samples[k].push_back(sample);
        ++held;
      }
      t.most_faces_held = std::max(t.most_faces_held, held + p.face_count());
    }
    ++t.passes;
    std::vector<std::uint32_t> next;
    for (std::size_t k = 0; k < open.size(); ++k) {
      const std::uint32_t node = open[k];
      int axis = 0;
      double plane = 0;
      if (state[node].count <= budget || !choose_cut(samples[k], t.width, &axis, &plane)) {
        state[node].done = true;  // a cell (over the budget only if nothing separates its faces)
        continue;
      }
      std::size_t low_sample = 0;
      for (const Sample& s : samples[k]) low_sample += s.centroid(axis) < plane;
      const auto low = static_cast<std::uint32_t>(t.nodes.size());
      t.nodes[node].axis = axis;
      t.nodes[node].plane = plane;
      t.nodes[node].low = low;
      t.nodes[node].high = low + 1;
      t.nodes.resize(t.nodes.size() + 2);
      state.resize(t.nodes.size());
      const double share = static_cast<double>(low_sample) / static_cast<double>(samples[k].size());
      state[low].estimate = static_cast<std::size_t>(std::llround(share * static_cast<double>(state[node].count)));
      state[low + 1].estimate = state[node].count - state[low].estimate;
      next.push_back(low);
      next.push_back(low + 1);
    }
    open.swap(next);
  }
  // Cells numbered in k-d order, low side first.
  std::vector<std::uint32_t> stack = {0};
  while (!stack.empty()) {
    const std::uint32_t i = stack.back();
    stack.pop_back();
    if (t.nodes[i].axis >= 0) {
      stack.push_back(t.nodes[i].high);
      stack.push_back(t.nodes[i].low);
      continue;
    }
    t.nodes[i].cell = static_cast<std::uint32_t>(t.faces.size());
    t.faces.push_back(state[i].count);
    t.extent.push_back(state[i].extent);
  }
  return t;
}

RegionData seam_cell_region(const PieceSource& pieces, const SeamCells& cells, std::uint32_t cell,
                            const SeamReference& band, double margin, SeamCellCounts* counts) {
  // Any face that uses a vertex of the cell meets the cell's extent, so the
  // faces within `margin` of it tell which vertices other cells use too.
  Box box = cells.extent[cell];
  for (int k = 0; k < 3; ++k) box[k] -= margin, box[k + 3] += margin;
  struct Vertex {
    double p[3];
    std::uint32_t lowest_cell;  // lowest cell whose faces use it
    bool frozen, own, other;   // frozen in its piece; used by own / another cell's faces
    std::uint64_t position;    // a cut job's wedge fields (MeshPiece), else unused
    std::uint8_t wedge;
  };
  bool cut = false;
  std::unordered_map<std::uint64_t, Vertex> vertex;
  std::vector<std::uint64_t> own, near;  // faces as global ids, stream order
  std::size_t largest_piece = 0;
  for (std::size_t i = 0; i < pieces.count; ++i) {
    if (!boxes_meet(cells.piece_box[i], box)) continue;
    const MeshPiece p = pieces.load(i);
    largest_piece = std::max(largest_piece, p.face_count());
    for (std::size_t f = 0; f < p.face_count(); ++f) {
      const std::uint32_t* t = &p.triangles[3 * f];
      double c[3];
      face_centroid(p, f, c);
      const std::uint32_t in = cells.locate(c);
      if (in != cell &&
          !triangle_meets(box, &p.positions[3 * t[0]], &p.positions[3 * t[1]], &p.positions[3 * t[2]]))
        continue;
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t v = t[j];
        auto [it, added] = vertex.try_emplace(p.ids[v]);
        Vertex& x = it->second;
        if (added) {
          std::copy_n(&p.positions[3 * v], 3, x.p);
          x.lowest_cell = in;
          x.frozen = p.frozen[v] != 0;
          x.own = x.other = false;
          cut = !p.position.empty();
          x.position = cut ? p.position[v] : 0;
          x.wedge = cut ? p.wedge[v] : 0;
        } else if (!std::equal(x.p, x.p + 3, &p.positions[3 * v])) {
          throw std::logic_error("seam round: vertex " + std::to_string(p.ids[v]) +
                                 " has different positions in two pieces (it should have been frozen)");
        }
        x.lowest_cell = std::min(x.lowest_cell, in);
        (in == cell ? x.own : x.other) = true;
        (in == cell ? own : near).push_back(p.ids[v]);
      }
    }
  }
  RegionData r;
  std::unordered_map<std::uint64_t, std::uint32_t> local;
  SeamCellCounts n;
  auto add = [&](std::uint64_t id) {
    const auto [it, added] = local.try_emplace(id, static_cast<std::uint32_t>(r.ids.size()));
    if (added) {
      const Vertex& x = vertex.at(id);
      r.ids.push_back(id);
      r.positions.insert(r.positions.end(), {x.p[0], x.p[1], x.p[2]});
      const bool shared = x.own && x.other;
      r.roles.push_back(!x.own ? kHaloOnly : shared ? kBoundary : kInterior);
      if (cut) r.position.push_back(x.position), r.wedge.push_back(x.wedge);
      if (x.own) {
        n.free_vertices += !shared;
        if (x.lowest_cell == cell) {
          ++n.owned_vertices;
          n.seam_vertices += x.frozen;
          n.seam_vertices_kept += x.frozen && shared;
        }
      }
    }
    return it->second;
  };
  for (std::uint64_t id : own) r.triangles.push_back(add(id));
  for (std::uint64_t id : near) r.halo.push_back(add(id));
  // The original seam band near the cell; its vertices have no id (they never reach the output).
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
        if (cut) r.position.push_back(UINT64_MAX), r.wedge.push_back(0);
      }
      r.halo.push_back(l);
    }
  }
  n.faces_held = (r.triangles.size() + r.halo.size()) / 3 + largest_piece;
  if (counts) *counts = n;
  return r;
}

std::size_t collapses_needed(std::size_t vertices, std::size_t faces, std::size_t target_vertices,
                             std::size_t target_faces, bool max_error_given) {
  if (target_vertices == 0 && target_faces == 0) return max_error_given ? SIZE_MAX : 0;
  std::size_t needed = SIZE_MAX;
  // A collapse removes one vertex and (inside the surface) two faces.
  if (target_vertices > 0) needed = std::min(needed, vertices > target_vertices ? vertices - target_vertices : 0);
  if (target_faces > 0) needed = std::min(needed, faces > target_faces ? (faces - target_faces + 1) / 2 : 0);
  return needed;
}

}  // namespace meshsimp
