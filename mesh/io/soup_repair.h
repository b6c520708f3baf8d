// SPDX-License-Identifier: Apache-2.0
// The reader's soup made a mesh: polygons fan-split, degenerate and duplicate
// triangles dropped, windings made consistent, non-manifold spots cut.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "mesh/io/mesh_io.h"
#include "mesh/io/openmesh_import.h"
#include "mesh/io/scan.h"

namespace meshsimp::io {

// Flips faces so that every edge shared by exactly two faces is used in
// opposite directions, walking each patch (faces joined by such edges)
// breadth-first from its first face; a patch where more than half the faces
// would flip is flipped the other way instead, keeping the file's majority
// winding. Edges with three or more faces are not walked. Returns the number
// of faces flipped. Deterministic: depends only on the face order.
std::size_t orient_consistently(std::vector<std::array<int, 3>>& triangles);

// The soup's polygons as triangles: indices and coordinates checked,
// polygons fan-split, degenerate and duplicate triangles dropped (counted).
std::vector<std::array<int, 3>> soup_triangles(const std::string& path, const SoupImporter& soup, ReadReport* report);

// soup_triangles, reoriented, unreferenced vertices removed, linked by OpenMesh.
// `source`, when given, receives the soup vertex of every mesh vertex.
TriMesh build_mesh(const std::string& path, const SoupImporter& soup, ReadReport* report,
                   std::vector<std::uint32_t>* source = nullptr);

// Replaces OpenMesh's float positions by ours when they are the same numbers.
void refine_positions(SoupImporter* soup, const Precheck& check);

}  // namespace meshsimp::io
