// SPDX-License-Identifier: Apache-2.0
// The in-core engine's fitting pass for a piece of a partitioned job: rounds
// of edge flips (local_simplify/flip_to_surface.h) then a least-squares fit
// of the vertices (local_simplify/fit_to_surface.h) toward an original
// surface, with a frozen border.
//
// Out of core the regions' collapses are replayed to one global threshold
// (region/region_simplify.h), so the fit can only run after the replay, on
// the replayed region: its border vertices stay frozen (the neighbouring
// pieces meet them vertex for vertex), the forward samples measure against
// the region's own faces plus its halo (the true surface on both sides of
// the border), and the reverse samples are the region's own original faces.
// The arithmetic is that of the in-core pass (Simplifier::fit in
// local_simplify/simplify.cpp): the same lattice level rule, the same
// reverse samples (vertices, plus the centroids of faces long against the
// output's), the same rounds.
//
// Deterministic: fit_to_surface and flip_to_surface are, and the samples are
// taken in the order of `original_triangles`.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

class SurfaceIndex;

struct RegionFitOptions {
  int iterations = 0;   // SimplifyOptions::fit_iterations; 0 = no fit
  int flip_rounds = 3;  // SimplifyOptions::flip_rounds
  double quartic = 2;   // SimplifyOptions::fit_quartic
};

struct RegionFitResult {
  std::size_t flips = 0, reverse_samples = 0;
};

// `mesh` garbage-collected; `frozen` by vertex index (empty: none frozen);
// `original_points` / `original_triangles` the original surface the reverse
// samples come from (points no triangle uses are skipped); `reference` what
// the forward samples measure against.
RegionFitResult fit_region_mesh(TriMesh& mesh, const std::vector<std::uint8_t>& frozen, const SurfaceIndex& reference,
                                const std::vector<Vec3>& original_points,
                                const std::vector<std::array<std::uint32_t, 3>>& original_triangles,
                                const RegionFitOptions& options);

}  // namespace meshsimp
