// Simplifies one partitioned region with its boundary frozen.
//
// The region's own faces and its halo go into one mesh; every boundary
// vertex (shared with another region), every halo vertex and every vertex
// the soup builder had to copy (non-manifold spots) is frozen. The engine
// never moves or removes a frozen vertex and never collapses an edge between
// two frozen vertices, so halo faces stay exactly as they were and the
// region's border polyline survives vertex for vertex: neighbouring results
// meet without cracks. The halo is there because the engine measures AMQE and
// SMQE against the mesh it is given: with the halo, samples near the border
// find the true original surface on the far side instead of an artificial
// mesh boundary (until the engine takes a separate reference surface, see
// docs/pipeline.md). Side effects of the halo in the engine's bookkeeping:
// its faces count in F_original and F_current (the sampling level
// floor(log4(F_o/F_s)) is slightly lower) and its area in the running RMS.
//
// Target: `keep_fraction` of the region's free (interior) vertices, rounded
// to nearest; frozen vertices are not counted. `max_error` as in
// SimplifyOptions applies per region (the same threshold everywhere).
//
// The result holds the region's own faces only, vertices sorted by global id
// (so the bytes do not depend on OpenMesh's internal order), `frozen` = 1 for
// boundary vertices. Deterministic: a function of the region and options.
#pragma once

#include "local_simplify/simplify.h"
#include "storage/job_store.h"

namespace meshsimp {

struct RegionSimplifyOptions {
  SimplifyOptions engine;  // metric and engine parameters; its targets and frozen mask are ignored
  double keep_fraction = 0;  // of free vertices; 0 = no count target (max_error only)
  double max_error = std::numeric_limits<double>::infinity();
};

MeshPiece simplify_region(const RegionData& region, const RegionSimplifyOptions& options);

}  // namespace meshsimp
