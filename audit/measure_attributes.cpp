// SPDX-License-Identifier: Apache-2.0
#include "audit/measure_attributes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {

struct Rgb {
  int r, g, b;
};

Rgb rgb_of(const MeshAttributes& a, const char* which) {
  const Rgb c{a.find(AttributeRole::red), a.find(AttributeRole::green), a.find(AttributeRole::blue)};
  if (c.r < 0 || c.g < 0 || c.b < 0) throw OptionError(std::string("--attributes: mesh ") + which + " has no vertex colours");
  return c;
}

Vec3 color_at(const MeshAttributes& a, const Rgb& c, const std::array<std::uint32_t, 3>& t, const Vec3& w) {
  Vec3 out(0, 0, 0);
  const int channel[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) out[k] += w[j] * 255.0 * a.unit_color(channel[k], t[j]);
  return out;
}

Vec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = OpenMesh::dot(v0, v0), d01 = OpenMesh::dot(v0, v1), d11 = OpenMesh::dot(v1, v1);
  const double d20 = OpenMesh::dot(v2, v0), d21 = OpenMesh::dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);
  double v = std::clamp((d11 * d20 - d01 * d21) / den, 0.0, 1.0), w = std::clamp((d00 * d21 - d01 * d20) / den, 0.0, 1.0);
  if (v + w > 1) {
    const double s = v + w;
    v /= s, w /= s;
  }
  return Vec3(1 - v - w, v, w);
}

// Sample points (triangle, barycentric): the vertices (as corners of a face
// using them), then area-weighted face points.
struct Sample {
  std::uint32_t triangle;
  Vec3 w;
};

std::vector<Sample> surface_samples(const SurfaceIndex& from, std::size_t samples, std::uint64_t seed) {
  std::vector<Sample> points;
  const auto& tris = from.triangles();
  const auto& pos = from.vertices();
  std::vector<std::uint8_t> seen(pos.size(), 0);
  for (std::uint32_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (!seen[tris[t][k]]) {
        seen[tris[t][k]] = 1;
        points.push_back({t, Vec3(k == 0, k == 1, k == 2)});
      }
  if (samples == 0) samples = 10 * tris.size();
  std::vector<double> cumulative(tris.size());
  double total = 0;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    total += 0.5 * OpenMesh::cross(pos[tris[t][1]] - pos[tris[t][0]], pos[tris[t][2]] - pos[tris[t][0]]).norm();
    cumulative[t] = total;
  }
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t s = 0; s < samples && total > 0; ++s) {
    const double at = unit(random) * total;
    const std::size_t t = std::min<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin(), tris.size() - 1);
    double u = unit(random), v = unit(random);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    points.push_back({static_cast<std::uint32_t>(t), Vec3(1 - u - v, u, v)});
  }
  return points;
}

// error(own value at a sample of `from`, the other's at its closest point on
// `to`), values from value_from / value_to (triangle corners, barycentric).
template <class ValueFrom, class ValueTo, class Error>
OneSidedColorError one_side(const SurfaceIndex& from, const ValueFrom& value_from, const SurfaceIndex& to,
                            const ValueTo& value_to, const Error& error_of, std::size_t samples, std::uint64_t seed) {
  const std::vector<Sample> points = surface_samples(from, samples, seed);
  const auto& tris = from.triangles();
  const auto& pos = from.vertices();
  std::vector<double> error(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const auto& t = tris[points[i].triangle];
    const Vec3& w = points[i].w;
    const Vec3 p = w[0] * pos[t[0]] + w[1] * pos[t[1]] + w[2] * pos[t[2]];
    const Vec3 own = value_from(t, w);
    const SurfacePoint hit = to.closest(p);
    const auto& tb = to.triangles()[hit.triangle];
    const auto& pb = to.vertices();
    const Vec3 other = value_to(tb, barycentric(hit.point, pb[tb[0]], pb[tb[1]], pb[tb[2]]));
    error[i] = error_of(own, other);
  });
  OneSidedColorError out;
  double sum2 = 0;
  for (const double e : error) {
    sum2 += e * e;
    out.max = std::max(out.max, e);
  }
  out.samples = error.size();
  out.rms = error.empty() ? 0 : std::sqrt(sum2 / static_cast<double>(error.size()));
  return out;
}

// One mesh's triangles in texture space, per chart (a connected piece of the
// mesh as read: cut at texture seams and material borders), in uniform grids.
class Atlas {
 public:
  Atlas(const SurfaceIndex& mesh, const MeshAttributes& a, const char* which) : mesh_(mesh), a_(a) {
    u_ = a.find(AttributeRole::tex_u), v_ = a.find(AttributeRole::tex_v);
    if (u_ < 0 || v_ < 0) throw OptionError(std::string("--attributes: mesh ") + which + " has no texture coordinates");
    std::vector<std::uint32_t> parent(mesh.vertices().size());
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto root = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const auto& t : mesh.triangles())
      for (int k = 1; k < 3; ++k) {
        const std::uint32_t x = root(t[0]), y = root(t[k]);
        if (x != y) parent[std::max(x, y)] = std::min(x, y);
      }
    chart_.resize(mesh.triangles().size());
    std::map<std::uint32_t, std::vector<std::uint32_t>> by_chart;
    for (std::uint32_t t = 0; t < mesh.triangles().size(); ++t)
      by_chart[chart_[t] = root(mesh.triangles()[t][0])].push_back(t);
    for (auto& [m, list] : by_chart) {
      Grid& g = grids_[m];
      g.lo[0] = g.lo[1] = std::numeric_limits<double>::infinity();
      double hi[2] = {-g.lo[0], -g.lo[1]};
      for (const std::uint32_t t : list)
        for (const std::uint32_t c : mesh.triangles()[t])
          for (int k = 0; k < 2; ++k) g.lo[k] = std::min(g.lo[k], uv(c)[k]), hi[k] = std::max(hi[k], uv(c)[k]);
      g.n = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(list.size()) / 2)));
      g.cell = std::max({hi[0] - g.lo[0], hi[1] - g.lo[1], 1e-12}) / g.n;
      g.cells.resize(static_cast<std::size_t>(g.n) * g.n);
      for (const std::uint32_t t : list) {
        int lo_cell[2] = {g.n, g.n}, hi_cell[2] = {-1, -1};
        for (const std::uint32_t c : mesh.triangles()[t])
          for (int k = 0; k < 2; ++k)
            lo_cell[k] = std::min(lo_cell[k], g.at(uv(c)[k], k)), hi_cell[k] = std::max(hi_cell[k], g.at(uv(c)[k], k));
        for (int i = lo_cell[0]; i <= hi_cell[0]; ++i)
          for (int j = lo_cell[1]; j <= hi_cell[1]; ++j) g.cells[static_cast<std::size_t>(i) * g.n + j].push_back(t);
      }
    }
  }
  std::uint32_t chart(std::uint32_t triangle) const { return chart_[triangle]; }
  const SurfaceIndex& mesh() const { return mesh_; }
  Vec3 uv(std::uint32_t v) const { return Vec3(a_.vertex[u_].values[v], a_.vertex[v_].values[v], 0); }
  // The point of these charts with texture coordinate `t` nearest `p`;
  // false when they have no triangle near t. *outside: no triangle holds t,
  // so the texture points within kSlack of the nearest one stand for it.
  bool find(const std::vector<std::uint32_t>& charts, const Vec3& t, const Vec3& p, Vec3* out, bool* outside) const {
    constexpr double kSlack = 1e-3;                             // texture units: a texel of a 1024-texel map
    thread_local std::vector<std::pair<double, double>> found;  // (texture distance, 3D distance)
    thread_local std::vector<Vec3> where;
    found.clear(), where.clear();
    for (const std::uint32_t chart : charts) {
      const auto it = grids_.find(chart);
      if (it == grids_.end()) continue;
      const Grid& g = it->second;
      const int ci = g.at(t[0], 0), cj = g.at(t[1], 1);
      const std::size_t first = found.size();
      for (int ring = 0; ring <= 1; ++ring) {
        for (int i = std::max(0, ci - ring); i <= std::min(g.n - 1, ci + ring); ++i)
          for (int j = std::max(0, cj - ring); j <= std::min(g.n - 1, cj + ring); ++j) {
            if (ring == 1 && i == ci && j == cj) continue;
            for (const std::uint32_t tri : g.cells[static_cast<std::size_t>(i) * g.n + j]) {
              const auto& c = mesh_.triangles()[tri];
              const TrianglePoint q = closest_point_on_triangle(t, uv(c[0]), uv(c[1]), uv(c[2]));
              const Vec3 w = barycentric(q.point, uv(c[0]), uv(c[1]), uv(c[2]));
              const auto& x = mesh_.vertices();
              const Vec3 at = w[0] * x[c[0]] + w[1] * x[c[1]] + w[2] * x[c[2]];
              found.push_back({q.distance2 > 1e-20 ? std::sqrt(q.distance2) : 0.0, (at - p).norm()});
              where.push_back(at);
            }
          }
        bool holds = false;
        for (std::size_t k = first; k < found.size(); ++k) holds = holds || found[k].first == 0;
        if (holds) break;  // a triangle holds t: the ring around adds nothing nearer in texture space
      }
    }
    if (found.empty()) return false;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& f : found) nearest = std::min(nearest, f.first);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < found.size(); ++k)
      if (found[k].first <= (nearest == 0 ? 0 : nearest + kSlack) && found[k].second < best)
        best = found[k].second, *out = where[k];
    *outside = nearest > 0;
    return true;
  }

 private:
  struct Grid {
    double lo[2] = {0, 0}, cell = 1;
    int n = 1;
    std::vector<std::vector<std::uint32_t>> cells;
    int at(double x, int k) const { return std::clamp(static_cast<int>((x - lo[k]) / cell), 0, n - 1); }
  };
  const SurfaceIndex& mesh_;
  const MeshAttributes& a_;
  int u_ = -1, v_ = -1;
  std::map<std::uint32_t, Grid> grids_;
  std::vector<std::uint32_t> chart_;  // per triangle: its chart (a root vertex)
};

// The other surface's charts each chart of `own` shows its texture on: a
// simplification keeps every chart (collapses neither split nor join the
// pieces of the cut mesh), so each chart of `other` is matched to the chart
// of `own` most of its face centroids lie closest to (centroids: a seam
// vertex is as close to both sides). Mirrored charts sharing texture space
// are far apart, so they are never confused.
std::map<std::uint32_t, std::vector<std::uint32_t>> partners(const Atlas& own, const Atlas& other, bool own_side) {
  std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> votes;  // other chart -> own chart -> faces
  const auto& tris = other.mesh().triangles();
  const auto& x = other.mesh().vertices();
  std::vector<std::uint32_t> closest(tris.size(), UINT32_MAX);
  tbb::parallel_for(std::size_t(0), tris.size(), [&](std::size_t t) {
    const Vec3 centroid = (x[tris[t][0]] + x[tris[t][1]] + x[tris[t][2]]) / 3;
    const SurfacePoint hit = own.mesh().closest(centroid);
    if (hit.triangle != UINT32_MAX) closest[t] = own.chart(hit.triangle);
  });
  for (std::uint32_t t = 0; t < tris.size(); ++t)
    if (closest[t] != UINT32_MAX) ++votes[other.chart(t)][closest[t]];
  std::map<std::uint32_t, std::vector<std::uint32_t>> out;
  for (const auto& [theirs, tally] : votes) {
    std::uint32_t best = tally.begin()->first;
    for (const auto& [mine, n] : tally)
      if (n > tally.at(best)) best = mine;
    if (own_side)
      out[best].push_back(theirs);  // own chart -> the other's charts matched to it
    else
      out[theirs].push_back(best);  // other's chart -> own chart (the keys are the other's)
  }
  return out;
}

OneSidedTextureDeviation texture_side(const SurfaceIndex& from, const Atlas& own, const Atlas& other,
                                      const std::map<std::uint32_t, std::vector<std::uint32_t>>& charts,
                                      std::size_t samples, std::uint64_t seed) {
  const std::vector<Sample> points = surface_samples(from, samples, seed);
  const auto& tris = from.triangles();
  const auto& pos = from.vertices();
  std::vector<double> error(points.size(), -1);
  std::vector<std::uint8_t> outside(points.size(), 0);
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const auto& t = tris[points[i].triangle];
    const Vec3& w = points[i].w;
    const Vec3 p = w[0] * pos[t[0]] + w[1] * pos[t[1]] + w[2] * pos[t[2]];
    const Vec3 uv = w[0] * own.uv(t[0]) + w[1] * own.uv(t[1]) + w[2] * own.uv(t[2]);
    Vec3 at;
    bool out = false;
    const auto it = charts.find(own.chart(points[i].triangle));
    if (it != charts.end() && other.find(it->second, uv, p, &at, &out)) error[i] = (at - p).norm(), outside[i] = out;
  });
  OneSidedTextureDeviation result;
  double sum2 = 0, outside2 = 0;
  for (std::size_t i = 0; i < error.size(); ++i) {
    if (error[i] < 0) continue;  // its chart has no match, or no triangle near there, on the other surface
    ++result.samples;
    if (outside[i]) {
      ++result.outside, outside2 += error[i] * error[i];
      continue;
    }
    sum2 += error[i] * error[i];
    result.max = std::max(result.max, error[i]);
  }
  const std::size_t shown = result.samples - result.outside;
  result.rms = shown == 0 ? 0 : std::sqrt(sum2 / static_cast<double>(shown));
  result.outside_rms = result.outside == 0 ? 0 : std::sqrt(outside2 / static_cast<double>(result.outside));
  return result;
}

}  // namespace

TextureDeviation measure_texture_deviation(const TriMesh& a, const MeshAttributes& attributes_a, const TriMesh& b,
                                           const MeshAttributes& attributes_b, std::size_t samples,
                                           std::uint64_t seed) {
  const SurfaceIndex index_a(a), index_b(b);
  const Atlas atlas_a(index_a, attributes_a, "A"), atlas_b(index_b, attributes_b, "B");
  TextureDeviation out;
  // B's charts are matched to A's (each B chart to one A chart; an A chart
  // may show on several B charts).
  const auto a_to_b = partners(atlas_a, atlas_b, true), b_to_a = partners(atlas_a, atlas_b, false);
  out.forward = texture_side(index_a, atlas_a, atlas_b, a_to_b, samples, seed);
  out.backward = texture_side(index_b, atlas_b, atlas_a, b_to_a, samples, seed + 1);
  out.rms = std::sqrt(0.5 * (out.forward.rms * out.forward.rms + out.backward.rms * out.backward.rms));
  out.max = std::max(out.forward.max, out.backward.max);
  return out;
}

ColorError measure_color(const TriMesh& a, const MeshAttributes& colors_a, const TriMesh& b,
                         const MeshAttributes& colors_b, std::size_t samples, std::uint64_t seed) {
  const Rgb rgb_a = rgb_of(colors_a, "A"), rgb_b = rgb_of(colors_b, "B");
  const SurfaceIndex index_a(a), index_b(b);
  const auto at_a = [&](const std::array<std::uint32_t, 3>& t, const Vec3& w) { return color_at(colors_a, rgb_a, t, w); };
  const auto at_b = [&](const std::array<std::uint32_t, 3>& t, const Vec3& w) { return color_at(colors_b, rgb_b, t, w); };
  const auto distance = [](const Vec3& x, const Vec3& y) { return (x - y).norm(); };
  ColorError out;
  out.forward = one_side(index_a, at_a, index_b, at_b, distance, samples, seed);
  out.backward = one_side(index_b, at_b, index_a, at_a, distance, samples, seed + 1);
  out.rms = std::sqrt(0.5 * (out.forward.rms * out.forward.rms + out.backward.rms * out.backward.rms));
  out.max = std::max(out.forward.max, out.backward.max);
  return out;
}

ColorError measure_normal(const TriMesh& a, const MeshAttributes& attributes_a, const TriMesh& b,
                          const MeshAttributes& attributes_b, std::size_t samples, std::uint64_t seed) {
  const auto channels = [](const MeshAttributes& m, const char* which) {
    const std::array<int, 3> n{m.find(AttributeRole::normal_x), m.find(AttributeRole::normal_y),
                               m.find(AttributeRole::normal_z)};
    if (n[0] < 0 || n[1] < 0 || n[2] < 0) throw OptionError(std::string("--attributes: mesh ") + which + " has no normals");
    return n;
  };
  const std::array<int, 3> na = channels(attributes_a, "A"), nb = channels(attributes_b, "B");
  const auto normal_at = [](const MeshAttributes& m, const std::array<int, 3>& n) {
    return [&m, n](const std::array<std::uint32_t, 3>& t, const Vec3& w) {
      Vec3 out(0, 0, 0);
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) out[k] += w[j] * m.vertex[n[k]].values[t[j]];
      return out;
    };
  };
  // The angle between the interpolated normals (each renormalised), degrees;
  // a zero normal (opposite corners cancelling) counts as 90.
  const auto angle = [](const Vec3& x, const Vec3& y) {
    const double lx = x.norm(), ly = y.norm();
    if (!(lx > 0) || !(ly > 0)) return 90.0;
    return std::acos(std::clamp(OpenMesh::dot(x, y) / (lx * ly), -1.0, 1.0)) * 180.0 / M_PI;
  };
  const SurfaceIndex index_a(a), index_b(b);
  const auto at_a = normal_at(attributes_a, na), at_b = normal_at(attributes_b, nb);
  ColorError out;
  out.forward = one_side(index_a, at_a, index_b, at_b, angle, samples, seed);
  out.backward = one_side(index_b, at_b, index_a, at_a, angle, samples, seed + 1);
  out.rms = std::sqrt(0.5 * (out.forward.rms * out.forward.rms + out.backward.rms * out.backward.rms));
  out.max = std::max(out.forward.max, out.backward.max);
  return out;
}

}  // namespace meshsimp
