// SPDX-License-Identifier: Apache-2.0
// Twins: the copies the reader makes of a non-manifold vertex (OpenMesh's
// halfedge kernel cannot hold a vertex or edge with more than one fan, so the
// reader cuts it, mesh/soup_mesh.h) stay one vertex of the surface. Every copy
// carries the same group id in the vertex property named kTwinProperty; a
// vertex that was not copied has kNoTwin. The engine never moves a twin on
// its own, and removes one alone only where its piece keeps another copy
// (local_simplify/vertex_kind.h); the writer merges each
// group back into one vertex, so the output is connected where the input was.
#pragma once

#include <cstdint>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

inline constexpr const char* kTwinProperty = "meshsimp:twin";
inline constexpr std::uint32_t kNoTwin = UINT32_MAX;

// The mesh's twin property, or an invalid handle when it has none.
inline OpenMesh::VPropHandleT<std::uint32_t> twin_property(const TriMesh& mesh) {
  OpenMesh::VPropHandleT<std::uint32_t> prop;
  if (!mesh.get_property_handle(prop, kTwinProperty)) return OpenMesh::VPropHandleT<std::uint32_t>();
  return prop;
}

}  // namespace meshsimp
