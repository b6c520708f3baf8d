// SPDX-License-Identifier: Apache-2.0
// Seam rounds: the seam pass in memory bounded by the region size.
//
// The stitched mesh holds every seam at the original density plus the region
// interiors at the target density, so it grows with the input (the seams'
// length) and, for a large target, with the output. It is never held whole:
// it stays on disk as pieces (one per region, then one per cell of the last
// round) that are read one at a time. A seam round treats those pieces like
// the input of the region stage:
//   - seam_round_cells cuts the mesh into cells of at most `budget` faces by
//     a k-d tree over face centroids, built level by level in streaming
//     passes over the pieces. Each split is the candidate, among 33 between
//     the 25% and 75% face-count quantiles of a sample of its node's faces,
//     with the fewest current seam vertices (frozen in their piece) within
//     one interior edge length, so the old seams lie inside the new cells and
//     are released there. The sample holds at most 2 x budget faces per pass
//     (every s-th face of the nodes being split; s = 1, exact, once they hold
//     that few); a cell's size is always counted exactly, and a cell over the
//     budget is split again.
//   - seam_cell_region gathers one cell as a region (region/region_simplify.h)
//     by reading the pieces near it: its own faces (centroid in the cell),
//     its cut border frozen (vertices that faces of another cell use too),
//     and as halo the other faces and the original seam band within `margin`
//     of its box. Memory: that region plus one piece.
//   - the caller (pipeline/pipeline.cpp) runs region_curve on every cell,
//     one cost threshold over all curves, replays the cells and writes them
//     as the next round's pieces. The cut borders become the next round's
//     seams, so the next round's cuts move off them.
// Deterministic: pieces in index order, faces in piece order, cells in k-d
// order (low side first), ties broken by stream position; thread count and
// ranks do not matter.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "region/region_simplify.h"
#include "stitch/seam_reference.h"
#include "storage/job_store.h"

namespace meshsimp {

using Box = std::array<double, 6>;  // min xyz, max xyz

// A mesh held as pieces that share their frozen vertices by global id:
// `load(i)` returns piece i of `count`.
struct PieceSource {
  std::size_t count = 0;
  std::function<MeshPiece(std::size_t)> load;
};

// Mean length of the edges between two unfrozen vertices (each counted once;
// such an edge lies inside one piece), 0 when there are none.
double interior_edge_length(const PieceSource& pieces);

// A round's cells: the k-d tree and what each cell holds.
struct SeamCells {
  struct Node {
    int axis = -1;      // -1: a leaf
    double plane = 0;   // centroid[axis] < plane: low side
    std::uint32_t low = 0, high = 0, cell = 0;
  };
  std::vector<Node> nodes;                 // nodes[0] is the root
  std::vector<std::size_t> faces;          // per cell: faces whose centroid it holds
  std::vector<Box> extent;                 // per cell: box of those faces' corners
  std::vector<Box> piece_box;              // per piece: box of its vertices
  std::size_t input_faces = 0;
  double width = 0;                        // interior edge length (seam distance, margin unit)
  std::size_t passes = 0, most_faces_held = 0;  // streaming passes; samples + one piece, at most
  std::uint32_t locate(const double* centroid) const;
  std::size_t count() const { return faces.size(); }
};
SeamCells seam_round_cells(const PieceSource& pieces, std::size_t budget);

// Face f of `piece`'s centroid, the same arithmetic wherever a face is placed.
void face_centroid(const MeshPiece& piece, std::size_t f, double* centroid);

struct SeamCellCounts {
  std::size_t free_vertices = 0;   // own vertices on no cut border (removable)
  std::size_t owned_vertices = 0;  // own vertices counted here (a shared one by its lowest cell): sums to the mesh's
  std::size_t seam_vertices = 0;   // owned vertices frozen in their piece (old seams)
  std::size_t seam_vertices_kept = 0;  // of those, on this round's cut border
  std::size_t faces_held = 0;      // region faces (own + halo) plus the largest piece read
};
// Cell `cell` as a region: own faces in stream order, vertices in the order
// they first appear there (then halo vertices), cut-border vertices kBoundary.
RegionData seam_cell_region(const PieceSource& pieces, const SeamCells& cells, std::uint32_t cell,
                            const SeamReference& band, double margin, SeamCellCounts* counts = nullptr);

// Collapses still needed for the targets: 0 when one is met or none is
// given, SIZE_MAX when only max_error is given.
std::size_t collapses_needed(std::size_t vertices, std::size_t faces, std::size_t target_vertices,
                             std::size_t target_faces, bool max_error_given);

struct SeamRoundReport {
  std::size_t cells = 0;
  std::size_t seam_vertices = 0;       // frozen in the input of the round
  std::size_t seam_vertices_kept = 0;  // of those, on a cut border of this round (still frozen)
  std::size_t input_vertices = 0, input_faces = 0, vertices = 0, faces = 0;
  std::size_t most_faces_held = 0;  // the largest working set of one task (cut pass, cell, replay), in faces
  double seconds = 0;
};

}  // namespace meshsimp
