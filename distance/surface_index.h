// SPDX-License-Identifier: Apache-2.0
// A static closest-point index over a fixed triangle surface: Embree's BVH
// (rtcPointQuery) for the search, exact double-precision point-triangle
// distances in the callback. Built once over the ORIGINAL mesh; the simplifier
// and the measurer only query it. Queries are thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct SurfacePoint {
  double distance2 = std::numeric_limits<double>::infinity();
  Vec3 point{0, 0, 0};
  std::uint32_t triangle = UINT32_MAX;  // index into the triangles the index was built from
};

// How much the tree build may spend: `queried_often` (Embree's high
// quality, the default) for an index queried millions of times, `rebuilt_often`
// (medium) for one built at every refresh of a changing mesh, where the build
// costs more than the better tree saves. The answers are the same either way
// (closest point, ties to the lowest triangle index).
enum class IndexBuild { queried_often, rebuilt_often };

class SurfaceIndex {
 public:
  // Indexes the non-deleted faces of `mesh`, in face-index order.
  explicit SurfaceIndex(const TriMesh& mesh, IndexBuild build = IndexBuild::queried_often);
  SurfaceIndex(std::vector<Vec3> vertices, std::vector<std::array<std::uint32_t, 3>> triangles,
               IndexBuild build = IndexBuild::queried_often);
  ~SurfaceIndex();
  SurfaceIndex(const SurfaceIndex&) = delete;
  SurfaceIndex& operator=(const SurfaceIndex&) = delete;

  // Closest point of the surface to p. `radius_hint`, when finite, must be an
  // upper bound of the true distance (a known point of the surface at most that
  // far from p); it prunes the search. Ties go to the lowest triangle index.
  SurfacePoint closest(const Vec3& p, double radius_hint = std::numeric_limits<double>::infinity()) const;

  std::size_t triangle_count() const;
  // Unit normal of an indexed triangle (zero for a degenerate one).
  const Vec3& unit_normal(std::uint32_t triangle) const;
  const std::vector<Vec3>& vertices() const;
  const std::vector<std::array<std::uint32_t, 3>>& triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace meshsimp
