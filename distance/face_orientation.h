// SPDX-License-Identifier: Apache-2.0
// Whether a face is turned against a reference surface: the rule
// `meshsimp check --reference` counts as a flipped face, and the engine's
// collapse loop, fitting pass and flips refuse to create.
#pragma once

#include <limits>

#include "distance/surface_index.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

// At more of 4 points (the centroid and the midpoints from it to each
// corner) than not, the closest reference triangle's normal points against
// the face's (a zero dot product counts for neither). A degenerate face is
// never opposed. `centroid_hint`, when finite, bounds the centroid's
// distance to the reference from above (e.g. a corner's distance plus its
// distance to the centroid); it only prunes the first search (a wrong one
// costs a full search, never a wrong answer).
bool opposes_surface(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c,
                     double centroid_hint = std::numeric_limits<double>::infinity());
// The same, the centroid's closest point (reference.closest((a + b + c) / 3))
// already known: the engine's fold check queried it for its own rule.
bool opposes_surface(const SurfaceIndex& reference, const Vec3& a, const Vec3& b, const Vec3& c,
                     const SurfacePoint& centroid_hit);

}  // namespace meshsimp
