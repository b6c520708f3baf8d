// SPDX-License-Identifier: Apache-2.0
// simplify_example IN OUT: IN to 10% of its vertices, written to OUT, with
// the measured two-sided distance (README "Use it from C++").
#include <meshsimp/meshsimp.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: simplify_example IN OUT\n"), 2;
  try {
    const meshsimp::Mesh mesh = meshsimp::read(argv[1]);
    meshsimp::Options options;  // the defaults of `meshsimp simplify`
    options.ratio = 0.1;
    options.measure = true;
    const meshsimp::Simplified result = meshsimp::simplify(mesh, options);
    meshsimp::write(result.mesh, argv[2]);
    std::printf("%zu -> %zu vertices, hausdorff %.6g rms %.6g\n", mesh.vertex_count(), result.mesh.vertex_count(),
                result.report.distance->hausdorff, result.report.distance->rms);
  } catch (const meshsimp::InputError& e) {
    return std::fprintf(stderr, "error: %s\n", e.what()), 3;
  }
  return 0;
}
