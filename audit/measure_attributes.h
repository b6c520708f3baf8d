// SPDX-License-Identifier: Apache-2.0
// Attribute errors between two surfaces, both directions (`meshsimp measure
// --attributes`).
//
// Colour: at each sample of one surface its own interpolated colour against
// the other surface's interpolated colour at the closest point there.
// Euclidean RGB distance in 8-bit units (0..255 per channel, so at most
// 441.7).
//
// Normal: the same with the angle between interpolated normals, in degrees.
//
// Texture deviation (Cohen, Olano, Manocha 1998, "Appearance-preserving
// simplification"): at each sample of one surface, the 3D distance to the
// point of the other surface that has the same texture coordinate in the same
// material, i.e. how far the texel shown there has moved. Where the texture
// maps several places to one texel (mirrored charts), the nearest of them.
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

// Normals: at each sample the angle (degrees) between its own interpolated
// normal and the other surface's at the closest point; RMS and max each way
// and two-sided, as measure_color. Each mesh must have nx, ny, nz (throws
// OptionError otherwise).
ColorError measure_normal(const TriMesh& a, const MeshAttributes& attributes_a, const TriMesh& b,
                          const MeshAttributes& attributes_b, std::size_t samples = 0, std::uint64_t seed = 1);

struct OneSidedTextureDeviation {
  double rms = 0, max = 0;  // model units, over the samples whose texture coordinate the other surface shows
  std::size_t samples = 0;  // all, outside included
  // Samples whose texture coordinate lies on no triangle of the other
  // surface's atlas (that material): texels it no longer shows. Measured
  // apart, to the nearest texture point there (with overlapping charts that
  // may be another part of the model).
  std::size_t outside = 0;
  double outside_rms = 0;
};

struct TextureDeviation {
  OneSidedTextureDeviation forward, backward;  // samples on A vs B; on B vs A
  double rms = 0, max = 0;                     // two-sided, of the shown samples
};

// Samples as measure_color's. Each mesh's attributes must have texture
// coordinates (throws OptionError otherwise); a face's material is its first
// corner's (none: one atlas).
TextureDeviation measure_texture_deviation(const TriMesh& a, const MeshAttributes& attributes_a, const TriMesh& b,
                                           const MeshAttributes& attributes_b, std::size_t samples = 0,
                                           std::uint64_t seed = 1);

}  // namespace meshsimp
