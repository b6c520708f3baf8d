// SPDX-License-Identifier: Apache-2.0
// Where the vertex left by a collapse goes (simplify.h, "Placement"): the
// optimum of the edge's summed quadric (Garland-Heckbert; Lindstrom's SVD
// fallback when it is rank-deficient), or the kept endpoint when the rules
// pin it; optionally refined by the thesis's volume-based iterations, which
// the distance costs try as a second candidate (surface_cost.h).
#pragma once

#include <vector>

#include "local_simplify/collapse_kernel.h"
#include "local_simplify/face_lattice.h"
#include "local_simplify/quadric.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

class SurfaceIndex;

// Per vertex: area-weighted face planes (a third of each face's area to each
// corner) plus, with boundary_weight > 0, constraint planes through each
// boundary edge, perpendicular to its face, weighted by boundary_weight times
// the squared edge length (Garland-Heckbert 1997, 6.2).
std::vector<Quadric> vertex_quadrics(const TriMesh& mesh, double boundary_weight);

// The new position of edge a-b: a or b when that end must stay (keep_a,
// keep_b), else the minimizer of their summed quadric nearest the midpoint.
Vec3 collapse_position(const TriMesh& mesh, const std::vector<Quadric>& quadrics, TriMesh::VertexHandle a,
                       TriMesh::VertexHandle b, bool keep_a, bool keep_b);

// Thesis eq. 4.33-4.34, `iterations` times: move p by the average of the
// vectors from the post-kernel's lattice samples to their closest original
// points, each weighted by its area share and by its barycentric weight
// toward p (the shape function). vertex_d2: the corners' squared distances
// to the original (search bounds).
Vec3 refine_position(const TriMesh& mesh, const SurfaceIndex& original, const FaceLattice& lattice,
                     const std::vector<PostFace>& post, const std::vector<double>& vertex_d2, int iterations, Vec3 p);

}  // namespace meshsimp
