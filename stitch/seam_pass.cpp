#include "stitch/seam_pass.h"

#include "stitch/soup_mesh.h"

namespace meshsimp {

TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result) {
  SoupMesh soup = build_soup_mesh(stitched.positions, stitched.triangles);
  soup.mesh.remove_property(soup.source);
  soup.mesh.remove_property(soup.tag);
  SimplifyOptions engine = options;
  engine.frozen.clear();
  engine.target_ratio = 0;  // a ratio of the input is the caller's to convert
  SimplifyResult r = simplify(soup.mesh, engine);
  if (result) *result = r;
  return std::move(soup.mesh);
}

}  // namespace meshsimp
