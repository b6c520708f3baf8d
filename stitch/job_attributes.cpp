// SPDX-License-Identifier: Apache-2.0
#include "stitch/job_attributes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

#include "distance/surface_index.h"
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
    for (std::size_t r = 0; r < regions; ++r) {
      const RegionData region = load(r);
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
        for (const std::size_t v : moved)
          if ((!cut || chart[v] == c) &&
              box_distance2(mesh.point(OpenMesh::VertexHandle(static_cast<int>(v))), lo, hi) < best2[v])
            candidates.push_back(v);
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
        tbb::parallel_for(std::size_t(0), candidates.size(), [&](std::size_t i) {
          const std::size_t v = candidates[i];
          const Vec3& p = mesh.point(OpenMesh::VertexHandle(static_cast<int>(v)));
          const SurfacePoint hit = index.closest(p);
          if (hit.triangle == UINT32_MAX || !(hit.distance2 < best2[v])) return;
          best2[v] = hit.distance2;
          const auto& t = index.triangles()[hit.triangle];
          const Vec3 w = barycentric(hit.point, index.vertices()[t[0]], index.vertices()[t[1]], index.vertices()[t[2]]);
          for (std::size_t q = 0; q < k; ++q) {
            const double* a = &region.attributes[q];
            out.vertex[q].values[v] =
                w[0] * a[k * to_region[t[0]]] + w[1] * a[k * to_region[t[1]]] + w[2] * a[k * to_region[t[2]]];
          }
        });
      }
    }
  }
  finish_attributes(mesh, options, &out);
  return out;
}

}  // namespace meshsimp
