// Metro-style two-sided distance between two surfaces (Cignoni, Rocchini,
// Scopigno 1998): sample the vertices, edges and faces of each mesh, find the
// exact closest point on the other through a SurfaceIndex, and summarise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct OneSidedDistance {
  double max = 0;    // largest sample distance (one-sided Hausdorff)
  double mean = 0;   // mean over all samples, as Metro and MeshLab report it
  double rms = 0;    // root mean square over all samples
  double area_integral2 = 0;  // integral of squared distance over the sampled surface (face samples)
  double area = 0;            // area of the sampled surface
  std::size_t samples = 0;
};

struct MeshDistance {
  OneSidedDistance forward;   // A -> B: samples on A, distances to B
  OneSidedDistance backward;  // B -> A
  double hausdorff = 0;       // max(forward.max, backward.max)
  double rms = 0;             // max(forward.rms, backward.rms): two-sided RMS
  double mean = 0;            // max(forward.mean, backward.mean)
  double bbox_diagonal = 0;   // of A; every value above divided by this is the relative error
  double quadratic_error = 0; // thesis eq. 3.3: (int_A d^2 + int_B d^2) / (area_A + area_B)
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

OneSidedDistance one_sided_distance(const TriMesh& from, const SurfaceIndex& to,
                                    std::size_t samples, const MeasureOptions& options);

MeshDistance measure_distance(const TriMesh& a, const TriMesh& b, const MeasureOptions& options = {});

// Distance of every vertex of `mesh` to `to`, for colour-coded output.
std::vector<double> vertex_distances(const TriMesh& mesh, const SurfaceIndex& to);

}  // namespace meshsimp
