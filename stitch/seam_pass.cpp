// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_pass.h"

#include "mesh/soup_mesh.h"

namespace meshsimp {

TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result) {
  // The copies the soup builder makes at non-manifold spots are twins
  // (mesh/twin_vertices.h): the engine collapses each group as one vertex
  // and the writer writes it once, as in core.
  TriMesh mesh = twinned_mesh(build_soup_mesh(stitched.positions, stitched.triangles));
  SimplifyOptions engine = options;
  engine.target_ratio = 0;  // a ratio of the input is the caller's to convert
  engine.frozen.clear();
  const SimplifyResult r = simplify(mesh, engine);
  if (result) *result = r;
  return mesh;
}

}  // namespace meshsimp
