// SPDX-License-Identifier: Apache-2.0
// `meshsimp info` for a PLY file too big to read in core: the same counts,
// taken in streaming passes in bounded memory (the partitioner's: a 64 MiB
// vertex block cache over a scratch copy of the positions, sorts of at most
// `memory_bytes` spilling to run files, and one bit per input vertex and one
// per input triangle).
//
// Passes: (1) decode: positions to DIR/vertices.bin, triangles (polygons
// fan-split, those with a repeated corner dropped) to DIR/triangles.bin and
// their sorted corners to a sort that finds exact duplicates (the first in
// file order is kept, as read_mesh does); (2) the bounding box of the vertices
// the kept triangles use; (3) the kept triangles in file order: area,
// degenerate faces (mesh/bounding_box.h's limit) and their edges into a
// sort; (4) the sorted edges: edges, boundary (one face) and non-manifold
// (three or more) edges.
//
// What it does not do, and read_mesh does: weld vertices at the same
// position, orient faces consistently, cut non-manifold edges and vertices
// into copies. So the counts equal `info`'s in core for a file that needs
// none of that (no two used vertices at one position, no edge with three or
// more faces, no vertex with two fans, windings consistent); otherwise they
// are the file's own (e.g. a non-manifold edge is counted as such, not as the
// boundary edges its copies become). Boundary loops, components and
// non-manifold vertices are not counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct StreamStats {
  std::uint64_t file_vertices = 0;
  std::uint64_t vertices = 0, faces = 0, edges = 0;  // used vertices, kept triangles, distinct edges
  std::uint64_t boundary_edges = 0, nonmanifold_edges = 0;
  std::uint64_t degenerate_faces = 0;  // zero area (degenerate_area_limit)
  std::uint64_t polygons_triangulated = 0, degenerate_faces_dropped = 0, duplicate_faces_dropped = 0;
  std::uint64_t unreferenced_vertices_removed = 0;
  std::uint64_t trailing_bytes_ignored = 0;  // after the declared records (ReadReport)
  Vec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  double bbox_diagonal = 0, area = 0;
};

struct StreamStatsOptions {
  std::size_t cache_bytes = 64u << 20;   // vertex block cache
  std::size_t memory_bytes = 64u << 20;  // each sort's in-memory batch
};

// Reads the PLY file `path` (PlyStream: every check of the reader applies)
// using the directory `scratch_dir` (created, and removed with what it holds
// afterwards). Throws InputError for a bad input (as read_mesh would: no
// faces, all faces degenerate, coordinates out of range), OutputError when
// the scratch directory cannot be written.
StreamStats stream_stats(const std::string& path, const std::string& scratch_dir,
                         const StreamStatsOptions& options = {});

}  // namespace meshsimp
