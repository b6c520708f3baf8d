// SPDX-License-Identifier: Apache-2.0
// Whether two triangles cross: an edge of one passes through the other's
// interior. Triangles that share an edge (two corners) never count; a
// shared corner counts only when the faces cross away from it. Used by
// `meshsimp check` (audit/mesh_check.h) and the engine's
// --no-self-intersections rule (local_simplify/simplify.h), so both agree.
#pragma once

#include "mesh/triangle_mesh.h"

namespace meshsimp {

// shared[k] = index in b of a's corner k, or -1.
bool triangles_intersect(const Vec3 a[3], const Vec3 b[3], const int shared[3]);

}  // namespace meshsimp
