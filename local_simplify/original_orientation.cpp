// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/original_orientation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "distance/face_orientation.h"
#include "distance/surface_index.h"

namespace meshsimp {

namespace {

// An upper bound of the distance from face f's centroid (corners x) to the
// original: through any corner but `moved` and its own distance (any value
// is safe: a bound too small only costs a full search).
double centroid_hint(const std::array<Vec3, 3>& x, const PostFace& f, int moved,
                     const std::vector<double>* vertex_d2) {
  double hint = std::numeric_limits<double>::infinity();
  if (!vertex_d2) return hint;
  const Vec3 centroid = (x[0] + x[1] + x[2]) / 3;
  for (int k = 0; k < 3; ++k)
    if (k != moved) hint = std::min(hint, (centroid - x[k]).norm() + std::sqrt((*vertex_d2)[f.corners[k].idx()]));
  return hint;
}

}  // namespace

bool turns_against_original(const TriMesh& mesh, const SurfaceIndex& original, const std::vector<PostFace>& post,
                            const Vec3& p, const std::vector<double>* vertex_d2) {
  for (const PostFace& f : post) {
    const std::array<Vec3, 3> after = corner_positions(mesh, f, p);
    if (!opposes_surface(original, after[0], after[1], after[2], centroid_hint(after, f, f.moved, vertex_d2))) continue;
    const std::array<Vec3, 3> before{mesh.point(f.corners[0]), mesh.point(f.corners[1]), mesh.point(f.corners[2])};
    if (!opposes_surface(original, before[0], before[1], before[2], centroid_hint(before, f, -1, vertex_d2))) return true;
  }
  return false;
}

bool folds_or_turns_against_original(const TriMesh& mesh, const SurfaceIndex& original,
                                     const std::vector<PostFace>& post, const Vec3& p,
                                     const std::vector<double>* vertex_d2, bool turns) {
  for (const PostFace& f : post) {
    const std::array<Vec3, 3> x = corner_positions(mesh, f, p);
    const Vec3 centroid = (x[0] + x[1] + x[2]) / 3;
    const SurfacePoint q = original.closest(centroid, centroid_hint(x, f, f.moved, vertex_d2));
    if (!(OpenMesh::dot(triangle_normal(x[0], x[1], x[2]), original.unit_normal(q.triangle)) >= 0)) return true;
    if (!turns || !opposes_surface(original, x[0], x[1], x[2], q)) continue;
    const std::array<Vec3, 3> before{mesh.point(f.corners[0]), mesh.point(f.corners[1]), mesh.point(f.corners[2])};
    if (!opposes_surface(original, before[0], before[1], before[2], centroid_hint(before, f, -1, vertex_d2))) return true;
  }
  return false;
}

}  // namespace meshsimp
