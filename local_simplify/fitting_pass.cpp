// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/fitting_pass.h"

#include <algorithm>
#include <utility>

#include "local_simplify/fit_to_surface.h"
#include "local_simplify/flip_to_surface.h"

namespace meshsimp {

// The lattice is one level finer than AMQE's rule (floor(log4(F_o / F_s)) +
// 1, clamped to [2, 3]): the fit moves vertices by what the forward samples
// see, and AMQE's level leaves about one sample per 2-4 original faces.
// Measured at 10% (level 1 -> 2): two-sided RMS -3% on horse, kitten and
// beethoven, -2% bunny, +1% fandisk; at 2% (2 -> 3) -1 to -2% on horse,
// kitten, bunny; at 1% level 4 gained nothing over 3.
FittingPassResult fitting_pass(TriMesh& mesh, std::vector<std::uint8_t> frozen, const SurfaceIndex& reference,
                               const std::vector<Vec3>& original_points,
                               const std::vector<std::array<std::uint32_t, 3>>& original_triangles,
                               const FittingPassOptions& options) {
  FittingPassResult result;
  if (options.iterations <= 0 || mesh.n_faces() == 0) return result;
  FitOptions fo;
  fo.iterations = options.iterations;
  fo.quartic_weight = options.quartic;
  fo.frozen = std::move(frozen);
  constexpr int kFitMinLevel = 2, kFitMaxLevel = 3;
  int level = 1;
  while (level < kFitMaxLevel && mesh.n_faces() * (std::size_t(1) << (2 * level)) <= original_triangles.size()) ++level;
  fo.level = std::max(level, kFitMinLevel);
  // The reverse samples: the original's vertices and face centroids, the
  // quadrature exact for linear functions (A/6 at each corner, A/2 at the
  // centroid). Vertices alone (A/3 each) leave the inside of large input
  // faces unsampled: on CAD's big flat triangles the fit then raised the
  // original-to-simplified RMS (fandisk at 10%, --metric qem: 0.0044 ->
  // 0.0048% of the diagonal; with centroids 0.0045). Measured on 17 cells
  // (default): RMS/CGAL LT worst 0.945 -> 0.860, 10% cells -1 to -15%, 2%
  // and 1% within +-1%. SMQE's reverse term keeps the vertices: centroids
  // there too cost 1-2% at 1%.
  //
  // An input face far smaller than the output's faces needs no centroid:
  // its vertices (A/3 each) sample it as finely as the fit can see, and on
  // a dense scan at 1% the centroids tripled the samples (dragon: 1.3M
  // instead of 437k per refresh). A face keeps its centroid when its longest
  // edge is above about a quarter of the output's edges (squared: an eighth
  // of the mean output face area): every face of a scan at 10%, CAD's large
  // faces and long slivers at any target. By area alone the slivers lost
  // theirs, whose insides lie far from their corners (featuretype at 10%:
  // RMS +17%).
  //
  // A point no triangle uses would be a sample of weight 0, which changes no
  // sum of the fit or the flips: it is left out.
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
  // Rounds of flips then fitting: a flip changes which vertices the
  // samples pull on, the fit then moves them, after which other flips pay.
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
