// SPDX-License-Identifier: Apache-2.0
// simplify() for a mesh that carries attributes (mesh/attributes.h): the
// copies at texture seams and material borders are frozen (the seams stay
// exactly), then every output vertex takes the original's attributes at its
// closest point (distance/transfer_attributes.h). The engine itself is the
// geometry-only one: with no attributes this is simplify().
#pragma once

#include "distance/transfer_attributes.h"
#include "local_simplify/simplify.h"
#include "mesh/attributes.h"

namespace meshsimp {

// `carried` receives the output's attributes, indexed by its vertex handles
// (empty when `attributes` is).
SimplifyResult simplify_with_attributes(TriMesh& mesh, SimplifyOptions options, const MeshAttributes& attributes,
                                        const TransferOptions& transfer, MeshAttributes* carried);

}  // namespace meshsimp
