// SPDX-License-Identifier: Apache-2.0
#include "region/fit_region.h"

#include <algorithm>

#include "local_simplify/fit_to_surface.h"
#include "local_simplify/flip_to_surface.h"

namespace meshsimp {

RegionFitResult fit_region_mesh(TriMesh& mesh, const std::vector<std::uint8_t>& frozen, const SurfaceIndex& reference,
                                const std::vector<Vec3>& original_points,
                                const std::vector<std::array<std::uint32_t, 3>>& original_triangles,
                                const RegionFitOptions& options) {
  RegionFitResult result;
  if (options.iterations <= 0 || mesh.n_faces() == 0) return result;
  FitOptions fo;
  fo.iterations = options.iterations;
  fo.quartic_weight = options.quartic;
  fo.frozen = frozen;
  // The in-core pass's lattice level: one finer than AMQE's rule, in [2, 3].
  constexpr int kFitMinLevel = 2, kFitMaxLevel = 3;
  int level = 1;
  while (level < kFitMaxLevel && mesh.n_faces() * (std::size_t(1) << (2 * level)) <= original_triangles.size()) ++level;
  fo.level = std::max(level, kFitMinLevel);
  // The in-core pass's reverse samples: the original's vertices (A/3 of each
  // face), and A/6 at the corners + A/2 at the centroid for a face whose
  // longest edge is above a quarter of the output's (squared: an eighth of
  // the mean output face area).
  constexpr double kCentroidEdge2PerOutputArea = 1.0 / 8;
  double output_area = 0;
  for (auto f : mesh.faces()) output_area += mesh.calc_face_area(f);
  const double centroid_above =
      kCentroidEdge2PerOutputArea * output_area / static_cast<double>(std::max<std::size_t>(1, mesh.n_faces()));
  std::vector<double> vertex_weight(original_points.size(), 0.0);
  std::vector<std::uint8_t> used(original_points.size(), 0);
  std::vector<Vec3> centroids;
  std::vector<double> centroid_weights;
  for (const auto& t : original_triangles) {
    const Vec3 &a = original_points[t[0]], &b = original_points[t[1]], &c = original_points[t[2]];
    const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
    const bool centroid = std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()}) > centroid_above;
    for (std::uint32_t v : t) vertex_weight[v] += centroid ? area / 6 : area / 3, used[v] = 1;
    if (centroid) centroids.push_back((a + b + c) / 3), centroid_weights.push_back(area / 2);
  }
  std::vector<Vec3> points;
  std::vector<double> weights;
  for (std::size_t v = 0; v < original_points.size(); ++v)
    if (used[v]) points.push_back(original_points[v]), weights.push_back(vertex_weight[v]);
  points.insert(points.end(), centroids.begin(), centroids.end());
  weights.insert(weights.end(), centroid_weights.begin(), centroid_weights.end());
  result.reverse_samples = points.size();
  for (int round = 0; round < std::max(1, options.flip_rounds); ++round) {
    if (options.flip_rounds > 0) {
      FlipOptions flip;
      flip.level = fo.level;
      flip.frozen = fo.frozen;
      result.flips += flip_to_surface(mesh, reference, points, weights, flip).flips;
    }
    fit_to_surface(mesh, reference, points, weights, fo);
  }
  return result;
}

}  // namespace meshsimp
