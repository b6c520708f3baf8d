// SPDX-License-Identifier: Apache-2.0
// Metro-style two-sided distance between two surfaces (Cignoni, Rocchini,
// Scopigno 1998): sample the vertices, edges and faces of each mesh, find the
// exact closest point on the other through a SurfaceIndex, and summarise.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct OneSidedDistance {
  double max = 0;             // largest sample distance (one-sided Hausdorff)
  double mean = 0;            // mean over all samples, as Metro and MeshLab report it
  double rms = 0;             // root mean square over all samples
  double area_integral2 = 0;  // integral of squared distance over the sampled surface (face samples)
  double area = 0;            // area of the sampled surface
  std::size_t samples = 0;    // vertex_samples + edge_samples + face_samples
  std::size_t vertex_samples = 0, edge_samples = 0, face_samples = 0;
};

struct MeshDistance {
  OneSidedDistance forward;    // A -> B: samples on A, distances to B
  OneSidedDistance backward;   // B -> A
  double hausdorff = 0;        // max(forward.max, backward.max)
  double rms = 0;              // two_sided_rms(forward.rms, backward.rms): the two-sided RMS
  double max_rms = 0;          // max(forward.rms, backward.rms) (what `rms` was before issue 14)
  double mean = 0;             // max(forward.mean, backward.mean)
  double bbox_diagonal = 0;    // of A; every value above divided by this is the relative error
  double quadratic_error = 0;  // thesis eq. 3.3: (int_A d^2 + int_B d^2) / (area_A + area_B)
};

struct MeasureOptions {
  // Samples per direction; 0 means 10 x the larger face count (Metro's default density).
  std::size_t samples = 0;
  bool sample_vertices = true, sample_edges = true, sample_faces = true;
  std::uint64_t seed = 1;  // sampling is deterministic for a given seed
  // Optional: called with the finished fraction (0..1), never concurrently
  // (calls are serialised and some are skipped while another one runs).
  std::function<void(double)> progress;
};

// The two-sided RMS: quadratic mean of the two one-sided RMS values,
// sqrt((rms_ab^2 + rms_ba^2) / 2), i.e. the RMS over both sample sets when the
// two directions have the same number of samples.
inline double two_sided_rms(double rms_ab, double rms_ba) {
  return std::sqrt(0.5 * (rms_ab * rms_ab + rms_ba * rms_ba));
}

// How many samples of each kind one direction takes (the plan in measure.cpp,
// Metro's): all vertices; with R = samples - vertices left and rho = R / area,
// floor(edge_length * sqrt(rho)) edge samples (at most R); R - vertices - edges
// face samples (at least 0). With edges or faces off, the other kind gets R.
struct SampleBudget {
  std::size_t vertices = 0, edges = 0, faces = 0;
};
SampleBudget sample_budget(std::size_t samples, std::size_t vertices, double edge_length, double area,
                           const MeasureOptions& options);

OneSidedDistance one_sided_distance(const TriMesh& from, const SurfaceIndex& to, std::size_t samples,
                                    const MeasureOptions& options);

MeshDistance measure_distance(const TriMesh& a, const TriMesh& b, const MeasureOptions& options = {});

// Distance of every vertex of `mesh` to `to`, for colour-coded output.
std::vector<double> vertex_distances(const TriMesh& mesh, const SurfaceIndex& to);

}  // namespace meshsimp
