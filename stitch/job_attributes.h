// SPDX-License-Identifier: Apache-2.0
// Attributes out of core (colours, normals, texture coordinates, scalars,
// materials; mesh/attributes.h). The job's manifest holds their layout
// (names, types, roles, materials: no values); the region files hold every
// input vertex's values (RegionData::attributes) and a cut mesh's wedge
// fields. The regions, stitch and seam pass move geometry only (a cut mesh's
// seam copies frozen in regions and seam rounds, collapsed together in the
// seam pass, stitch/seam_pass.h); the values are given to the output once,
// at the end, by the in-core rule (distance/transfer_attributes.h): a vertex
// that never moved keeps its own values, a moved one takes the ORIGINAL
// surface's values at its closest point there, within its own chart for a
// cut mesh; then an uncut mesh's colours and scalars are fitted by least
// squares as in core (local_simplify/fit_attributes.h). The original is read region by region (each original face is
// the own face of exactly one region), so memory is the output plus one
// region; regions are visited in index order and a closer point replaces
// the best only when strictly closer, so the values do not depend on threads
// or ranks.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "distance/transfer_attributes.h"
#include "mesh/attributes.h"
#include "storage/job_store.h"

namespace meshsimp {

// The manifest's `attributes`: the layout of `attributes` (values left out)
// and whether the mesh is cut at texture wedges. Empty object: geometry only.
nlohmann::json attribute_layout(const MeshAttributes& attributes, bool cut);
// Back: the properties, materials, libraries and dropped names, no values.
// Throws InputError for a damaged layout.
MeshAttributes layout_attributes(const nlohmann::json& layout);
bool layout_is_cut(const nlohmann::json& layout);
// Whether the output carries anything besides geometry.
bool layout_has_attributes(const nlohmann::json& layout);

// The attributes of `mesh` (the job's output, `ids[v]` the global id of
// vertex handle v, UINT64_MAX for a deleted one), from the `regions` region
// files `load(r)` returns. Indexed by vertex handle, ready for write_mesh.
MeshAttributes transfer_job_attributes(const nlohmann::json& layout, std::size_t regions,
                                       const std::function<RegionData(std::size_t)>& load, const TriMesh& mesh,
                                       const std::vector<std::uint64_t>& ids, const TransferOptions& options = {});

}  // namespace meshsimp
