// SPDX-License-Identifier: Apache-2.0
// The final mesh written from its pieces, never merged: for a job whose
// output is larger than the region budget (the seam rounds reached the
// target, so no in-core pass runs).
//
// The bytes are those of the in-memory path (stitch_pieces, build_soup_mesh,
// twinned_mesh, write_mesh to a binary PLY): vertices by global id, each
// once; faces in piece order. A vertex's place in the file is the number of
// smaller ids present (a bitmap over the ids with a count per 512 bits), so
// both fixed-size sections are written as the pieces are read: faces in
// order, positions through a bounded buffer sorted by place before each
// flush. Written under a temporary name, fsync'ed and renamed into place
// (mesh/atomic_file.h). The in-memory path writes other bytes only for a
// result OpenMesh cannot link without vertex copies (a non-manifold edge or
// vertex across pieces): there it also drops duplicate and degenerate faces,
// which this writer keeps. The engine's results link (every job output the
// tests and benchmarks wrote both ways was the same bytes).
// Memory: 1 bit per id up to the largest (plus 1/64 for the counts), the
// buffer (`buffer_vertices` x 32 bytes) and one piece.
#pragma once

#include <cstddef>
#include <string>

#include "stitch/seam_rounds.h"

namespace meshsimp {

struct WrittenPieces {
  std::size_t vertices = 0, faces = 0;  // distinct vertices the faces use; faces
  std::size_t most_faces_held = 0;      // the largest piece
};
// What write_pieces_ply would write, without writing (one pass).
WrittenPieces count_pieces(const PieceSource& pieces);
// `path` must name a .ply file (binary little-endian, double coordinates:
// what write_mesh writes by default). OutputError when it cannot be written.
WrittenPieces write_pieces_ply(const PieceSource& pieces, const std::string& path,
                               std::size_t buffer_vertices = std::size_t(1) << 20);

}  // namespace meshsimp
