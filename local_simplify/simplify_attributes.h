// SPDX-License-Identifier: Apache-2.0
// simplify() for a mesh that carries attributes (mesh/attributes.h): the
// copies of a position at a texture seam or material border collapse as one
// twin group (local_simplify/vertex_kind.h), so a seam is simplified along
// itself, both sides together, each copy keeping its side's texture
// coordinate; then every output vertex takes the original's attributes at
// its closest point (distance/transfer_attributes.h). The engine itself is
// the geometry-only one: with no attributes this is simplify().
#pragma once

#include "distance/transfer_attributes.h"
#include "local_simplify/simplify.h"
#include "mesh/attributes.h"

namespace meshsimp {

// Per vertex of a cut mesh, the twin group of its position (the position's
// index) when the position has several copies, kNoTwin otherwise. Empty for
// an uncut mesh.
std::vector<std::uint32_t> seam_groups(const MeshAttributes& attributes);

// `carried` receives the output's attributes, indexed by its vertex handles
// (empty when `attributes` is).
SimplifyResult simplify_with_attributes(TriMesh& mesh, SimplifyOptions options, const MeshAttributes& attributes,
                                        const TransferOptions& transfer, MeshAttributes* carried);

}  // namespace meshsimp
