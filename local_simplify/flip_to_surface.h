// SPDX-License-Identifier: Apache-2.0
// Edge flips toward the original surface: with the vertices where they are,
// each interior edge is flipped when the two faces across its other diagonal
// lie closer to the original, both directions (Hoppe et al. 1993, "Mesh
// optimization": the swap step of E_dist), i.e. when
//
//   sum over the two faces' lattice samples   area_share * d^2 (to the original)
// + sum over the original points attributed to the two faces  weight * d^2
//
// falls. The same two terms as fit_to_surface.h, so the fitting pass after it
// starts from a lower energy. An original point keeps the nearer of the two
// new faces (it may be nearer still to a neighbour: the count is an upper
// bound, so a flip is only taken when it surely helps).
//
// Validity: a flip is refused when OpenMesh's is_flip_ok fails, when a new
// face turns by more than max_normal_angle_deg against either old face or is
// degenerate, or when any of the four vertices is frozen. Deterministic: edges
// in index order, each pass sequential.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

class SurfaceIndex;

struct FlipOptions {
  int passes = 2;  // sweeps over all edges; a sweep that flips nothing ends early
  int level = 2;   // forward samples per face: the 1:4 lattice of this level
  double max_normal_angle_deg = 60;
  std::vector<std::uint8_t> frozen;  // by vertex index; empty or n_vertices()
};

struct FlipResult {
  std::size_t flips = 0;
  double energy_before = 0, energy_after = 0;
};

// `mesh` must hold no deleted elements; its face and vertex handles stay valid.
FlipResult flip_to_surface(TriMesh& mesh, const SurfaceIndex& original, const std::vector<Vec3>& reverse_points,
                           const std::vector<double>& reverse_weights, const FlipOptions& options);

}  // namespace meshsimp
