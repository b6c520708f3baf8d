// SPDX-License-Identifier: Apache-2.0
// The engine's fitting pass: rounds of edge flips (local_simplify/
// flip_to_surface.h) then a least-squares fit of the vertices
// (local_simplify/fit_to_surface.h) toward an original surface, with a set
// of vertices frozen. Simplifier::fit (local_simplify/simplify.cpp) runs it
// on the simplified mesh after the last collapse; out of core,
// replay_region (region/region_simplify.h) runs it on each replayed region,
// its border frozen (the neighbouring pieces meet it vertex for vertex), the
// forward samples measured against the region's own faces plus its halo,
// the reverse samples taken from its own original faces.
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

struct FittingPassOptions {
  int iterations = 0;   // SimplifyOptions::fit_iterations; 0 = no fit
  int flip_rounds = 3;  // SimplifyOptions::flip_rounds
  double quartic = 2;   // SimplifyOptions::fit_quartic
};

struct FittingPassResult {
  std::size_t flips = 0, reverse_samples = 0;
};

// `mesh` garbage-collected; `frozen` by vertex index (empty: none frozen);
// `original_points` / `original_triangles` the original surface the reverse
// samples come from (points no triangle uses are skipped) and whose face
// count sets the lattice level; `reference` what the forward samples
// measure against.
FittingPassResult fitting_pass(TriMesh& mesh, std::vector<std::uint8_t> frozen, const SurfaceIndex& reference,
                               const std::vector<Vec3>& original_points,
                               const std::vector<std::array<std::uint32_t, 3>>& original_triangles,
                               const FittingPassOptions& options);

}  // namespace meshsimp
