// SPDX-License-Identifier: Apache-2.0
#include "distance/transfer_attributes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <memory>

namespace meshsimp {

// Barycentric coordinates of p (on or near triangle a b c) in it.
Vec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = OpenMesh::dot(v0, v0), d01 = OpenMesh::dot(v0, v1), d11 = OpenMesh::dot(v1, v1);
  const double d20 = OpenMesh::dot(v2, v0), d21 = OpenMesh::dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);  // degenerate triangle: its corners' mean
  double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  v = std::clamp(v, 0.0, 1.0), w = std::clamp(w, 0.0, 1.0);
  if (v + w > 1) {
    const double s = v + w;
    v /= s, w /= s;
  }
  return Vec3(1 - v - w, v, w);
}

namespace {

bool is_normal(AttributeRole r) {
  return r == AttributeRole::normal_x || r == AttributeRole::normal_y || r == AttributeRole::normal_z;
}

// Connected pieces of a mesh by faces (the charts of a cut mesh), per vertex.
std::vector<std::uint32_t> vertex_charts(const SurfaceIndex& index, std::uint32_t* count) {
  const auto& triangles = index.triangles();
  std::vector<std::uint32_t> parent(index.vertices().size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : triangles)
    for (int k = 1; k < 3; ++k) {
      const std::uint32_t a = find(t[0]), b = find(t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<std::uint32_t> chart(parent.size());
  std::map<std::uint32_t, std::uint32_t> number;
  for (std::uint32_t i = 0; i < parent.size(); ++i)
    chart[i] = number.try_emplace(find(i), static_cast<std::uint32_t>(number.size())).first->second;
  *count = static_cast<std::uint32_t>(number.size());
  return chart;
}

}  // namespace

void interpolate_attributes(const SurfaceIndex& index, const MeshAttributes& attributes, std::uint32_t triangle,
                            const Vec3& point, std::vector<double>* values) {
  const auto& t = index.triangles()[triangle];
  const auto& p = index.vertices();
  const Vec3 w = barycentric(point, p[t[0]], p[t[1]], p[t[2]]);
  values->resize(attributes.vertex.size());
  for (std::size_t k = 0; k < attributes.vertex.size(); ++k) {
    const auto& v = attributes.vertex[k].values;
    (*values)[k] = w[0] * v[t[0]] + w[1] * v[t[1]] + w[2] * v[t[2]];
  }
}

void finish_attributes(const TriMesh& simplified, const TransferOptions& options, MeshAttributes* attributes) {
  MeshAttributes& out = *attributes;
  const std::size_t n = simplified.n_vertices();
  // Normals: renormalised, or the output's own (area-weighted, summed over
  // a cut mesh's copies of one position so a seam shows no crease).
  const int nx = out.find(AttributeRole::normal_x), ny = out.find(AttributeRole::normal_y),
            nz = out.find(AttributeRole::normal_z);
  if (nx >= 0 && ny >= 0 && nz >= 0) {
    std::vector<Vec3> normal(n, Vec3(0, 0, 0));
    if (options.recompute_normals) {
      std::map<std::uint32_t, Vec3> by_position;
      for (const auto f : simplified.faces()) {
        auto h = f.halfedge();
        const Vec3 a = simplified.point(h.from()), b = simplified.point(h.to()), c = simplified.point(h.next().to());
        const Vec3 area_normal = OpenMesh::cross(b - a, c - a);
        for (const auto fv : simplified.fv_range(f)) {
          if (out.cut())  // Vec3() is uninitialised: start each sum at zero
            by_position.try_emplace(out.position[fv.idx()], 0, 0, 0).first->second += area_normal;
          else
            normal[fv.idx()] += area_normal;
        }
      }
      if (out.cut())
        for (std::size_t v = 0; v < n; ++v) {
          const auto it = by_position.find(out.position[v]);
          if (it != by_position.end()) normal[v] = it->second;
        }
    } else {
      for (std::size_t v = 0; v < n; ++v)
        normal[v] = Vec3(out.vertex[nx].values[v], out.vertex[ny].values[v], out.vertex[nz].values[v]);
    }
    for (std::size_t v = 0; v < n; ++v) {
      const double len = normal[v].norm();
      if (len > 0) normal[v] /= len;
      out.vertex[nx].values[v] = normal[v][0], out.vertex[ny].values[v] = normal[v][1],
      out.vertex[nz].values[v] = normal[v][2];
    }
  }
  for (VertexProperty& p : out.vertex)
    if (!is_normal(p.role))
      for (double& x : p.values) x = clamp_to_type(p.type, x);
}

MeshAttributes transfer_attributes(const TriMesh& original, const MeshAttributes& attributes,
                                   const SurfaceIndex& index, const TriMesh& simplified,
                                   const std::vector<std::uint32_t>& origin, const TransferOptions& options) {
  MeshAttributes out;
  out.materials = attributes.materials;
  out.material_libraries = attributes.material_libraries;
  out.source_directory = attributes.source_directory;
  out.dropped = attributes.dropped;
  const std::size_t n = simplified.n_vertices();
  for (const VertexProperty& p : attributes.vertex) out.vertex.push_back({p.name, p.type, p.role, std::vector<double>(n)});
  if (attributes.cut()) out.position.resize(n);
  if (!attributes.material.empty()) out.material.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    if (attributes.cut()) out.position[v] = attributes.position[origin[v]];
    if (!attributes.material.empty()) out.material[v] = attributes.material[origin[v]];
  }
  if (attributes.vertex.empty()) return out;

  std::uint32_t chart_count = 1;
  const std::vector<std::uint32_t> chart =
      attributes.cut() ? vertex_charts(index, &chart_count) : std::vector<std::uint32_t>();
  // Vertices whose closest point lies on another chart: searched again in
  // their own chart's index (built for those charts only).
  std::vector<std::uint8_t> elsewhere(n, 0);
  const auto take = [&](std::size_t v, const SurfaceIndex& in, const SurfacePoint& hit,
                        const std::vector<std::uint32_t>* to_original) {
    std::vector<double> values;
    if (!to_original) {
      interpolate_attributes(in, attributes, hit.triangle, hit.point, &values);
    } else {  // a chart's own index: its vertices are original vertices to_original[i]
      const auto& t = in.triangles()[hit.triangle];
      const auto& p = in.vertices();
      const Vec3 w = barycentric(hit.point, p[t[0]], p[t[1]], p[t[2]]);
      values.resize(attributes.vertex.size());
      for (std::size_t k = 0; k < attributes.vertex.size(); ++k) {
        const auto& a = attributes.vertex[k].values;
        values[k] = w[0] * a[(*to_original)[t[0]]] + w[1] * a[(*to_original)[t[1]]] + w[2] * a[(*to_original)[t[2]]];
      }
    }
    for (std::size_t k = 0; k < values.size(); ++k) out.vertex[k].values[v] = values[k];
  };
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
    const OpenMesh::VertexHandle vh(static_cast<int>(v));
    if (simplified.has_vertex_status() && simplified.status(vh).deleted()) return;
    const std::uint32_t o = origin[v];
    const Vec3& p = simplified.point(vh);
    if (p == original.point(OpenMesh::VertexHandle(static_cast<int>(o)))) {  // never moved: its own values
      for (std::size_t k = 0; k < attributes.vertex.size(); ++k) out.vertex[k].values[v] = attributes.vertex[k].values[o];
      return;
    }
    const SurfacePoint hit = index.closest(p);
    if (hit.triangle == UINT32_MAX) return;
    if (!chart.empty() && chart[index.triangles()[hit.triangle][0]] != chart[o]) {
      elsewhere[v] = 1;
      return;
    }
    take(v, index, hit, nullptr);
  });
  std::map<std::uint32_t, std::vector<std::size_t>> by_chart;
  for (std::size_t v = 0; v < n; ++v)
    if (elsewhere[v]) by_chart[chart[origin[v]]].push_back(v);
  for (const auto& entry : by_chart) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in the lambda below.
    const auto& c = entry.first;
    const auto& vertices = entry.second;
    std::vector<std::uint32_t> to_original, local(index.vertices().size(), UINT32_MAX);
    std::vector<Vec3> points;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    for (const auto& t : index.triangles()) {
      if (chart[t[0]] != c) continue;
      std::array<std::uint32_t, 3> lt{};
      for (int k = 0; k < 3; ++k) {
        if (local[t[k]] == UINT32_MAX) {
          local[t[k]] = static_cast<std::uint32_t>(points.size());
          points.push_back(index.vertices()[t[k]]);
          to_original.push_back(t[k]);
        }
        lt[k] = local[t[k]];
      }
      triangles.push_back(lt);
    }
    const SurfaceIndex chart_index(std::move(points), std::move(triangles));
    tbb::parallel_for(std::size_t(0), vertices.size(), [&](std::size_t i) {
      const std::size_t v = vertices[i];
      const SurfacePoint hit = chart_index.closest(simplified.point(OpenMesh::VertexHandle(static_cast<int>(v))));
      if (hit.triangle != UINT32_MAX) take(v, chart_index, hit, &to_original);
    });
  }

  finish_attributes(simplified, options, &out);
  return out;
}

}  // namespace meshsimp
