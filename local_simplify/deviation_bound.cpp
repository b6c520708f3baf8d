// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/deviation_bound.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "distance/point_triangle.h"
#include "distance/surface_index.h"

namespace meshsimp {

namespace {

// Split depths: a created face is usually far larger than the original's
// triangles (deeper), an original triangle smaller than E (shallower). A
// triangle not proved at its depth is refused.
constexpr int kForwardDepth = 7;
constexpr int kReverseDepth = 5;

double longest_edge(const DeviationBound::Triangle& t) {
  return std::sqrt(std::max({(t[1] - t[0]).sqrnorm(), (t[2] - t[1]).sqrnorm(), (t[0] - t[2]).sqrnorm()}));
}

std::array<DeviationBound::Triangle, 4> split(const DeviationBound::Triangle& t) {
  const Vec3 m01 = 0.5 * (t[0] + t[1]), m12 = 0.5 * (t[1] + t[2]), m20 = 0.5 * (t[2] + t[0]);
  return {{{t[0], m01, m20}, {m01, t[1], m12}, {m20, m12, t[2]}, {m01, m12, m20}}};
}

double distance_to(const Vec3& p, const SurfaceIndex& index, std::uint32_t triangle) {
  const auto& tri = index.triangles()[triangle];
  const auto& v = index.vertices();
  return std::sqrt(closest_point_on_triangle(p, v[tri[0]], v[tri[1]], v[tri[2]]).distance2);
}

struct Corner {
  double distance;
  std::uint32_t triangle;
};

// Whether every point of t is within `bound` of the original.
bool forward_ok(const SurfaceIndex& original, double bound, const DeviationBound::Triangle& t,
                const std::array<Corner, 3>& c, int depth) {
  for (const Corner& k : c)
    if (!(k.distance <= bound)) return false;  // a point of S is out
  for (int i = 0; i < 3; ++i) {               // one original triangle near all three corners (convexity)
    bool all = true;
    for (int j = 0; j < 3 && all; ++j)
      all = j == i || c[j].triangle == c[i].triangle || distance_to(t[j], original, c[i].triangle) <= bound;
    if (all) return true;
  }
  const double worst = std::max({c[0].distance, c[1].distance, c[2].distance});
  if (worst + 2.0 / 3.0 * longest_edge(t) <= bound) return true;  // Lipschitz
  if (depth == kForwardDepth) return false;
  auto query = [&](const Vec3& m, int i, int j) {
    const double hint = std::min((m - t[i]).norm() + c[i].distance, (m - t[j]).norm() + c[j].distance);
    const SurfacePoint q = original.closest(m, hint * (1 + 1e-9) + 1e-300);
    return Corner{std::sqrt(q.distance2), q.triangle};
  };
  const Corner m01 = query(0.5 * (t[0] + t[1]), 0, 1), m12 = query(0.5 * (t[1] + t[2]), 1, 2),
               m20 = query(0.5 * (t[2] + t[0]), 2, 0);
  const auto parts = split(t);
  return forward_ok(original, bound, parts[0], {c[0], m01, m20}, depth + 1) &&
         forward_ok(original, bound, parts[1], {m01, c[1], m12}, depth + 1) &&
         forward_ok(original, bound, parts[2], {m20, m12, c[2]}, depth + 1) &&
         forward_ok(original, bound, parts[3], {m01, m12, m20}, depth + 1);
}

// Whether every point of y is within `bound` of the candidate faces; adds the
// faces the proof used to `used` (indices into `faces`).
bool reverse_ok(const std::vector<DeviationBound::Face>& faces, double bound, const DeviationBound::Triangle& y,
                int depth, std::vector<std::uint32_t>& used) {
  const std::size_t n = faces.size();
  thread_local std::vector<double> d;
  d.resize(3 * n);
  std::array<double, 3> nearest{INFINITY, INFINITY, INFINITY};
  std::array<std::uint32_t, 3> nearest_face{0, 0, 0};
  for (std::size_t f = 0; f < n; ++f) {
    const auto& t = faces[f].second;
    for (int i = 0; i < 3; ++i) {
      d[3 * f + i] = std::sqrt(closest_point_on_triangle(y[i], t[0], t[1], t[2]).distance2);
      if (d[3 * f + i] < nearest[i]) nearest[i] = d[3 * f + i], nearest_face[i] = static_cast<std::uint32_t>(f);
    }
  }
  for (int i = 0; i < 3; ++i)
    if (!(nearest[i] <= bound)) return false;  // a point of O is out (of these faces' reach)
  for (std::size_t f = 0; f < n; ++f)
    if (d[3 * f] <= bound && d[3 * f + 1] <= bound && d[3 * f + 2] <= bound) {
      used.push_back(static_cast<std::uint32_t>(f));
      return true;
    }
  if (std::max({nearest[0], nearest[1], nearest[2]}) + 2.0 / 3.0 * longest_edge(y) <= bound) {
    used.insert(used.end(), nearest_face.begin(), nearest_face.end());
    return true;
  }
  if (depth == kReverseDepth) return false;
  for (const auto& part : split(y))
    if (!reverse_ok(faces, bound, part, depth + 1, used)) return false;
  return true;
}

}  // namespace

DeviationBound::DeviationBound(const SurfaceIndex& original, double bound)
    : original_(original), bound_(bound), certified_by_(original.triangle_count()), certifies_(original.triangle_count()) {
  for (std::uint32_t i = 0; i < certified_by_.size(); ++i) certified_by_[i] = {i}, certifies_[i] = {i};
}

bool DeviationBound::allows(const std::vector<std::uint32_t>& removed, const std::vector<Face>& added,
                            const std::vector<Face>& near) {
  pending_removed_ = removed;
  pending_.clear();
  // Forward: every created face, in parallel (a logical AND: the same answer
  // for any thread count).
  std::atomic<bool> out{false};
  tbb::parallel_for(std::size_t(0), added.size(), [&](std::size_t i) {
    if (out.load(std::memory_order_relaxed)) return;
    const Triangle& t = added[i].second;
    std::array<Corner, 3> c;
    for (int k = 0; k < 3; ++k) {
      const SurfacePoint q = original_.closest(t[k]);
      c[k] = {std::sqrt(q.distance2), q.triangle};
    }
    if (!forward_ok(original_, bound_, t, c, 0)) out = true;
  });
  if (out) return false;
  // Reverse: the original triangles whose certificate used a removed face.
  std::vector<std::uint32_t> triangles;
  for (std::uint32_t f : removed)
    for (std::uint32_t t : certifies_[f]) {
      const auto& by = certified_by_[t];
      if (std::find(by.begin(), by.end(), f) != by.end()) triangles.push_back(t);
    }
  std::sort(triangles.begin(), triangles.end());
  triangles.erase(std::unique(triangles.begin(), triangles.end()), triangles.end());
  std::vector<Face> faces(added);
  faces.insert(faces.end(), near.begin(), near.end());
  std::vector<std::vector<std::uint32_t>> used(triangles.size());
  const auto& v = original_.vertices();
  tbb::parallel_for(std::size_t(0), triangles.size(), [&](std::size_t i) {
    if (out.load(std::memory_order_relaxed)) return;
    const auto& tri = original_.triangles()[triangles[i]];
    if (!reverse_ok(faces, bound_, {v[tri[0]], v[tri[1]], v[tri[2]]}, 0, used[i])) out = true;
  });
  if (out) return false;
  pending_.reserve(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    std::vector<std::uint32_t> by;
    for (std::uint32_t k : used[i]) by.push_back(faces[k].first);
    std::sort(by.begin(), by.end());
    by.erase(std::unique(by.begin(), by.end()), by.end());
    pending_.emplace_back(triangles[i], std::move(by));
  }
  return true;
}

void DeviationBound::commit() {
  for (std::uint32_t f : pending_removed_) certifies_[f].clear();
  for (auto& [t, by] : pending_) {
    for (std::uint32_t f : by) certifies_[f].push_back(t);
    certified_by_[t] = std::move(by);
  }
  pending_removed_.clear();
  pending_.clear();
}

}  // namespace meshsimp
