// SPDX-License-Identifier: Apache-2.0
// Benchmark helper (not part of meshsimp): is the seam visible in the error?
// For the in-core and the pipeline result of the same input it reports the
// distance to the original in a band around the pipeline's former seams (its
// region boundary vertices, from the job's region files) and elsewhere:
//   forward  = every original vertex -> simplified surface
//   backward = every simplified vertex and face centroid -> original surface
// The band is 2 mean edge lengths of the pipeline result wide on each side.
// Both results use the same band, so "in-core near seams" is the baseline for
// "pipeline near seams" (the seam cuts may pass through hard regions).
//   seam_error ORIGINAL JOB_DIR INCORE.ply PIPELINE.ply
#include <cmath>
#include <cstdio>
#include <vector>

#include "distance/surface_index.h"
#include "mesh/io/mesh_io.h"
#include "storage/job_store.h"

using namespace meshsimp;

struct Stats {
  double sum2 = 0, max = 0;
  std::size_t n = 0;
  void add(double d2) { sum2 += d2, max = std::max(max, std::sqrt(d2)), ++n; }
  double rms() const { return n ? std::sqrt(sum2 / n) : 0; }
};

SurfaceIndex index_of(const TriMesh& m) { return SurfaceIndex(m); }

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: seam_error ORIGINAL JOB_DIR INCORE.ply PIPELINE.ply\n");
    return 2;
  }
  const TriMesh original = read_mesh(argv[1]);
  const Manifest manifest = read_manifest(argv[2]);
  std::vector<Vec3> seam;
  for (std::size_t r = 0; r < manifest.region_count; ++r) {
    const RegionData region = read_region(region_path(argv[2], r), job_key(manifest), r);
    for (std::size_t i = 0; i < region.ids.size(); ++i)
      if (region.roles[i] == kBoundary)
        seam.emplace_back(region.positions[3 * i], region.positions[3 * i + 1], region.positions[3 * i + 2]);
  }
  std::vector<std::array<std::uint32_t, 3>> points;
  for (std::uint32_t i = 0; i < seam.size(); ++i) points.push_back({i, i, i});
  const SurfaceIndex seam_index(seam, points);
  const SurfaceIndex original_index(original);
  const TriMesh results[2] = {read_mesh(argv[3]), read_mesh(argv[4])};
  double edge = 0;
  std::size_t edges = 0;
  for (auto e : results[1].edges()) edge += results[1].calc_edge_length(e), ++edges;
  const double band = 2 * edge / std::max<std::size_t>(1, edges);
  std::printf("seam_band_width %.6g seam_points %zu bbox_diagonal %.6g\n", band, seam.size(), manifest.bbox_diagonal);
  const char* names[2] = {"incore", "pipeline"};
  for (int k = 0; k < 2; ++k) {
    const TriMesh& m = results[k];
    const SurfaceIndex result_index(m);
    Stats near_f, far_f, near_b, far_b;
    for (auto v : original.vertices()) {
      const Vec3 p = original.point(v);
      const bool near = seam_index.closest(p).distance2 < band * band;
      (near ? near_f : far_f).add(result_index.closest(p).distance2);
    }
    auto backward = [&](const Vec3& p) {
      const bool near = seam_index.closest(p).distance2 < band * band;
      (near ? near_b : far_b).add(original_index.closest(p).distance2);
    };
    for (auto v : m.vertices()) backward(m.point(v));
    for (auto f : m.faces()) backward(m.calc_face_centroid(f));
    const double d = manifest.bbox_diagonal;
    std::printf(
        "seam_error %s forward near rms %.4e%% max %.4e%% (n=%zu) far rms %.4e%% max %.4e%% (n=%zu) | "
        "backward near rms %.4e%% max %.4e%% (n=%zu) far rms %.4e%% max %.4e%% (n=%zu)\n",
        names[k], 100 * near_f.rms() / d, 100 * near_f.max / d, near_f.n, 100 * far_f.rms() / d, 100 * far_f.max / d,
        far_f.n, 100 * near_b.rms() / d, 100 * near_b.max / d, near_b.n, 100 * far_b.rms() / d, 100 * far_b.max / d,
        far_b.n);
  }
  return 0;
}
