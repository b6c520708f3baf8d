// SPDX-License-Identifier: Apache-2.0
// The out-of-core pipeline's stages over a job directory (storage/job_store.h);
// the `meshsimp job ...` commands and `meshsimp simplify --job` call these.
// Every stage is resumable: it skips work whose result file exists and
// verifies, and recomputes a result that fails its checksum. Results are
// deterministic functions of their inputs, so a resumed job writes the same
// bytes as an uninterrupted one. docs/pipeline.md has the whole picture.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "local_simplify/simplify.h"
#include "partition/partition.h"
#include "stitch/seam_rounds.h"
#include "storage/job_store.h"

namespace meshsimp {

using ProgressFn = std::function<void(double)>;
using NoteFn = std::function<void(const std::string&)>;

struct PartitionStage {
  Manifest manifest;
  PartitionSummary summary;
  bool reused = false;  // the directory already held this partition
};
// Partitions `input` into `dir` unless `dir` already holds a complete
// partition of the same input (size and hash) with the same options. A
// directory of another input, other options or another format version is
// refused (InputError) with what to do. An interrupted or damaged partition
// is redone from the start (it is deterministic).
PartitionStage job_partition(const std::string& input, const std::string& dir, const JobOptions& options,
                             const ProgressFn& progress = {}, const NoteFn& note = {});

struct RegionsStage {
  std::size_t total = 0;  // regions asked for
  std::size_t already_done = 0;
  std::size_t computed = 0;
  std::size_t recomputed_damaged = 0;  // result existed but failed verification
  std::vector<std::string> errors;     // regions that failed, with why
  double seconds = 0;
};
// Simplifies the given regions (all when `regions` is empty), in parallel
// over regions with TBB (the caller limits threads with tbb::global_control).
// A region that fails gets DIR/results/result_N.error and is listed in
// `errors`; the others go on. A write failure (disk full) stops the stage
// and throws OutputError; finished regions are kept.
RegionsStage job_simplify_regions(const std::string& dir, const std::vector<std::size_t>& regions = {},
                                  const ProgressFn& progress = {}, const NoteFn& note = {});

struct StitchStage {
  bool reused = false;
  std::size_t vertices = 0, faces = 0, seam_vertices = 0;
  double seconds = 0;
};
// Replays every region's curve to one global cost threshold and fits it
// (region/region_simplify.h), one piece per region in DIR/stitched/,
// in parallel over regions with TBB. InputError when regions are missing
// (says how many and which command computes them).
// `region_replays(regions, collapses)`, when given, computes the pieces of
// those regions instead of the TBB loop, by calling job_stitch_region for
// each (meshsimp-mpi spreads them over ranks); it returns once all are
// written. The bytes do not depend on who computes.
using RegionReplays =
    std::function<void(const std::vector<std::size_t>& regions, const std::vector<std::size_t>& collapses)>;
StitchStage job_stitch(const std::string& dir, const NoteFn& note = {}, const RegionReplays& region_replays = {});
// Writes region `region`'s stitched piece: its curve replayed to
// `collapses` (what job_stitch's threshold gave it) and fitted.
void job_stitch_region(const std::string& dir, std::size_t region, std::size_t collapses);

struct FinishStage {
  SimplifyResult seam;
  // The job's target was met: by the seam pass, or already by the seam rounds
  // (then the seam pass does not run and seam.stop stays not_run).
  bool target_reached = false;
  std::size_t vertices = 0, faces = 0;
  int reference_rings = 0;                                     // original rings measured against (0 = none)
  std::size_t reference_original = 0, reference_stitched = 0;  // faces of the reference
  std::vector<SeamRoundReport> rounds;                         // bounded seam rounds run before the in-core pass
  // The most faces one task held at once (a cut pass's sample and piece, a
  // cell with its halo, the in-core pass with its reference): what bounds the
  // stage's memory per thread, set by the region size, not the input's.
  std::size_t most_faces_held = 0;
  // What the output does not carry of the input's attributes (the manifest's
  // `dropped` and what OUT's format cannot hold), as the warning names it.
  std::vector<std::string> dropped;
  double seconds = 0;
};
// Seam pass on the stitched mesh to the job's global target, written to
// `output` (format by extension, atomically). For amqe/smqe the seam pass
// measures against the original faces within `reference_rings` rings of the
// region borders plus the stitched mesh elsewhere (stitch/seam_reference.h);
// -1 = sized from the stitched density (3 of its interior edge lengths),
// 0 = against the stitched mesh alone. While the stitched mesh has more faces
// than the region budget, seam rounds (stitch/seam_rounds.h) shrink it first;
// the in-core pass runs only on a mesh within the budget. `max_seam_rounds`:
// -1 = the default (8), 0 = none (in core whatever the size).
// `cell_curves(round, cells, keep_fraction)`, when given, computes the curves
// of a seam round's cells instead of the TBB loop, by calling
// job_seam_cell_curve for every cell (meshsimp-mpi spreads them over ranks);
// it returns once all are written. The bytes do not depend on who computes.
using CellCurves = std::function<void(std::size_t round, std::size_t cells, double keep_fraction)>;
FinishStage job_finish(const std::string& dir, const std::string& output, const ProgressFn& progress = {},
                       const NoteFn& note = {}, int reference_rings = -1, int max_seam_rounds = -1,
                       const CellCurves& cell_curves = {});
// Writes the curve of cell `cell` of seam round `round` unless it exists and
// verifies (the cell's region file must exist: job_finish cut the round).
void job_seam_cell_curve(const std::string& dir, std::size_t round, std::size_t cell, double keep_fraction);

// All stages in order, each resuming where an earlier run stopped: what
// `meshsimp simplify IN OUT --job DIR` runs. `stage_progress(name)` gives
// the progress callback of each stage ("partition", "regions", "seam pass").
// Throws InputError when regions failed (after the others finished).
struct PipelineRun {
  PartitionStage partition;
  RegionsStage regions;
  StitchStage stitch;
  FinishStage finish;
};
using StageProgress = std::function<ProgressFn(const std::string&)>;
PipelineRun run_pipeline(const std::string& input, const std::string& dir, const std::string& output,
                         const JobOptions& options, const StageProgress& stage_progress = {}, const NoteFn& note = {});

struct JobStatus {
  Manifest manifest;
  std::string stage;  // "partitioning", "simplifying", "stitching", "finishing"
  std::size_t regions = 0, done = 0, damaged = 0, failed = 0;
  std::vector<std::string> errors;
  bool stitched = false;
};
JobStatus job_status(const std::string& dir);

}  // namespace meshsimp
