// SPDX-License-Identifier: Apache-2.0
// The reader's soup made a mesh: polygons fan-split, degenerate and duplicate
// triangles dropped, coincident vertices welded, windings made consistent,
// non-manifold spots cut into twins that stay one vertex (mesh/twin_vertices.h).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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

// For each soup vertex, the vertex it is welded to: the first vertex in file
// order among those `used` within `tolerance` of it (a chain of near points
// joins the first one it meets; exact positions when tolerance is 0), and of
// the same `weld_class` when given (e.g. texture wedges stay apart).
// Vertices not used map to themselves. Deterministic.
std::vector<int> weld_map(const std::vector<Vec3>& points, const std::vector<std::uint8_t>& used, double tolerance,
                          const std::vector<std::uint32_t>* weld_class = nullptr);

// soup_triangles, welded (ReadOptions; only within a weld class when
// given), reoriented, unreferenced vertices removed, linked by OpenMesh.
// Non-manifold edges and vertices are cut into copies (mesh/soup_mesh.h);
// when any copy is made, every copied vertex and its copies carry one group
// id in the twin property (mesh/twin_vertices.h), so the engine and the
// writer keep them one vertex. `source`, when given, receives the soup
// vertex of every mesh vertex; `welded_to` the soup vertex each soup vertex
// would be welded to if it had no weld class (itself when none; empty when
// welding is off): where a cut mesh's positions join.
TriMesh build_mesh(const std::string& path, const SoupImporter& soup, ReadReport* report,
                   std::vector<std::uint32_t>* source = nullptr, const ReadOptions& options = {},
                   const std::vector<std::uint32_t>* weld_class = nullptr, std::vector<int>* welded_to = nullptr);

// Replaces OpenMesh's float positions by ours when they are the same numbers.
void refine_positions(SoupImporter* soup, const Precheck& check);

}  // namespace meshsimp::io
