// SPDX-License-Identifier: Apache-2.0
#include "stitch/seam_pass.h"

#include "mesh/soup_mesh.h"

namespace meshsimp {

TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result) {
  SoupMesh soup = build_soup_mesh(stitched.positions, stitched.triangles);
  SimplifyOptions engine = options;
  engine.target_ratio = 0;  // a ratio of the input is the caller's to convert
  engine.frozen.clear();
  const SimplifyResult r = simplify(soup.mesh, engine);
  if (result) *result = r;
  return plain_mesh(std::move(soup));
}

}  // namespace meshsimp
