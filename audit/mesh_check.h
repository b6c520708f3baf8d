// SPDX-License-Identifier: Apache-2.0
// Output audit (`meshsimp check`): topology and geometry defects of a
// triangle soup as written in a file, i.e. before read_mesh reorients faces or
// cuts non-manifold edges apart (see read_triangle_soup).
//
// Topology is by vertex index (two vertices at the same position are not
// joined). Definitions:
//   non-manifold edge    an undirected edge used by more than two triangles;
//   non-manifold vertex  a vertex whose triangles form more than one fan
//                        (triangles around it joined across edges through it);
//   inconsistent edge    an edge with exactly two triangles that walk it in the
//                        same direction (orientation flips across it);
//   boundary loops       connected components of the boundary-edge graph;
//   components           triangles joined across edges (vertex contact does not join);
//   degenerate           area <= 1e-12 * squared bbox diagonal (as `info`);
//   flipped (reference)  a triangle whose normal disagrees (negative dot) with
//                        the normal of the closest reference triangle at a
//                        majority of 4 interior points (centroid and three
//                        points halfway from it to the corners);
//   self-intersection    two triangles sharing no edge whose interiors cross
//                        (an edge of one passes through the other, away from
//                        a shared vertex); coplanar overlaps are not counted.
//                        Candidates come from a uniform grid over the
//                        triangles' boxes; each test is in double precision.
#pragma once

#include "distance/triangle_intersect.h"  // triangles_intersect, the pair test it counts

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "mesh/io/mesh_io.h"

namespace meshsimp {

class SurfaceIndex;

struct CheckOptions {
  bool self_intersections = true;
  std::size_t max_listed = 20;  // at most this many example pairs/faces kept in the result
};

struct CheckResult {
  std::size_t vertices = 0, faces = 0, edges = 0;  // referenced vertices only
  std::size_t boundary_edges = 0, boundary_loops = 0;
  std::size_t nonmanifold_edges = 0, nonmanifold_vertices = 0, inconsistent_edges = 0;
  std::size_t components = 0, degenerate_faces = 0, unreferenced_vertices = 0;
  bool reference_checked = false;
  std::size_t flipped_faces = 0;
  bool self_intersections_checked = false;
  std::size_t self_intersecting_pairs = 0, self_intersecting_faces = 0;
  std::vector<std::size_t> flipped_examples;                               // triangle indices
  std::vector<std::pair<std::size_t, std::size_t>> intersection_examples;  // triangle index pairs
};

// `reference` (optional): the closest-point index of the surface the faces
// should agree with (the simplifier's input).
CheckResult check_mesh(const TriangleSoup& soup, const SurfaceIndex* reference = nullptr,
                       const CheckOptions& options = {});


}  // namespace meshsimp
