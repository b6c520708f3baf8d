// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_pass.h"

#include "mesh/soup_mesh.h"
#include "mesh/twin_vertices.h"

namespace meshsimp {

TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result,
                  std::vector<std::uint64_t>* ids) {
  // The copies the soup builder makes at non-manifold spots are twins
  // (mesh/twin_vertices.h): the engine collapses each group as one vertex
  // and the writer writes it once, as in core.
  SoupMesh soup = build_soup_mesh(stitched.positions, stitched.triangles);
  TriMesh& mesh = soup.mesh;
  SimplifyOptions engine = options;
  engine.target_ratio = 0;  // a ratio of the input is the caller's to convert
  engine.frozen.clear();
  const bool cut = !stitched.position.empty();
  OpenMesh::VPropHandleT<std::uint32_t> twin;
  if (soup.split_faces > 0 || cut) mesh.add_property(twin, kTwinProperty);
  const auto reader_twins = [&] {  // the soup's copies of one stitched vertex
    for (const auto v : mesh.vertices()) {
      const std::uint32_t s = mesh.property(soup.source, v);
      mesh.property(twin, v) = soup.split_source[s] ? s : kNoTwin;
    }
  };
  if (cut) {
    // A cut job (texture seams, material borders): every copy of a position
    // joins one twin group, so the copies collapse together along the seam,
    // as local_simplify/simplify_attributes.h does in core; the soup's
    // non-manifold copies of a vertex are copies of its position too.
    for (const auto v : mesh.vertices()) {
      const std::uint32_t s = mesh.property(soup.source, v);
      mesh.property(twin, v) =
          stitched.wedge[s] || soup.split_source[s] ? static_cast<std::uint32_t>(stitched.position[s]) : kNoTwin;
    }
    engine.twins_join_manifold = true;
  } else if (soup.split_faces > 0) {
    reader_twins();
  }
  const SimplifyResult r = simplify(mesh, engine);
  if (result) *result = r;
  // The writer merges only the soup's copies (one vertex of the surface);
  // the copies of a seam keep their own texture coordinates.
  if (cut) {
    if (soup.split_faces > 0)
      reader_twins();
    else
      mesh.remove_property(twin);
  }
  if (ids) {
    ids->assign(mesh.n_vertices(), UINT64_MAX);
    for (const auto v : mesh.vertices()) (*ids)[v.idx()] = stitched.ids[mesh.property(soup.source, v)];
  }
  mesh.remove_property(soup.source);
  return std::move(mesh);
}

}  // namespace meshsimp
