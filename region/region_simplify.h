// SPDX-License-Identifier: Apache-2.0
// Simplifies one partitioned region with its boundary frozen.
//
// The region's own faces are the mesh; every boundary vertex (shared with
// another region) and every vertex the soup builder had to copy
// (non-manifold spots) is frozen. The engine never moves or removes a frozen
// vertex and never collapses an edge between two frozen vertices, so the
// region's border polyline survives vertex for vertex: neighbouring results
// meet without cracks. AMQE/SMQE measure against own faces + halo
// (SimplifyOptions::reference), so samples near the border find the true
// original surface on the far side instead of the artificial mesh boundary.
// (Halo faces inside the mesh would enter the engine's bookkeeping; the
// measurement: docs/RESULTS-pipeline.md, "Measurements behind the design".)
//
// Target split (one cost threshold for all regions). The region stage runs
// in two steps:
//   1. region_curve: the engine runs on the region down to a floor of
//      keep_fraction / 2 of its free (interior) vertices, recording every
//      committed collapse and its cost (the engine's audit trail). The
//      running maximum of the costs is the region's error-vs-count curve.
//   2. split_by_threshold picks one cost threshold t for all regions such
//      that the collapses with running-max cost <= t remove the global share
//      (1 - keep_fraction) of all free vertices; replay_region re-applies the
//      first k_r collapses of region r exactly as the engine did (same
//      halfedge collapse, same position), which is the state the engine
//      would have stopped in at k_r collapses.
// The floor bounds how much denser than average a region can be left and
// how much work the region stage does past the target (the last collapses
// are the dearest: the sampling level grows as faces get fewer; half
// measured fastest at the same error, docs/RESULTS-pipeline.md).
// This is the in-core engine's own global order (cheapest collapse first)
// approximated per region: detail stays where the shape needs it, which a
// fixed per-region ratio does not.
// With only max_error, step 1 stops at max_error and step 2 keeps everything.
//
// The result holds the region's own faces only, vertices sorted by global id
// (so the bytes do not depend on OpenMesh's internal order), `frozen` = 1 for
// boundary vertices. Deterministic: a function of the region and options.
#pragma once

#include "local_simplify/attribute_cost.h"
#include "local_simplify/fitting_pass.h"
#include "local_simplify/simplify.h"
#include "mesh/attributes.h"
#include "storage/job_store.h"

#include <vector>

namespace meshsimp {

struct RegionSimplifyOptions {
  SimplifyOptions engine;    // metric and engine parameters; its targets and frozen mask are ignored
  double keep_fraction = 0;  // of free vertices; 0 = no count target (max_error only)
  double max_error = std::numeric_limits<double>::infinity();
  // Interior vertices within this many edges of the region border are frozen
  // too: the stitched mesh then carries the original surface along every
  // seam, and the seam pass, which measures against the stitched mesh,
  // measures against the true original there.
  int strip_rings = 0;
  // The attribute-aware cost (--attribute-weight): the weights, the job's
  // attribute layout (names, types, roles; stitch/job_attributes.h's
  // layout_attributes) and the input's bounding-box diagonal, so every
  // region weighs alike. No weight: geometry only.
  AttributeWeights attribute_weights;
  MeshAttributes attribute_layout;
  double diagonal = 0;
};

// Step 1. `options.keep_fraction` is the global share; the floor is half of it.
RegionCurve region_curve(const RegionData& region, const RegionSimplifyOptions& options);

// Step 2. A curve is summarised by its running-maximum cost after every
// `stride`-th collapse and after the last one (memory: collapses / stride),
// so the split is exact to `stride` collapses per region; the seam pass
// reaches the exact global target anyway.
struct CurveSamples {
  std::vector<std::size_t> counts;  // collapses done at each sample
  std::vector<double> values;       // running-max cost at that point (non-decreasing)
};
CurveSamples sample_curve(const std::vector<double>& costs, std::size_t stride = 16);
// How many leading collapses of each curve to keep: one threshold t on the
// running-max cost, the smallest whose kept collapses sum to at least
// `needed` (everything, when the curves do not reach it).
std::vector<std::size_t> split_by_threshold(const std::vector<CurveSamples>& curves, std::size_t needed);

// Replays the first `collapses` collapses of `curve` on the region, then,
// when `fit.iterations` > 0, runs the fitting pass on the result
// (local_simplify/fitting_pass.h): every vertex the region stage froze stays (the
// border, the copies, the strip of `strip_rings`), the others move toward
// the region's own faces plus halo. Stats: fit_flips, fit_seconds.
MeshPiece replay_region(const RegionData& region, const RegionCurve& curve, std::size_t collapses,
                        const FittingPassOptions& fit = {}, int strip_rings = 0);

// Both steps for a single region at its own share (tests, one-region jobs).
MeshPiece simplify_region(const RegionData& region, const RegionSimplifyOptions& options);

}  // namespace meshsimp
