// SPDX-License-Identifier: Apache-2.0
// Colour error between two coloured surfaces, both directions (`meshsimp
// measure --attributes`): at each sample of one surface its own interpolated
// colour against the other surface's interpolated colour at the closest
// point there. Euclidean RGB distance in 8-bit units (0..255 per channel, so
// at most 441.7).
#pragma once

#include <cstddef>
#include <cstdint>

#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct OneSidedColorError {
  double rms = 0, max = 0;
  std::size_t samples = 0;
};

struct ColorError {
  OneSidedColorError forward, backward;  // samples on A vs B; on B vs A
  double rms = 0;                        // sqrt((forward.rms^2 + backward.rms^2) / 2)
  double max = 0;
};

// Samples: every vertex, then `samples` points on the faces, area-weighted,
// at seeded random barycentric positions (0: 10 x the face count). Each mesh's
// attributes must have red, green and blue (throws OptionError otherwise).
ColorError measure_color(const TriMesh& a, const MeshAttributes& colors_a, const TriMesh& b,
                         const MeshAttributes& colors_b, std::size_t samples = 0, std::uint64_t seed = 1);

}  // namespace meshsimp
