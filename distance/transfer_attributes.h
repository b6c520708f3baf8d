// SPDX-License-Identifier: Apache-2.0
// Per-vertex attributes through a simplification, as a post-pass: every
// output vertex takes the ORIGINAL surface's attributes at its closest point
// there, interpolated barycentrically in the closest original triangle (not
// one endpoint's values, not an average of the collapsed vertices'). Normals
// are renormalised, or recomputed from the output's faces. A vertex that
// never moved keeps its own values exactly.
//
// A cut mesh (texture wedges, mesh/attributes.h) is searched chart by chart:
// a vertex takes its values from triangles of its own connected piece of the
// cut original only, so a texture coordinate never comes from across a seam.
#pragma once

#include <cstdint>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct TransferOptions {
  bool recompute_normals = false;  // area-weighted face normals of the output instead of the original's
};

// `index` is built over `original` (SurfaceIndex(original)); `origin[v]`
// is the original vertex output vertex v descends from (the vertex that
// survived its collapses), for every vertex handle of `simplified`. Returns
// attributes indexed by `simplified`'s vertex handles.
MeshAttributes transfer_attributes(const TriMesh& original, const MeshAttributes& attributes,
                                   const SurfaceIndex& index, const TriMesh& simplified,
                                   const std::vector<std::uint32_t>& origin, const TransferOptions& options = {});

// The last step of a transfer, on attributes already indexed by
// `simplified`'s vertex handles: normals renormalised (or recomputed from
// its faces, summed over a cut mesh's copies of one position), the other
// values rounded and clamped to their types.
void finish_attributes(const TriMesh& simplified, const TransferOptions& options, MeshAttributes* attributes);

// Barycentric coordinates of p (on or near triangle a b c) in it, clamped
// into the triangle; a degenerate triangle gives its corners' mean.
Vec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The attributes at a point of triangle `triangle` of `index` (barycentric
// over its corners' values; `attributes` indexed like index.vertices()).
// values[k] is property k's value.
void interpolate_attributes(const SurfaceIndex& index, const MeshAttributes& attributes, std::uint32_t triangle,
                            const Vec3& point, std::vector<double>* values);

}  // namespace meshsimp
