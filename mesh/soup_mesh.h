// Triangle soup -> OpenMesh, for region and stitched meshes. Like read_mesh's
// builder (whose version is private to the reader): faces are added in order
// and a face OpenMesh cannot link (non-manifold edge or vertex) gets copies of
// as few corners as make it fit, so the surface is kept and only connectivity
// is cut there. Every mesh vertex records the soup vertex it stands for.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct SoupMesh {
  TriMesh mesh;
  OpenMesh::VPropHandleT<std::uint32_t> source;  // soup vertex of each mesh vertex
  std::size_t split_faces = 0;                   // faces that needed vertex copies
  std::vector<std::uint8_t> split_source;        // per soup vertex: 1 if it was copied
};

// positions: 3 doubles per soup vertex; triangles: 3 indices per face, kept
// in order (face f of the mesh is soup face f). Isolated soup vertices are
// left out.
SoupMesh build_soup_mesh(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles);

// The same mesh without the builder's bookkeeping properties (for output).
TriMesh plain_mesh(SoupMesh soup);

}  // namespace meshsimp
