// SPDX-License-Identifier: Apache-2.0
// Stitching: merges region results into one mesh by global vertex id.
//
// A vertex that several results contain (a frozen seam vertex) becomes one
// vertex; since it was frozen in every region it has the same position in
// each, which stitch checks (a mismatch is a logic error and throws). Faces
// keep their region's orientation. Because each region kept its border
// polyline vertex for vertex, the merged faces close up: no cracks, no
// duplicated seam vertices, and a closed input gives a closed output.
//
// Output order: vertices by global id, faces by region then by their order in
// the region result, so the bytes depend only on the results, never on which
// region finished first. `frozen` marks seam vertices (those the seam pass
// should release). Memory: the merged mesh plus one result at a time.
#pragma once

#include <functional>
#include <vector>

#include "storage/job_store.h"

namespace meshsimp {

// `load(i)` returns the i-th of `count` pieces.
MeshPiece stitch_pieces(std::size_t count, const std::function<MeshPiece(std::size_t)>& load);

}  // namespace meshsimp
