// SPDX-License-Identifier: Apache-2.0
// The seam pass: the stitched mesh simplified to the job's global target by
// the in-core engine, every vertex released at once (releasing only a band
// around the seams measured worse: docs/RESULTS-pipeline.md).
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

#include <cstdint>
#include <vector>

#include "local_simplify/simplify.h"
#include "storage/job_store.h"

namespace meshsimp {

// A cut job's stitched mesh (MeshPiece::position) collapses the copies of a
// position together, as one twin group, along the seam.
//
// Returns the simplified mesh; `result` (optional) gets the engine's report,
// `ids` (optional) the global id of every output vertex handle's vertex (the
// input vertex it descends from).
TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result = nullptr,
                  std::vector<std::uint64_t>* ids = nullptr);

}  // namespace meshsimp
