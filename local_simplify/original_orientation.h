// SPDX-License-Identifier: Apache-2.0
// Validity rules against the original surface's orientation (simplify.h,
// "Validity"), checked when a candidate reaches the top of the queue (once
// per collapse, not once per evaluation); a refused edge waits for its
// neighbourhood to change, as an invalid one does.
#pragma once

#include <vector>

#include "local_simplify/collapse_kernel.h"

namespace meshsimp {

class SurfaceIndex;

// Whether a post-kernel face that did not oppose the original comes to
// oppose it (opposes_surface: what `meshsimp check --reference` counts as a
// flipped face; the metrics' own fold rules sample differently and let a few
// through: dragon_vrip_res3 at 2% without the fit, 5). vertex_d2: the
// vertices' squared distances to the original when known (search bounds),
// else nullptr.
bool turns_against_original(const TriMesh& mesh, const SurfaceIndex& original, const std::vector<PostFace>& post,
                            const Vec3& p, const std::vector<double>* vertex_d2);

// Whether a post-kernel face, the moved corner at p, has its centroid over an
// original triangle facing the other way (the fold check of a cost that has
// no samples of its own: qem), or, with `turns`, turns_against_original;
// each face's centroid is searched once for both rules (a third of their
// searches at every qem collapse).
bool folds_or_turns_against_original(const TriMesh& mesh, const SurfaceIndex& original,
                                     const std::vector<PostFace>& post, const Vec3& p,
                                     const std::vector<double>* vertex_d2, bool turns);

}  // namespace meshsimp
