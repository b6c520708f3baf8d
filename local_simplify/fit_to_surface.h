// SPDX-License-Identifier: Apache-2.0
// Final fitting pass: moves the vertices of a simplified mesh to minimise its
// two-sided squared distance to the original surface (Hoppe et al. 1993,
// "Mesh optimization", E_dist + E_spring, with the connectivity fixed).
//
//   E(V) = sum over forward samples s (lattice points of the simplified faces)
//            area_share(s) * |p_s(V) - closest original point of p_s|^2
//        + sum over reverse samples o (points of the original surface)
//            weight(o) * |x_o - closest point of x_o on the simplified mesh|^2
//        + spring * sum over edges |v_i - v_j|^2
//
// With the closest points held fixed (each sample keeps its face and
// barycentric coordinates) E is quadratic in V; one iteration re-finds the
// closest points and solves the sparse normal equations exactly (one matrix,
// three right-hand sides). The two terms are Metro's two directions: the
// forward term is the simplified-to-original RMS integral, the reverse term
// the original-to-simplified one.
//
// Validity: after a solve, a vertex whose move would turn one of its faces by
// more than max_normal_angle_deg (against the face as it was before the pass)
// or make it degenerate keeps its old position; this repeats until no face
// is invalid. Frozen vertices never move. Deterministic: every sum is taken
// in a fixed order and the factorisation is sequential.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

class SurfaceIndex;

struct FitOptions {
  int iterations = 2;  // closest-point refreshes, each followed by one solve
  // The pass ends early when a solve lowered the energy by less than this
  // fraction: later solves gain less still (each costs a closest-point
  // refresh of every sample), and at 10% targets most passes converge in 3-4.
  double min_gain = 0.01;
  // Forward samples per face: the 1:4 lattice of this level (level 2 = 15
  // points), chosen by the caller from the original-to-simplified face ratio.
  int level = 2;
  // Spring weight relative to the mean sample weight per vertex: small, it
  // only keeps the system well posed where samples are few. At 1e-3 it
  // already outweighed the distance gain (horse at 2%: the second solve
  // raised the distance energy); 1e-4 lets it fall every iteration.
  double relative_spring = 1e-4;
  // Weight of a residual's component across its distance direction (the
  // normal of point-to-plane fitting; 1 = point to point). Point to point
  // lets a vertex slide only as far as its samples' closest points moved, so
  // it converges slowly; 0 leaves sliding unconstrained. Horse at 2%, 4
  // iterations: energy -25% at 1, -31% at 0.1, -33% at 0.03.
  double tangential_weight = 0.03;
  // Weight of a quartic term: E_dist sums w (d^2 + q d^4) with q = quartic_weight
  // / (the weighted mean d^2 at the pass's start), each solve minimising a
  // quadratic model of it (the gradient's weight w (1 + 2 q d^2), a larger
  // curvature along the residual: fit_to_surface.cpp, reweight). The largest distances then weigh
  // most, so the fit pulls in the Hausdorff distance, which plain least
  // squares leaves to a few samples. 0 = Hoppe's E_dist.
  double quartic_weight = 0;
  double max_normal_angle_deg = 60;
  std::vector<std::uint8_t> frozen;  // by vertex index; empty or n_vertices()
};

struct FitResult {
  double energy_before = 0, energy_after = 0;  // E without the spring term (with the quartic term)
  std::size_t vertices_moved = 0;
  std::size_t vertices_held = 0;  // solved position refused by the validity rule
  int iterations = 0;             // solves kept (a solve that raised the energy ends the pass)
  int refreshes = 0;              // closest-point refreshes: the pass's cost (a step taken back costs one too)
};

// `reverse_points` and `reverse_weights` sample the original surface (e.g. its
// vertices with a third of their faces' area). `mesh` must hold no deleted
// elements (garbage-collected).
FitResult fit_to_surface(TriMesh& mesh, const SurfaceIndex& original, const std::vector<Vec3>& reverse_points,
                         const std::vector<double>& reverse_weights, const FitOptions& options);

}  // namespace meshsimp
