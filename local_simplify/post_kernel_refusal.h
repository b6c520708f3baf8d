// SPDX-License-Identifier: Apache-2.0
// The shape rules of a collapse's post-kernel (simplify.h, "Validity"): no
// face may become degenerate or turn by more than max_normal_angle_deg.
#pragma once

#include <vector>

#include "local_simplify/collapse_kernel.h"

namespace meshsimp {

// Refusal::degenerate, Refusal::flip, or Refusal::none, for the moved corner at p.
Refusal post_kernel_refusal(const TriMesh& mesh, const std::vector<PostFace>& post, const Vec3& p,
                            double max_normal_angle_deg);

}  // namespace meshsimp
