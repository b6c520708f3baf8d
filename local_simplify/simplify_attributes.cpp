// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/simplify_attributes.h"

#include <unordered_map>

#include "distance/surface_index.h"
#include "local_simplify/fit_attributes.h"
#include "mesh/twin_vertices.h"

namespace meshsimp {

std::vector<std::uint32_t> seam_groups(const MeshAttributes& attributes) {
  std::vector<std::uint32_t> group;
  if (!attributes.cut()) return group;
  std::unordered_map<std::uint32_t, std::uint32_t> copies;
  for (const std::uint32_t p : attributes.position) ++copies[p];
  group.resize(attributes.position.size());
  for (std::size_t v = 0; v < group.size(); ++v) {
    const std::uint32_t p = attributes.position[v];
    group[v] = copies[p] > 1 ? p : kNoTwin;
  }
  return group;
}

SimplifyResult simplify_with_attributes(TriMesh& mesh, SimplifyOptions options, const MeshAttributes& attributes,
                                        const TransferOptions& transfer, MeshAttributes* carried) {
  *carried = MeshAttributes();
  if (attributes.empty()) return simplify(mesh, options);
  const TriMesh original = mesh;
  // Each vertex remembers the input vertex it descends from (the engine
  // compacts the mesh at the end).
  OpenMesh::VPropHandleT<std::uint32_t> origin;
  mesh.add_property(origin);
  for (const auto v : mesh.vertices()) mesh.property(origin, v) = static_cast<std::uint32_t>(v.idx());
  // Seams and material borders: every copy of one position joins one twin
  // group for the engine (the reader's non-manifold copies of a wedge are
  // copies of its position too), so the copies collapse together, along the
  // seam, and stay at one position. The writers must not merge them (each
  // keeps its own texture coordinate): the reader's groups come back after.
  const std::vector<std::uint32_t> groups = seam_groups(attributes);
  auto twin = twin_property(mesh);
  std::vector<std::uint32_t> reader_twin;
  if (!groups.empty()) {
    if (twin.is_valid()) {
      reader_twin.resize(mesh.n_vertices());
      for (const auto v : mesh.vertices()) reader_twin[v.idx()] = mesh.property(twin, v);
    } else {
      mesh.add_property(twin, kTwinProperty);
    }
    for (const auto v : mesh.vertices()) mesh.property(twin, v) = groups[v.idx()];
    options.twins_join_manifold = true;
  }
  const SimplifyResult result = simplify(mesh, options);
  std::vector<std::uint32_t> from(mesh.n_vertices());
  for (const auto v : mesh.vertices()) from[v.idx()] = mesh.property(origin, v);
  mesh.remove_property(origin);
  if (!groups.empty()) {
    if (reader_twin.empty())
      mesh.remove_property(twin);
    else
      for (const auto v : mesh.vertices()) mesh.property(twin, v) = reader_twin[from[v.idx()]];
  }
  const SurfaceIndex index(original);
  *carried = transfer_attributes(original, attributes, index, mesh, from, transfer);
  fit_attributes(original, attributes, index, mesh, carried);
  return result;
}

}  // namespace meshsimp
