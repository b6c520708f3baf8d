// SPDX-License-Identifier: Apache-2.0
// Counts a user checks before and after simplifying: what `meshsimp info` prints.
#pragma once

#include <cstddef>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct MeshStats {
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t boundary_edges = 0, boundary_loops = 0;
  std::size_t nonmanifold_vertices = 0;  // vertices whose face fan is not one disc/half-disc
  std::size_t components = 0;            // face-connected components
  std::size_t degenerate_faces = 0;      // zero area (degenerate_area_limit, mesh/bounding_box.h)
  std::size_t isolated_vertices = 0;
  Vec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  double bbox_diagonal = 0;
  double area = 0;
};

MeshStats compute_stats(const TriMesh& mesh);

}  // namespace meshsimp
