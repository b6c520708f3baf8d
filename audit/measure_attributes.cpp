// SPDX-License-Identifier: Apache-2.0
#include "audit/measure_attributes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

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

OneSidedColorError one_side(const SurfaceIndex& from, const MeshAttributes& ca, const Rgb& rgb_a,
                            const SurfaceIndex& to, const MeshAttributes& cb, const Rgb& rgb_b, std::size_t samples,
                            std::uint64_t seed) {
  // Sample points (triangle, barycentric): the vertices (as corners of a
  // face using them), then area-weighted face points.
  struct Sample {
    std::uint32_t triangle;
    Vec3 w;
  };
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
  std::vector<double> error(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const auto& t = tris[points[i].triangle];
    const Vec3& w = points[i].w;
    const Vec3 p = w[0] * pos[t[0]] + w[1] * pos[t[1]] + w[2] * pos[t[2]];
    const Vec3 own = color_at(ca, rgb_a, t, w);
    const SurfacePoint hit = to.closest(p);
    const auto& tb = to.triangles()[hit.triangle];
    const auto& pb = to.vertices();
    const Vec3 other = color_at(cb, rgb_b, tb, barycentric(hit.point, pb[tb[0]], pb[tb[1]], pb[tb[2]]));
    error[i] = (own - other).norm();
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

}  // namespace

ColorError measure_color(const TriMesh& a, const MeshAttributes& colors_a, const TriMesh& b,
                         const MeshAttributes& colors_b, std::size_t samples, std::uint64_t seed) {
  const Rgb rgb_a = rgb_of(colors_a, "A"), rgb_b = rgb_of(colors_b, "B");
  const SurfaceIndex index_a(a), index_b(b);
  ColorError out;
  out.forward = one_side(index_a, colors_a, rgb_a, index_b, colors_b, rgb_b, samples, seed);
  out.backward = one_side(index_b, colors_b, rgb_b, index_a, colors_a, rgb_a, samples, seed + 1);
  out.rms = std::sqrt(0.5 * (out.forward.rms * out.forward.rms + out.backward.rms * out.backward.rms));
  out.max = std::max(out.forward.max, out.backward.max);
  return out;
}

}  // namespace meshsimp
