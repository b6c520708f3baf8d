// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/simplify_attributes.h"

#include "distance/surface_index.h"

namespace meshsimp {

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
  const std::vector<std::uint8_t> seams = seam_vertices(attributes);
  if (!seams.empty()) {
    if (options.frozen.empty()) options.frozen.assign(seams.size(), 0);
    for (std::size_t v = 0; v < seams.size(); ++v) options.frozen[v] |= seams[v];
  }
  const SimplifyResult result = simplify(mesh, options);
  std::vector<std::uint32_t> from(mesh.n_vertices());
  for (const auto v : mesh.vertices()) from[v.idx()] = mesh.property(origin, v);
  mesh.remove_property(origin);
  const SurfaceIndex index(original);
  *carried = transfer_attributes(original, attributes, index, mesh, from, transfer);
  return result;
}

}  // namespace meshsimp
