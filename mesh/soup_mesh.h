// SPDX-License-Identifier: Apache-2.0
// Triangle soup -> OpenMesh: the one place that links faces OpenMesh refuses
// (used by the file reader, mesh/io/soup_repair.cpp, and for region and
// stitched meshes). Faces are added in order and a face OpenMesh cannot link
// (non-manifold edge or vertex) gets copies of as few corners as make it fit,
// so the surface is kept and only connectivity is cut there.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

// Adds the triangle v[0], v[1], v[2]. When OpenMesh cannot link it (an edge
// that already has two faces, the same directed edge twice, or a vertex whose
// fan has no free gap) it tries copies of one corner, then two, then all
// three (which always works: an isolated triangle). The copies keep the
// original positions. A copy made for a failed attempt is reused by the next
// attempt and stays in the mesh, isolated, when the face ends up without it.
struct FaceCopies {
  bool split = false;                // the face needed copies
  int used = 0;                      // bit k: the face uses copies[k]
  OpenMesh::VertexHandle copies[3];  // every copy made (invalid: none)
};
FaceCopies add_face_with_copies(TriMesh& mesh, const OpenMesh::VertexHandle v[3]);

// Every mesh vertex records the soup vertex it stands for.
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

// The same mesh with every copied soup vertex and its copies marked as twins
// (mesh/twin_vertices.h): the writer then writes the soup's vertices as given.
TriMesh twinned_mesh(SoupMesh soup);

}  // namespace meshsimp
