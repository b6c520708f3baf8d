// SPDX-License-Identifier: Apache-2.0
#include "mesh/bounding_box.h"

namespace meshsimp {

BoundingBox bounding_box(const TriMesh& mesh) {
  BoundingBox box;
  for (const auto vh : mesh.vertices()) box.add(mesh.point(vh));
  return box;
}

}  // namespace meshsimp
