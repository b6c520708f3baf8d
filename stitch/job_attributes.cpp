// SPDX-License-Identifier: Apache-2.0
#include "stitch/job_attributes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

#include "distance/surface_index.h"
#include "local_simplify/fit_attributes.h"
#include "mesh/errors.h"

namespace meshsimp {

nlohmann::json attribute_layout(const MeshAttributes& a, bool cut) {
  if (a.vertex.empty() && !cut && a.dropped.empty()) return nlohmann::json::object();
  nlohmann::json properties = nlohmann::json::array();
  for (const VertexProperty& p : a.vertex)
    properties.push_back({{"name", p.name}, {"type", p.type}, {"role", static_cast<int>(p.role)}});
  return {{"vertex", properties},
          {"cut", cut},
          {"materials", a.materials},
          {"material_libraries", a.material_libraries},
          {"source_directory", a.source_directory},
          {"dropped", a.dropped}};
}

MeshAttributes layout_attributes(const nlohmann::json& j) {
  MeshAttributes a;
  if (j.empty()) return a;
  try {
    for (const auto& p : j.at("vertex")) {
      const int role = p.at("role").get<int>();
      if (role < 0 || role > static_cast<int>(AttributeRole::tex_v))
        throw InputError("job manifest: bad attribute role");
      a.vertex.push_back(
          {p.at("name").get<std::string>(), p.at("type").get<std::string>(), static_cast<AttributeRole>(role), {}});
    }
    a.materials = j.at("materials").get<std::vector<std::string>>();
    a.material_libraries = j.at("material_libraries").get<std::vector<std::string>>();
    a.source_directory = j.at("source_directory").get<std::string>();
    a.dropped = j.at("dropped").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("job manifest: damaged attribute layout: ") + e.what());
  }
  return a;
}

bool layout_is_cut(const nlohmann::json& j) {
  return j.contains("cut") && j.at("cut").is_boolean() && j.at("cut").get<bool>();
}

bool layout_has_attributes(const nlohmann::json& j) {
  return layout_is_cut(j) || (j.contains("vertex") && j.at("vertex").is_array() && !j.at("vertex").empty());
}

namespace {

double box_distance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = p[k] < lo[k] ? lo[k] - p[k] : p[k] > hi[k] ? p[k] - hi[k] : 0;
    d += e * e;
  }
  return d;
}

// For every query point i (chart charts[i] when cut), the closest point of the
// original's own faces, region by region: a region's faces (a chart's, when
// cut) are searched for the points whose bound2[i] (a squared distance the
// closest point is known to be within) reaches their box, and a point found
// strictly closer than best2[i] is taken: take(i, its K interpolated values).
// Regions in index order, so ties go to the lowest region whatever the threads.
void closest_in_regions(std::size_t regions, const std::function<RegionData(std::size_t)>& load, bool cut,
                        const std::vector<Vec3>& queries, const std::vector<std::uint32_t>& charts,
                        const std::vector<double>& bound2, std::vector<double>& best2, std::size_t k,
                        const std::function<void(std::size_t, const double*)>& take,
                        const std::function<void(const RegionData&)>& each_region = {}) {
  for (std::size_t r = 0; r < regions; ++r) {
    const RegionData region = load(r);
    if (each_region) each_region(region);
    // The region's own faces, by chart for a cut mesh (one group otherwise).
    std::map<std::uint32_t, std::vector<std::uint32_t>> groups;
    for (std::size_t f = 0; f < region.triangles.size(); f += 3)
      groups[cut ? region.chart[region.triangles[f]] : 0].push_back(static_cast<std::uint32_t>(f / 3));
    for (const auto& [c, faces] : groups) {
      Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
      for (const std::uint32_t f : faces)
        for (int q = 0; q < 3; ++q) {
          const double* x = &region.positions[3 * region.triangles[3 * f + q]];
          for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
        }
      std::vector<std::size_t> candidates;
      for (std::size_t i = 0; i < queries.size(); ++i)
        if ((!cut || charts[i] == c) && box_distance2(queries[i], lo, hi) <= bound2[i]) candidates.push_back(i);
      if (candidates.empty()) continue;
      std::vector<std::uint32_t> local(region.vertex_count(), UINT32_MAX), to_region;
      std::vector<Vec3> points;
      std::vector<std::array<std::uint32_t, 3>> triangles;
      for (const std::uint32_t f : faces) {
        std::array<std::uint32_t, 3> t{};
        for (int q = 0; q < 3; ++q) {
          const std::uint32_t g = region.triangles[3 * f + q];
          if (local[g] == UINT32_MAX) {
            local[g] = static_cast<std::uint32_t>(points.size());
            points.emplace_back(region.positions[3 * g], region.positions[3 * g + 1], region.positions[3 * g + 2]);
            to_region.push_back(g);
          }
          t[q] = local[g];
        }
        triangles.push_back(t);
      }
      const SurfaceIndex index(std::move(points), std::move(triangles));
      tbb::parallel_for(std::size_t(0), candidates.size(), [&](std::size_t j) {
        const std::size_t i = candidates[j];
        const SurfacePoint hit = index.closest(queries[i]);
        if (hit.triangle == UINT32_MAX || !(hit.distance2 < best2[i])) return;
        best2[i] = hit.distance2;
        const auto& t = index.triangles()[hit.triangle];
        const Vec3 w = barycentric(hit.point, index.vertices()[t[0]], index.vertices()[t[1]], index.vertices()[t[2]]);
        std::vector<double> values(k);
        for (std::size_t q = 0; q < k; ++q) {
          const double* a = &region.attributes[q];
          values[q] = w[0] * a[k * to_region[t[0]]] + w[1] * a[k * to_region[t[1]]] + w[2] * a[k * to_region[t[2]]];
        }
        take(i, values.data());
      });
    }
  }
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * OpenMesh::cross(b - a, c - a).norm(); }

// The least-squares fit of colours and scalars (local_simplify/fit_attributes.h)
// out of core: the original's points (the 3-point rule on every own face,
// read region by region) against the output, in memory; the output's points
// against the original, found by closest_in_regions. A point of the output
// is within |q - c| + d(c) of the original for each corner c (d: the corner's
// distance, 0 when it never moved), the bound that prunes the search.
void fit_job_attributes(std::size_t regions, const std::function<RegionData(std::size_t)>& load, const TriMesh& mesh,
                        const std::vector<std::uint64_t>& ids, const std::vector<Vec3>& original,
                        const std::vector<double>& best2, MeshAttributes* out) {
  const std::vector<int> properties = fitted_properties(*out);
  if (properties.empty()) return;
  // A cut mesh: one unknown per position, as in core.
  const FitUnknowns u = fit_unknowns(mesh, *out);
  const std::vector<std::array<std::uint32_t, 3>>& triangles = u.triangles;
  if (triangles.empty()) return;
  const std::size_t k = out->vertex.size(), m = properties.size();
  std::vector<Vec3> points;
  for (const std::uint32_t v : u.first) points.push_back(mesh.point(TriMesh::VertexHandle(static_cast<int>(v))));
  AttributeFit fit(u.first.size(), triangles, properties);
  // The output's points, their bound and (filled by the search) values.
  std::vector<Vec3> queries;
  std::vector<double> bound2;
  std::vector<std::array<std::uint32_t, 3>> of;
  std::vector<Vec3> weights;
  std::vector<double> area;
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const auto& s = triangles[f];
    const auto& sv = u.vertex_triangles[f];  // the same face's vertices (their distances)
    const double a = triangle_area(points[s[0]], points[s[1]], points[s[2]]) / 3;
    if (!(a > 0)) continue;
    for (const auto& r : kFitRule) {
      const Vec3 q = r[0] * points[s[0]] + r[1] * points[s[1]] + r[2] * points[s[2]];
      double bound = HUGE_VAL;
      for (int c = 0; c < 3; ++c) {
        const Vec3 p = mesh.point(TriMesh::VertexHandle(static_cast<int>(sv[c])));
        const double d = p == original[sv[c]] ? 0 : std::sqrt(best2[sv[c]]);
        bound = std::min(bound, (q - p).norm() + d);
      }
      queries.push_back(q);
      bound2.push_back(bound * bound * (1 + 1e-9) + 1e-300);
      of.push_back(s);
      weights.emplace_back(r[0], r[1], r[2]);
      area.push_back(a);
    }
  }
  std::vector<double> found(queries.size() * k, 0), best(queries.size(), HUGE_VAL);
  const SurfaceIndex out_index(points, triangles);
  std::vector<double> target(m);
  closest_in_regions(
      regions, load, false, queries, std::vector<std::uint32_t>(queries.size(), 0), bound2, best, k,
      [&](std::size_t i, const double* values) { std::copy_n(values, k, &found[i * k]); },
      [&](const RegionData& region) {  // original -> output, this region's own faces
        for (std::size_t f = 0; f < region.triangles.size(); f += 3) {
          const std::uint32_t* t = &region.triangles[f];
          Vec3 p3[3];
          for (int c = 0; c < 3; ++c)
            p3[c] = Vec3(region.positions[3 * t[c]], region.positions[3 * t[c] + 1], region.positions[3 * t[c] + 2]);
          const double a = triangle_area(p3[0], p3[1], p3[2]) / 3;
          if (!(a > 0)) continue;
          for (const auto& r : kFitRule) {
            const Vec3 p = r[0] * p3[0] + r[1] * p3[1] + r[2] * p3[2];
            for (std::size_t q = 0; q < m; ++q) {
              const double* v = &region.attributes[properties[q]];
              target[q] = r[0] * v[k * t[0]] + r[1] * v[k * t[1]] + r[2] * v[k * t[2]];
            }
            const SurfacePoint hit = out_index.closest(p);
            if (hit.triangle == UINT32_MAX) continue;
            const auto& s = triangles[hit.triangle];
            fit.add(s, barycentric(hit.point, points[s[0]], points[s[1]], points[s[2]]), target.data(), a);
          }
        }
      });
  for (std::size_t i = 0; i < queries.size(); ++i) {
    if (!(best[i] < HUGE_VAL)) continue;
    for (std::size_t q = 0; q < m; ++q) target[q] = found[i * k + properties[q]];
    fit.add(of[i], weights[i], target.data(), area[i]);
  }
  solve_fit(fit, u, out);
  (void)ids;
}

}  // namespace

MeshAttributes transfer_job_attributes(const nlohmann::json& layout, std::size_t regions,
                                       const std::function<RegionData(std::size_t)>& load, const TriMesh& mesh,
                                       const std::vector<std::uint64_t>& ids, const TransferOptions& options) {
  MeshAttributes out = layout_attributes(layout);
  const bool cut = layout_is_cut(layout);
  const std::size_t n = mesh.n_vertices(), k = out.vertex.size();
  for (VertexProperty& p : out.vertex) p.values.assign(n, 0);
  if (cut) {
    out.position.assign(n, 0);
    if (!out.materials.empty()) out.material.assign(n, -1);
  }
  // Every output vertex's own record (original position, values, chart), by
  // global id: the vertices sorted by id, each region's (sorted too) merged in.
  std::vector<std::size_t> by_id;
  for (std::size_t v = 0; v < n; ++v)
    if (ids[v] != UINT64_MAX) by_id.push_back(v);
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  std::vector<Vec3> original(n);
  std::vector<std::uint32_t> chart(n, 0);
  std::vector<std::uint8_t> found(n, 0);
  std::vector<double> best2(n, 0);  // squared distance of the best point so far (moved vertices)
  for (std::size_t r = 0; r < regions; ++r) {
    const RegionData region = load(r);
    if (region.attributes.size() != k * region.vertex_count() || (cut && region.chart.size() != region.vertex_count()))
      throw InputError("region " + std::to_string(r) + ": attribute arrays do not match the job's layout");
    std::size_t i = 0;
    for (std::size_t j = 0; j < region.vertex_count() && i < by_id.size(); ++j) {
      while (i < by_id.size() && ids[by_id[i]] < region.ids[j]) ++i;
      for (std::size_t m = i; m < by_id.size() && ids[by_id[m]] == region.ids[j]; ++m) {
        const std::size_t v = by_id[m];
        if (found[v]) continue;
        found[v] = 1;
        original[v] = Vec3(region.positions[3 * j], region.positions[3 * j + 1], region.positions[3 * j + 2]);
        for (std::size_t q = 0; q < k; ++q) out.vertex[q].values[v] = region.attributes[k * j + q];
        if (cut) {
          out.position[v] = static_cast<std::uint32_t>(region.position[j]);
          chart[v] = region.chart[j];
          if (!out.material.empty())
            out.material[v] = region.material[j] == UINT32_MAX ? -1 : static_cast<std::int32_t>(region.material[j]);
        }
      }
    }
  }
  for (const std::size_t v : by_id)
    if (!found[v])
      throw std::logic_error("job attributes: output vertex id " + std::to_string(ids[v]) + " is in no region");
  // A vertex that never moved keeps its own values; a moved one starts from
  // its own original vertex (a point of its chart at |p - o|) and takes any
  // strictly closer point of its chart.
  std::vector<std::size_t> moved;
  for (const std::size_t v : by_id) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(static_cast<int>(v)));
    if (p == original[v]) continue;
    best2[v] = (p - original[v]).sqrnorm();
    moved.push_back(v);
  }
  if (k > 0 && !moved.empty()) {
    std::vector<Vec3> points;
    std::vector<std::uint32_t> charts;
    for (const std::size_t v : moved) {
      points.push_back(mesh.point(OpenMesh::VertexHandle(static_cast<int>(v))));
      charts.push_back(chart[v]);
    }
    std::vector<double> bound2, best;
    for (const std::size_t v : moved) bound2.push_back(best2[v]);
    best = bound2;
    closest_in_regions(regions, load, cut, points, charts, bound2, best, k, [&](std::size_t i, const double* values) {
      for (std::size_t q = 0; q < k; ++q) out.vertex[q].values[moved[i]] = values[q];
    });
  }
  finish_attributes(mesh, options, &out);
  fit_job_attributes(regions, load, mesh, ids, original, best2, &out);
  return out;
}

}  // namespace meshsimp
