// SPDX-License-Identifier: Apache-2.0
// The surface the seam pass measures against (SimplifyOptions::reference).
//
// Without it the seam pass measures against the stitched mesh itself: along
// the seams that is a strip of thin faces between the original border
// polyline and the coarse region interiors, not the original surface, so the
// seam pass's errors add to the region stage's exactly where it works
// hardest (it removes about as many vertices as the seams hold). This
// reference is
//   - the ORIGINAL faces within `original_rings` edge rings of a region
//     border, gathered from the region files one at a time (each original
//     face is the own face of exactly one region, so none is taken twice);
//   - plus the stitched faces farther than `stitched_rings` rings from a seam
//     vertex (elsewhere the stitched mesh is the best surface in memory).
// The two overlap a little when original_rings reaches past the excluded
// stitched rings (the caller sizes it so: no gap, see job_finish); where both
// exist the closest point is the nearer one, which is fine since both lie on
// or near the original there.
// Memory: the band of original faces (seam length x 2 x original_rings,
// capped with seam_band_rings) plus one region at a time. Deterministic: regions in index order, faces in file
// order.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "mesh/triangle_mesh.h"
#include "storage/job_store.h"

namespace meshsimp {

struct SeamReference {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t original_faces = 0, stitched_faces = 0;
};

// The largest ring count <= `wanted_rings` whose band holds at most
// `max_faces` original faces (0 when even one ring does not fit): the band
// grows with the seam length, so it is capped like a region (one pass over
// the region files, counting). `load(r)` returns region r of `regions`.
int seam_band_rings(std::size_t regions, const std::function<RegionData(std::size_t)>& load, int wanted_rings,
                    std::size_t max_faces);

// The two halves of seam_reference: the original band alone (what the
// bounded seam rounds keep while the stitched mesh changes), and the
// stitched faces farther than `stitched_rings` from a frozen vertex appended.
SeamReference seam_band(std::size_t regions, const std::function<RegionData(std::size_t)>& load, int original_rings);
void add_stitched_faces(SeamReference& ref, const MeshPiece& stitched, int stitched_rings);

SeamReference seam_reference(std::size_t regions, const std::function<RegionData(std::size_t)>& load,
                             const MeshPiece& stitched, int original_rings, int stitched_rings);

// Mean length of stitched edges with no seam vertex (the region stage's
// output density), 0 when there are none.
double interior_edge_length(const MeshPiece& stitched);

}  // namespace meshsimp
