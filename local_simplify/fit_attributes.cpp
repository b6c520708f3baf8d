// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/fit_attributes.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <map>

#include "distance/transfer_attributes.h"

namespace meshsimp {

const double kFitRule[3][3] = {{2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}};

namespace {

double area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * OpenMesh::cross(b - a, c - a).norm(); }

}  // namespace

namespace {

// Colours and scalars (normals are renormalised, texture coordinates keep the closest point's).
std::vector<int> colours_and_scalars(const MeshAttributes& attributes) {
  std::vector<int> out;
  for (std::size_t k = 0; k < attributes.vertex.size(); ++k) {
    const AttributeRole r = attributes.vertex[k].role;
    if (r != AttributeRole::normal_x && r != AttributeRole::normal_y && r != AttributeRole::normal_z &&
        r != AttributeRole::tex_u && r != AttributeRole::tex_v)
      out.push_back(static_cast<int>(k));
  }
  return out;
}

}  // namespace

std::vector<int> fitted_properties(const MeshAttributes& attributes) { return colours_and_scalars(attributes); }

FitUnknowns fit_unknowns(const TriMesh& mesh, const MeshAttributes& carried) {
  FitUnknowns u;
  const std::size_t n = mesh.n_vertices();
  u.of_vertex.resize(n);
  std::map<std::uint32_t, std::uint32_t> of_position;
  for (std::uint32_t v = 0; v < n; ++v) {
    std::uint32_t x = static_cast<std::uint32_t>(u.first.size());
    if (carried.cut()) x = of_position.try_emplace(carried.position[v], x).first->second;
    u.of_vertex[v] = x;
    if (x == u.first.size()) u.first.push_back(v);
  }
  for (const auto& t : live_triangles(mesh)) {
    const std::array<std::uint32_t, 3> x{u.of_vertex[t[0]], u.of_vertex[t[1]], u.of_vertex[t[2]]};
    if (x[0] == x[1] || x[1] == x[2] || x[2] == x[0]) continue;
    u.triangles.push_back(x);
    u.vertex_triangles.push_back(t);
  }
  return u;
}

void solve_fit(const AttributeFit& fit, const FitUnknowns& u, MeshAttributes* carried) {
  if (u.first.size() == u.of_vertex.size()) {  // one unknown per vertex (first[v] == v)
    fit.solve(carried);
    return;
  }
  MeshAttributes joined;
  joined.vertex = carried->vertex;
  for (const int k : fit.properties()) {
    std::vector<double>& values = joined.vertex[k].values;
    values.resize(u.first.size());
    for (std::size_t x = 0; x < u.first.size(); ++x) values[x] = carried->vertex[k].values[u.first[x]];
  }
  fit.solve(&joined);
  for (const int k : fit.properties())
    for (std::size_t v = 0; v < u.of_vertex.size(); ++v)
      carried->vertex[k].values[v] = joined.vertex[k].values[u.of_vertex[v]];
}

std::vector<std::array<std::uint32_t, 3>> live_triangles(const TriMesh& mesh) {
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const auto face : mesh.faces()) {
    if (mesh.has_face_status() && mesh.status(face).deleted()) continue;
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (const auto v : mesh.fv_range(face)) t[k++] = static_cast<std::uint32_t>(v.idx());
    out.push_back(t);
  }
  return out;
}

AttributeFit::AttributeFit(std::size_t n, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                           std::vector<int> properties)
    : n_(n), properties_(std::move(properties)) {
  std::vector<std::vector<std::uint32_t>> rows(n);
  for (std::uint32_t v = 0; v < n; ++v) rows[v].push_back(v);
  for (const auto& t : triangles)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (a != b) rows[t[a]].push_back(t[b]);
  start_.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) {
    std::sort(rows[v].begin(), rows[v].end());
    rows[v].erase(std::unique(rows[v].begin(), rows[v].end()), rows[v].end());
    start_[v + 1] = start_[v] + rows[v].size();
    column_.insert(column_.end(), rows[v].begin(), rows[v].end());
  }
  value_.assign(column_.size(), 0);
  rhs_.assign(n * properties_.size(), 0);
  share_.assign(n, 0);
  range_.assign(properties_.size(), {HUGE_VAL, -HUGE_VAL});
}

void AttributeFit::add(const std::array<std::uint32_t, 3>& t, const Vec3& w, const double* target, double weight) {
  const std::size_t m = properties_.size();
  for (int a = 0; a < 3; ++a) {
    share_[t[a]] += weight * w[a];
    const auto first = column_.begin() + static_cast<std::ptrdiff_t>(start_[t[a]]);
    const auto last = column_.begin() + static_cast<std::ptrdiff_t>(start_[t[a] + 1]);
    for (int b = 0; b < 3; ++b)
      value_[static_cast<std::size_t>(std::lower_bound(first, last, t[b]) - column_.begin())] += weight * w[a] * w[b];
    for (std::size_t q = 0; q < m; ++q) rhs_[t[a] * m + q] += weight * w[a] * target[q];
  }
  for (std::size_t q = 0; q < m; ++q)
    range_[q] = {std::min(range_[q].first, target[q]), std::max(range_[q].second, target[q])};
}

void AttributeFit::solve(MeshAttributes* carried) const {
  const std::size_t m = properties_.size();
  if (m == 0 || n_ == 0) return;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(column_.size());
  Eigen::MatrixXd rhs(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(m));
  for (std::size_t v = 0; v < n_; ++v) {
    // The prior: the closest-point values, weighted 1e-3 of the vertex's share
    // (a vertex no point reaches keeps its value).
    const double prior = share_[v] > 0 ? 1e-3 * share_[v] : 1.0;
    for (std::size_t i = start_[v]; i < start_[v + 1]; ++i)
      entries.emplace_back(static_cast<int>(v), static_cast<int>(column_[i]),
                           value_[i] + (column_[i] == v ? prior : 0.0));
    for (std::size_t q = 0; q < m; ++q)
      rhs(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(q)) =
          rhs_[v * m + q] + prior * carried->vertex[properties_[q]].values[v];
  }
  Eigen::SparseMatrix<double> matrix(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_));
  matrix.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(matrix);
  if (solver.info() != Eigen::Success) return;  // keep the closest-point values
  const Eigen::MatrixXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success) return;
  for (std::size_t q = 0; q < m; ++q) {
    VertexProperty& p = carried->vertex[properties_[q]];
    // A least-squares fit overshoots near sharp changes; the targets' range
    // (values of the original) bounds it.
    const auto [lo, hi] = range_[q];
    for (std::size_t v = 0; v < n_; ++v) {
      const double x_v = x(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(q));
      p.values[v] = clamp_to_type(p.type, lo <= hi ? std::clamp(x_v, lo, hi) : x_v);
    }
  }
}

void fit_attributes(const TriMesh& original, const MeshAttributes& attributes, const SurfaceIndex& original_index,
                    const TriMesh& simplified, MeshAttributes* carried) {
  const std::vector<int> properties = fitted_properties(attributes);
  if (properties.empty()) return;
  // A cut mesh: one unknown per position, the colour fitted on the joined
  // surface, continuous across seams as the original's per-position one is.
  const FitUnknowns u = fit_unknowns(simplified, *carried);
  const std::vector<std::array<std::uint32_t, 3>>& triangles = u.triangles;
  if (triangles.empty()) return;
  std::vector<Vec3> points;
  for (const std::uint32_t v : u.first) points.push_back(simplified.point(TriMesh::VertexHandle(static_cast<int>(v))));
  const std::size_t m = properties.size();
  AttributeFit fit(u.first.size(), triangles, properties);
  const SurfaceIndex out_index(points, triangles);
  std::vector<double> target(m), values;
  // Original -> output.
  const auto& ov = original_index.vertices();
  for (const auto& t : original_index.triangles()) {
    const double weight = area(ov[t[0]], ov[t[1]], ov[t[2]]) / 3;
    if (!(weight > 0)) continue;
    for (const auto& r : kFitRule) {
      const Vec3 p = r[0] * ov[t[0]] + r[1] * ov[t[1]] + r[2] * ov[t[2]];
      for (std::size_t q = 0; q < m; ++q) {
        const auto& a = attributes.vertex[properties[q]].values;
        target[q] = r[0] * a[t[0]] + r[1] * a[t[1]] + r[2] * a[t[2]];
      }
      const SurfacePoint hit = out_index.closest(p);
      if (hit.triangle == UINT32_MAX) continue;
      const auto& s = triangles[hit.triangle];
      fit.add(s, barycentric(hit.point, points[s[0]], points[s[1]], points[s[2]]), target.data(), weight);
    }
  }
  // Output -> original.
  for (const auto& s : triangles) {
    const double weight = area(points[s[0]], points[s[1]], points[s[2]]) / 3;
    if (!(weight > 0)) continue;
    for (const auto& r : kFitRule) {
      const Vec3 q = r[0] * points[s[0]] + r[1] * points[s[1]] + r[2] * points[s[2]];
      const SurfacePoint hit = original_index.closest(q);
      if (hit.triangle == UINT32_MAX) continue;
      interpolate_attributes(original_index, attributes, hit.triangle, hit.point, &values);
      for (std::size_t k = 0; k < m; ++k) target[k] = values[properties[k]];
      fit.add(s, Vec3(r[0], r[1], r[2]), target.data(), weight);
    }
  }
  solve_fit(fit, u, carried);
  (void)original;
}

}  // namespace meshsimp
