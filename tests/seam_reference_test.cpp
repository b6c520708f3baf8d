// SPDX-License-Identifier: Apache-2.0
// stitch/seam_reference: the seam pass's reference surface takes the original
// faces near the region borders once each and the stitched faces elsewhere.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "stitch/seam_reference.h"

namespace meshsimp {
namespace {

// An n x n vertex grid (2 triangles per cell) cut between cell columns
// n/2-1 and n/2: region 0 the left cells, region 1 the right ones; the
// vertex column x = n/2 is the border.
constexpr int kN = 9;
std::uint64_t id(int i, int j) { return static_cast<std::uint64_t>(j * kN + i); }

RegionData half(bool right) {
  RegionData r;
  std::vector<int> local(kN * kN, -1);
  auto vertex = [&](int i, int j) {
    int& l = local[id(i, j)];
    if (l < 0) {
      l = static_cast<int>(r.ids.size());
      r.ids.push_back(id(i, j));
      r.positions.insert(r.positions.end(), {double(i), double(j), 0.0});
      r.roles.push_back(i == kN / 2 ? kBoundary : kInterior);
    }
    return static_cast<std::uint32_t>(l);
  };
  for (int j = 0; j + 1 < kN; ++j)
    for (int i = right ? kN / 2 : 0; i < (right ? kN - 1 : kN / 2); ++i) {
      const std::uint32_t a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
      r.triangles.insert(r.triangles.end(), {a, b, c, a, c, d});
    }
  return r;
}

// The whole grid as a stitched mesh, the border column frozen.
MeshPiece whole() {
  MeshPiece p;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      p.ids.push_back(id(i, j));
      p.positions.insert(p.positions.end(), {double(i), double(j), 0.0});
      p.frozen.push_back(i == kN / 2);
    }
  for (int j = 0; j + 1 < kN; ++j)
    for (int i = 0; i + 1 < kN; ++i) {
      const auto a = std::uint32_t(id(i, j)), b = std::uint32_t(id(i + 1, j)), c = std::uint32_t(id(i + 1, j + 1)),
                 d = std::uint32_t(id(i, j + 1));
      p.triangles.insert(p.triangles.end(), {a, b, c, a, c, d});
    }
  return p;
}

SeamReference build(int original_rings, int stitched_rings) {
  const RegionData regions[2] = {half(false), half(true)};
  return seam_reference(
      2, [&](std::size_t r) { return regions[r]; }, whole(), original_rings, stitched_rings);
}

TEST(SeamReference, OriginalBandAndStitchedRestDoNotOverlapAtEqualRings) {
  const SeamReference ref = build(1, 1);
  // Every face of the two cell columns next to the border touches it.
  EXPECT_EQ(ref.original_faces, 2u * 2 * (kN - 1));
  EXPECT_EQ(ref.stitched_faces, 2u * (kN - 1) * (kN - 1) - ref.original_faces);
  // Border vertices appear once although both regions hold them.
  EXPECT_EQ(ref.vertices.size(), 3u * kN + kN * kN);
  std::set<std::array<double, 3>> corners;
  for (std::size_t t = 0; t < ref.original_faces; ++t)
    for (std::uint32_t v : ref.triangles[t])
      corners.insert({ref.vertices[v][0], ref.vertices[v][1], ref.vertices[v][2]});
  for (const auto& c : corners) EXPECT_NEAR(c[0], kN / 2, 1.0);
}

TEST(SeamReference, WideBandTakesEveryOriginalFaceOnce) {
  const SeamReference ref = build(100, 2);
  EXPECT_EQ(ref.original_faces, 2u * (kN - 1) * (kN - 1));
  std::set<std::array<std::uint32_t, 3>> unique(ref.triangles.begin(), ref.triangles.begin() + ref.original_faces);
  EXPECT_EQ(unique.size(), ref.original_faces);
  EXPECT_EQ(ref.vertices.size(), std::size_t(2 * kN * kN));  // kN^2 original + kN^2 stitched
}

TEST(SeamReference, BandIsCappedByFaceCount) {
  const RegionData regions[2] = {half(false), half(true)};
  const auto load = [&](std::size_t r) { return regions[r]; };
  // Each ring of cells on each side of the border holds 2 (kN - 1) faces.
  const std::size_t ring = 2 * 2 * (kN - 1);
  EXPECT_EQ(seam_band_rings(2, load, 3, 2 * ring), 2);
  EXPECT_EQ(seam_band_rings(2, load, 3, 2 * ring - 1), 1);
  EXPECT_EQ(seam_band_rings(2, load, 3, ring - 1), 0);
  EXPECT_EQ(seam_band_rings(2, load, 3, 1000), 3);
  EXPECT_EQ(build(2, 0).original_faces, 2 * ring);
}

TEST(SeamReference, ZeroRingsIsTheStitchedMeshAlone) {
  const SeamReference ref = build(0, 0);
  EXPECT_EQ(ref.original_faces, 0u);
  EXPECT_EQ(ref.stitched_faces, 2u * (kN - 1) * (kN - 1));
  EXPECT_GT(interior_edge_length(whole()), 1.0);  // unit sides and sqrt(2) diagonals
  EXPECT_LT(interior_edge_length(whole()), std::sqrt(2.0));
}

}  // namespace
}  // namespace meshsimp
