// SPDX-License-Identifier: Apache-2.0
#include "region/region_simplify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "distance/surface_index.h"

#include "mesh/soup_mesh.h"

namespace meshsimp {

namespace {

struct RegionMesh {
  SoupMesh soup;
  std::vector<std::uint8_t> frozen;
  std::size_t free_vertices = 0;
};

// The region's own faces (the halo is only the reference, see
// region_reference); frozen = not interior, or copied at a non-manifold spot.
RegionMesh build_region_mesh(const RegionData& region, int strip_rings) {
  RegionMesh r{build_soup_mesh(region.positions, region.triangles), {}, 0};
  const TriMesh& mesh = r.soup.mesh;
  r.frozen.assign(mesh.n_vertices(), 0);
  for (auto v : mesh.vertices()) {
    const std::uint32_t s = mesh.property(r.soup.source, v);
    // A texture seam or material border vertex (a copy of a position that
    // has others) is frozen like a border: its copies may lie in other
    // regions; the seam pass collapses them together (stitch/seam_pass.h).
    const bool frozen =
        region.roles[s] != kInterior || r.soup.split_source[s] || (!region.wedge.empty() && region.wedge[s]);
    r.frozen[v.idx()] = frozen;
  }
  // The strip along the border: breadth-first from the boundary vertices.
  std::vector<TriMesh::VertexHandle> frontier;
  for (auto v : mesh.vertices())
    if (region.roles[mesh.property(r.soup.source, v)] == kBoundary) frontier.push_back(v);
  for (int k = 0; k < strip_rings && !frontier.empty(); ++k) {
    std::vector<TriMesh::VertexHandle> next;
    for (auto v : frontier)
      for (auto w : mesh.vv_range(v))
        if (!r.frozen[w.idx()]) r.frozen[w.idx()] = 1, next.push_back(w);
    frontier.swap(next);
  }
  for (auto f : r.frozen) r.free_vertices += !f;
  return r;
}

// What the engine measures against: own faces plus halo, the original
// surface on both sides of the region border.
std::unique_ptr<SurfaceIndex> region_reference(const RegionData& region) {
  std::vector<Vec3> vertices;
  vertices.reserve(region.vertex_count());
  for (std::size_t i = 0; i < region.vertex_count(); ++i)
    vertices.emplace_back(region.positions[3 * i], region.positions[3 * i + 1], region.positions[3 * i + 2]);
  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve((region.triangles.size() + region.halo.size()) / 3);
  for (const auto* list : {&region.triangles, &region.halo})
    for (std::size_t f = 0; f < list->size(); f += 3) triangles.push_back({(*list)[f], (*list)[f + 1], (*list)[f + 2]});
  return std::make_unique<SurfaceIndex>(std::move(vertices), std::move(triangles));
}

MeshPiece extract(const RegionData& region, const SoupMesh& soup) {
  const TriMesh& mesh = soup.mesh;
  std::vector<std::pair<std::uint64_t, int>> used;  // (global id, mesh vertex)
  std::vector<int> index(mesh.n_vertices(), -1);
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f))
      if (index[v.idx()] < 0) {
        index[v.idx()] = 0;
        used.emplace_back(region.ids[mesh.property(soup.source, v)], v.idx());
      }
  // A vertex copied by the soup builder shares its id with the original; both
  // are frozen, so they sit at the same position and merge here.
  std::sort(used.begin(), used.end());
  MeshPiece piece;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const auto [id, v] = used[i];
    if (i == 0 || used[i - 1].first != id) {
      const Vec3 p = mesh.point(TriMesh::VertexHandle(v));
      piece.positions.insert(piece.positions.end(), {p[0], p[1], p[2]});
      piece.ids.push_back(id);
      const std::uint32_t s = mesh.property(soup.source, TriMesh::VertexHandle(v));
      piece.frozen.push_back(region.roles[s] == kBoundary);
      if (!region.position.empty())
        piece.position.push_back(region.position[s]), piece.wedge.push_back(region.wedge[s]);
    }
    index[v] = static_cast<int>(piece.ids.size() - 1);
  }
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f)) piece.triangles.push_back(static_cast<std::uint32_t>(index[v.idx()]));
  return piece;
}

}  // namespace

RegionCurve region_curve(const RegionData& region, const RegionSimplifyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RegionMesh r = build_region_mesh(region, options.strip_rings);
  TriMesh& mesh = r.soup.mesh;
  SimplifyOptions engine = options.engine;
  engine.target_ratio = 0;
  engine.target_faces = 0;
  engine.target_vertices = 0;
  engine.max_error = options.max_error;
  engine.frozen = r.frozen;
  if (options.attribute_weights.any()) {
    // The region mesh's values, from the region's rows (the soup builder's copies share their source's).
    MeshAttributes values = options.attribute_layout;
    const std::size_t k = values.vertex.size();
    for (std::size_t q = 0; q < k; ++q) {
      values.vertex[q].values.resize(mesh.n_vertices());
      for (auto v : mesh.vertices())
        values.vertex[q].values[v.idx()] = region.attributes[k * mesh.property(r.soup.source, v) + q];
    }
    weigh_attributes(values, options.attribute_weights, options.diagonal, "the job's input", &engine);
  }
  const std::unique_ptr<SurfaceIndex> reference = region_reference(region);
  engine.reference = reference.get();
  RegionCurve curve;
  curve.free_vertices = r.free_vertices;
  engine.audit = [&](const CollapseRecord& c) {
    curve.removed.push_back(c.removed);
    curve.kept.push_back(c.kept);
    curve.positions.insert(curve.positions.end(), {c.position[0], c.position[1], c.position[2]});
    curve.costs.push_back(c.cost);
  };
  const std::size_t floor = options.keep_fraction > 0
                                ? static_cast<std::size_t>(std::llround(options.keep_fraction / 2 * r.free_vertices))
                                : 0;
  SimplifyResult result;
  const bool count_target = options.keep_fraction > 0 && options.keep_fraction < 1;
  if (r.free_vertices > 0 && (count_target || std::isfinite(options.max_error))) {
    // With no count target the engine still needs one: everything free may go.
    engine.target_vertices = mesh.n_vertices() - r.free_vertices + std::max<std::size_t>(floor, 1);
    // qem_until counts in shares of the target (the vertices the region
    // keeps at the global threshold, about), not in the floor it runs to.
    if (engine.qem_until > 1 && count_target)
      engine.qem_until *= (static_cast<double>(mesh.n_vertices() - r.free_vertices) +
                           options.keep_fraction * static_cast<double>(r.free_vertices)) /
                          static_cast<double>(engine.target_vertices);
    result = simplify(mesh, engine);
  }
  curve.stats = {{"input_vertices", region.vertex_count()},
                 {"input_faces", region.triangles.size() / 3},
                 {"halo_faces", region.halo.size() / 3},
                 {"free_vertices", r.free_vertices},
                 {"collapses", result.collapses},
                 {"estimated_rms", result.estimated_rms},
                 {"stop_reason", stop_reason_name(result.stop)},
                 {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  return curve;
}

CurveSamples sample_curve(const std::vector<double>& costs, std::size_t stride) {
  CurveSamples s;
  double m = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < costs.size(); ++i) {
    m = std::max(m, costs[i]);
    if ((i + 1) % stride == 0 || i + 1 == costs.size()) s.counts.push_back(i + 1), s.values.push_back(m);
  }
  return s;
}

std::vector<std::size_t> split_by_threshold(const std::vector<CurveSamples>& curves, std::size_t needed) {
  // Each curve's values are non-decreasing, so the kept collapses of curve r
  // at threshold t are its largest sample count with value <= t, and their
  // sum grows with t. Walk all samples in value order (ties by curve, then
  // count: deterministic) until the sum reaches `needed`.
  struct Sample {
    double value;
    std::size_t curve, index;
  };
  std::vector<Sample> all;
  for (std::size_t r = 0; r < curves.size(); ++r)
    for (std::size_t j = 0; j < curves[r].values.size(); ++j) all.push_back({curves[r].values[j], r, j});
  std::sort(all.begin(), all.end(), [](const Sample& a, const Sample& b) {
    return a.value != b.value ? a.value < b.value : a.curve != b.curve ? a.curve < b.curve : a.index < b.index;
  });
  std::vector<std::size_t> k(curves.size(), 0);
  std::size_t sum = 0;
  for (std::size_t i = 0; i < all.size() && sum < needed;) {
    // Take every sample of this value at once: one threshold for all.
    const double t = all[i].value;
    for (; i < all.size() && all[i].value == t; ++i) {
      const std::size_t r = all[i].curve, c = curves[r].counts[all[i].index];
      sum += c - k[r];
      k[r] = c;
    }
  }
  return k;
}

MeshPiece replay_region(const RegionData& region, const RegionCurve& curve, std::size_t collapses,
                        const FittingPassOptions& fit, int strip_rings) {
  if (collapses > curve.size()) throw std::logic_error("replay_region: more collapses than recorded");
  const auto start = std::chrono::steady_clock::now();
  const bool fitting = fit.iterations > 0;
  // The frozen mask plays no part in the replay itself, only in the fit.
  RegionMesh r = build_region_mesh(region, fitting ? strip_rings : 0);
  TriMesh& mesh = r.soup.mesh;
  OpenMesh::VPropHandleT<std::uint8_t> frozen;  // follows the vertices through the garbage collection
  if (fitting) {
    mesh.add_property(frozen);
    for (auto v : mesh.vertices()) mesh.property(frozen, v) = r.frozen[v.idx()];
  }
  for (std::size_t i = 0; i < collapses; ++i) {
    const TriMesh::VertexHandle from(static_cast<int>(curve.removed[i])), to(static_cast<int>(curve.kept[i]));
    if (from.idx() >= static_cast<int>(mesh.n_vertices()) || to.idx() >= static_cast<int>(mesh.n_vertices()))
      throw std::runtime_error("region curve does not match its region (vertex out of range)");
    const TriMesh::HalfedgeHandle h = mesh.find_halfedge(from, to);
    if (!h.is_valid() || mesh.status(from).deleted())
      throw std::runtime_error("region curve does not match its region (collapse " + std::to_string(i) + ")");
    mesh.collapse(h);
    mesh.set_point(to, Vec3(curve.positions[3 * i], curve.positions[3 * i + 1], curve.positions[3 * i + 2]));
  }
  mesh.garbage_collection();
  FittingPassResult fitted;
  if (fitting) {
    std::vector<std::uint8_t> mask(mesh.n_vertices());
    for (auto v : mesh.vertices()) mask[v.idx()] = mesh.property(frozen, v);
    mesh.remove_property(frozen);
    const std::unique_ptr<SurfaceIndex> reference = region_reference(region);
    std::vector<std::array<std::uint32_t, 3>> own;
    own.reserve(region.triangles.size() / 3);
    for (std::size_t f = 0; f < region.triangles.size(); f += 3)
      own.push_back({region.triangles[f], region.triangles[f + 1], region.triangles[f + 2]});
    fitted = fitting_pass(mesh, std::move(mask), *reference, reference->vertices(), own, fit);
  }
  MeshPiece piece = extract(region, r.soup);
  piece.stats = curve.stats;
  piece.stats["kept_collapses"] = collapses;
  piece.stats["vertices"] = piece.vertex_count();
  piece.stats["faces"] = piece.face_count();
  if (fitting) {
    piece.stats["fit_flips"] = fitted.flips;
    piece.stats["fit_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return piece;
}

MeshPiece simplify_region(const RegionData& region, const RegionSimplifyOptions& options) {
  const RegionCurve curve = region_curve(region, options);
  std::size_t k = curve.size();
  if (options.keep_fraction > 0) {
    const std::size_t keep = static_cast<std::size_t>(std::llround(options.keep_fraction * curve.free_vertices));
    k = std::min(k, curve.free_vertices > keep ? curve.free_vertices - keep : 0);
  }
  return replay_region(region, curve, k);
}

}  // namespace meshsimp
