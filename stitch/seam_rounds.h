// SPDX-License-Identifier: Apache-2.0
// Seam rounds: the seam pass in bounded memory.
//
// The stitched mesh holds every seam at the original density plus the region
// interiors at the target density, so it grows with the input (the seams'
// length) and, for a large target, with the output. When it has more faces
// than the region budget, running the in-core engine on it would let memory
// follow the input. A seam round instead treats the stitched mesh like the
// input of the region stage:
//   - it is cut into cells of at most `budget` faces by k-d planes through
//     face centroids. Each plane is the candidate, among 33 between the 25%
//     and 75% face-count quantiles of its cell, with the fewest current seam
//     vertices (frozen in `stitched`) within one interior edge length, so the
//     old seams lie inside the new cells and are released there. Only where
//     a new cut crosses an old seam do a few seam vertices stay frozen (the
//     report counts them).
//   - each cell runs region_curve (region/region_simplify.h) with its cut
//     border frozen, measuring against its own faces plus, within `margin`
//     of its box, the other cells' faces and the original seam band
//     (seam_band in stitch/seam_reference.h);
//   - one cost threshold over all cells' curves removes the collapses still
//     needed for the global target; the cells are replayed and stitched.
// The cut borders become the next round's seams, so the next round's cuts
// move off them. job_finish repeats rounds until the mesh fits the budget,
// then runs the in-core seam pass (stitch/seam_pass.h) to the exact target.
//
// Memory: the compact stitched mesh with its centroids and cell labels
// (about 60 bytes per stitched face, from the array sizes), the band, and
// the engine on one cell per thread. Deterministic:
// cells in k-d order, ties broken by index; thread count does not matter.
#pragma once

#include <cstddef>
#include <vector>

#include "region/region_simplify.h"
#include "stitch/seam_reference.h"
#include "storage/job_store.h"

namespace meshsimp {

struct SeamRoundOptions {
  RegionSimplifyOptions region;  // engine and max_error; keep_fraction is set from the targets
  std::size_t budget = 125000;   // most faces in one cell
  // Global targets (0 = not given); the first one reached stops, as in core.
  std::size_t target_vertices = 0, target_faces = 0;
  double margin = 0;  // reference margin around a cell's box; 0 = 4 interior edge lengths
};

struct SeamRoundReport {
  std::size_t cells = 0;
  std::size_t seam_vertices = 0;       // frozen in the input of the round
  std::size_t seam_vertices_kept = 0;  // of those, on a cut border of this round (still frozen)
  std::size_t input_vertices = 0, input_faces = 0, vertices = 0, faces = 0;
  double seconds = 0;
};

// Collapses still needed for the targets: 0 when one is met or none is
// given, SIZE_MAX when only max_error is given.
std::size_t collapses_needed(std::size_t vertices, std::size_t faces, std::size_t target_vertices,
                             std::size_t target_faces, bool max_error_given);

// One round; `band` holds original faces only (seam_band). The result's
// `frozen` marks this round's cut borders.
MeshPiece seam_round(const MeshPiece& stitched, const SeamReference& band, const SeamRoundOptions& options,
                     SeamRoundReport* report = nullptr);

// The cells of a round (face indices per cell, k-d order): exposed for tests.
std::vector<std::vector<std::uint32_t>> seam_round_cells(const MeshPiece& stitched, std::size_t budget,
                                                         double seam_width);

}  // namespace meshsimp
