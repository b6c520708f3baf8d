// SPDX-License-Identifier: Apache-2.0
// Colours and scalars of a simplified mesh fitted to the original's by least
// squares (Hoppe 1996, Progressive meshes, section 4: scalar attributes
// solved for the vertices with the geometry fixed). What `meshsimp measure
// --attributes` measures is the two-sided colour error: at points of each
// surface, its own interpolated colour against the other surface's at the
// closest point. Both directions are linear in the output's vertex values:
//   original -> output: a point p of the original with value a(p) projects
//     to the output's closest point, where the value is the barycentric
//     combination of its triangle's corner unknowns;
//   output -> original: a point q of the output (the same combination of its
//     corners) against the original's value at q's closest point.
// Each face of both surfaces gives three points (the 3-point rule, exact for
// quadratic fields), weighted by area / 3. The values the closest-point
// transfer gave are the start and a weak prior (weight 1e-3 of each vertex's
// share), which keeps the system definite where no point lands; the values are
// kept within the range of the original's (a fit overshoots at sharp changes). A closest-point
// sample of a detailed colour field (a baked texture, a scan's albedo) keeps
// one sample's noise; the fit keeps the mean over the area the vertex stands
// for, which is what the measured error rewards.
//
// Only colour and scalar properties (normals are renormalised, texture
// coordinates stay the closest point's). A mesh cut at texture wedges is
// fitted with one unknown per position, on the joined surface: the writers
// join a position's copies into one vertex with one colour. Deterministic (assembly in face order, a direct solve). Memory:
// the output's edges (the normal equations' pattern), not the original's.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

// The properties the fit solves for: colours and scalars.
std::vector<int> fitted_properties(const MeshAttributes& attributes);

// The 3-point rule (barycentric weights of each point, weight area / 3 each).
extern const double kFitRule[3][3];

// The normal equations over the output's vertices for `properties`.
class AttributeFit {
 public:
  // `triangles`: the output's faces (vertex handle indices), `n` its vertex count.
  AttributeFit(std::size_t n, const std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<int> properties);
  // A point of weight `weight` whose value is sum_j w[j] x[t[j]]; `target[q]`
  // is property properties[q]'s value there should be.
  void add(const std::array<std::uint32_t, 3>& t, const Vec3& w, const double* target, double weight);
  // Solves with the prior (`carried`'s current values), writes the values
  // into `carried`, clamped to their types. Keeps them when the solve fails.
  void solve(MeshAttributes* carried) const;
  const std::vector<int>& properties() const { return properties_; }

 private:
  std::size_t n_;
  std::vector<int> properties_;
  std::vector<std::size_t> start_;     // CSR row starts
  std::vector<std::uint32_t> column_;  // sorted per row, the vertex itself included
  std::vector<double> value_, rhs_, share_;
  std::vector<std::pair<double, double>> range_;  // per property: the targets' smallest and largest value
};

// The fit's unknowns: one per vertex of the output, or for a cut mesh one
// per position (the writers join a position's copies into one vertex with
// one colour; the copies stand at one point).
struct FitUnknowns {
  std::vector<std::uint32_t> of_vertex;  // per output vertex
  std::vector<std::uint32_t> first;      // per unknown: its first vertex
  // The output's live faces over the unknowns, and the same faces over its
  // vertices (a face two of whose corners are one position is left out).
  std::vector<std::array<std::uint32_t, 3>> triangles, vertex_triangles;
};
FitUnknowns fit_unknowns(const TriMesh& mesh, const MeshAttributes& carried);
// fit (over u's unknowns) solved into `carried`, every copy of a position
// given its position's values; the prior is each unknown's first vertex's.
void solve_fit(const AttributeFit& fit, const FitUnknowns& u, MeshAttributes* carried);

// In core: both directions against `original` (index SurfaceIndex(original)),
// `carried` (the closest-point values) refitted in place.
void fit_attributes(const TriMesh& original, const MeshAttributes& attributes, const SurfaceIndex& original_index,
                    const TriMesh& simplified, MeshAttributes* carried);

// The output's live faces as vertex handle indices.
std::vector<std::array<std::uint32_t, 3>> live_triangles(const TriMesh& mesh);

}  // namespace meshsimp
