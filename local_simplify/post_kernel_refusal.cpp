// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/post_kernel_refusal.h"

#include <cmath>

namespace meshsimp {

// Degenerate: twice the area below this fraction of the sum of squared edge
// lengths (an equilateral triangle has 2A / sum l^2 = 0.29): a sliver that
// thin has no usable normal, and its face term would be noise.
constexpr double kMinAreaToEdges2 = 1e-6;

Refusal post_kernel_refusal(const TriMesh& mesh, const std::vector<PostFace>& post, const Vec3& p,
                            double max_normal_angle_deg) {
  const double min_cos = std::cos(max_normal_angle_deg * M_PI / 180.0);
  for (const PostFace& f : post) {
    const Vec3 &a = mesh.point(f.corners[0]), &b = mesh.point(f.corners[1]), &c = mesh.point(f.corners[2]);
    const Vec3 before = triangle_normal(a, b, c);
    const std::array<Vec3, 3> x = corner_positions(mesh, f, p);
    const Vec3 after = triangle_normal(x[0], x[1], x[2]);
    const double la = after.norm(), lb = before.norm();
    const double edges2 = (x[1] - x[0]).sqrnorm() + (x[2] - x[1]).sqrnorm() + (x[0] - x[2]).sqrnorm();
    if (!(la > kMinAreaToEdges2 * edges2)) return Refusal::degenerate;
    if (lb > 0 && OpenMesh::dot(before, after) < min_cos * la * lb) return Refusal::flip;
  }
  return Refusal::none;
}

}  // namespace meshsimp
