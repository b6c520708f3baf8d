// The seam pass: the stitched mesh simplified to the job's global target by
// the in-core engine. By default every vertex is released at once. Optionally
// (band_rings >= 0) in two steps:
//   1. only the seam band is free: seam vertices and vertices within
//      `band_rings` edges of one; everything else is frozen. The region stage
//      already brought region interiors to the target density (measured
//      against the true original, with halos), and the seams hold all the
//      original border vertices, so the band is where the excess is.
//   2. if step 1 cannot reach the target (no valid collapse left in the
//      band), every vertex is released and the engine goes on.
// The band variant was meant against the engine measuring against the mesh
// it is given (here the stitched mesh, so an interior collapse looks free of
// the error the region stage already spent). Measured on dragon_vrip to 1%
// with 9 regions and the threshold target split (region_simplify.h), two-sided
// RMS relative to in core: release all -1.8%, band 4 rings +0.3%, 2 rings
// +2.0%, 1 ring +3.0%; Hausdorff the same in all. Hence the default.
//
// Targets: `target_vertices` = max(job target vertices, round(ratio x input
// vertices)), `target_faces` and `max_error` as given to the job: the same
// numbers the in-core command would use on the whole input.
//
// Reference: `options.reference` as the caller sets it; job_finish passes the
// original faces near the seams plus the stitched mesh elsewhere
// (stitch/seam_reference.h). job_finish calls this only on a mesh within the
// region budget; larger stitched meshes go through seam rounds first
// (stitch/seam_rounds.h).
#pragma once

#include "local_simplify/simplify.h"
#include "storage/job_store.h"

namespace meshsimp {

// Returns the simplified mesh; `result` (optional) gets the engine's report.
// `band_rings` < 0 releases everything from the start (step 2 only).
TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result = nullptr,
                  int band_rings = -1);

}  // namespace meshsimp
