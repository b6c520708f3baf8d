// The seam pass: the stitched mesh with every vertex released, simplified to
// the job's global target by the in-core engine. The seams are where the
// region stage left the most vertices (frozen borders plus the fans around
// them), so this is where the pass spends most of its collapses.
//
// Targets: `target_vertices` = max(job target vertices, round(ratio x input
// vertices)), `target_faces` and `max_error` as given to the job: the same
// numbers the in-core command would use on the whole input.
//
// Limitation: the engine measures AMQE/SMQE against the mesh it is given, so
// this pass measures against the stitched mesh, not the original; see
// docs/pipeline.md for the reference-surface API that would fix that, and
// for the bounded-memory re-partitioning this pass does not do yet (it runs
// in core whatever the stitched size; the caller warns when it exceeds the
// region budget).
#pragma once

#include "local_simplify/simplify.h"
#include "storage/job_store.h"

namespace meshsimp {

// Returns the simplified mesh; `result` (optional) gets the engine's report.
TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result = nullptr);

}  // namespace meshsimp
