// SPDX-License-Identifier: Apache-2.0
// The readers' attributes (mesh/attributes.h) through the soup to the mesh.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/attributes.h"
#include "mesh/io/openmesh_import.h"
#include "mesh/io/scan.h"

namespace meshsimp::io {

// An OBJ with attributes, or a PLY with per-corner texture coordinates
// (check.obj.any): its soup from our pass, one soup vertex per position, or
// per (position, vt, usemtl) when it has texture coordinates or materials
// (the cut: out->position); colours, normals and texture coordinates per
// soup vertex into `out`, whose properties per position (a PLY's) become
// per soup vertex.
void build_obj_wedges(const Precheck& check, SoupImporter* soup, MeshAttributes* out);

// A cut mesh's file positions the weld joins (`welded_to`, per soup vertex:
// build_mesh's, regardless of the wedges' attributes) become one position:
// the smallest of them. Wedges of different file positions at one point
// (e.g. a texture seam the file holds as two vertex rows) are then copies of
// one position: they stay together and are written as one `v`.
void join_welded_positions(const std::vector<int>& welded_to, MeshAttributes* a);

// Properties (and wedge positions, materials) per soup vertex -> per mesh
// vertex, `source` giving each mesh vertex's soup vertex (build_mesh).
void attributes_per_mesh_vertex(const std::vector<std::uint32_t>& source, MeshAttributes* a);

}  // namespace meshsimp::io
