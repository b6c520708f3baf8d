// SPDX-License-Identifier: Apache-2.0
// The partitioner: splits an input mesh into spatial regions of at most
// `region_faces` faces each and writes them into a job directory
// (storage/job_store.h), in bounded memory.
//
// Passes (PLY input, streamed with partition/ply_stream.h):
//   1. vertices -> DIR/scratch/vertices.bin (doubles); faces (fan-split,
//      faces with a repeated corner dropped) -> DIR/scratch/faces.bin as
//      corner ids plus a float centroid, looked up through a fixed-size block
//      cache over vertices.bin. Then the exact weld of the in-core reader:
//      referenced vertices at one position become the first of them (an
//      external sort of the positions; faces.bin rewritten).
//   2. k-d tree over face centroids, balanced by face count: each pass over
//      faces.bin histograms (4096 bins) every node still to split along the
//      longest axis of its cell; a node of c faces becomes k = ceil(c / N')
//      leaves (N' = 0.99 N), its left child taking floor(k/2)/k of the faces.
//      A histogram bin too coarse to place the split within 0.2% is refined
//      in the next pass. Leaves, in depth-first order, are the regions.
//   3. faces.bin again: each face goes to the region holding its centroid,
//      and to the halo of every other region whose cell, grown by
//      halo_width mean edge lengths, holds the centroid. Records go to one
//      scratch file per region.
//   4. per region: exact duplicate faces dropped (a duplicate has the same
//      centroid, hence the same region, so this is global), vertices
//      gathered in id order, roles assigned, region file written.
// Memory: the block cache (64 MiB), the tree, one region at a time, and one
// 4-byte region label per input vertex (it finds the vertices used by
// several regions; the weld's one 4-byte id per vertex is freed before).
//
// Global vertex ids are indices in the PLY file. Other formats (OBJ, OFF,
// STL) are read in memory with read_mesh first (its repairs apply and the ids
// are indices in its result), then follow the same passes.
//
// Vertices used by faces of more than one region get role kBoundary (frozen
// while regions are simplified); vertices of halo faces only get kHaloOnly.
//
// Attributes (mesh/attributes.h) go with their vertices: per file vertex a
// record of its values (and, for a mesh cut at texture wedges, its position,
// wedge flag, chart and material) in DIR/scratch/extras.bin, copied into each
// region file for the region's vertices. A streamed PLY's vertex scalars are
// read as read_mesh reads them, and its weld, like read_mesh's, joins only
// vertices whose values are equal too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "mesh/attributes.h"

namespace meshsimp {

struct PartitionOptions {
  std::size_t region_faces = 125000;  // the default, chosen by bench/pipeline_bench.sh regionsize
  double halo_width = 4;              // in mean input edge lengths; 0 = no halo
  std::size_t cache_bytes = 64u << 20;
  std::uint64_t job_key = 0;  // written into every region file (storage/job_store.h)
  std::function<void(double)> progress;  // fraction of the work done
};

struct PartitionSummary {
  std::size_t regions = 0;
  std::uint64_t input_vertices = 0;  // referenced by a kept face
  std::uint64_t file_vertices = 0;
  std::uint64_t input_faces = 0;  // kept triangles
  std::uint64_t boundary_vertices = 0;
  std::uint64_t halo_faces = 0;  // summed over regions
  std::uint64_t degenerate_faces_dropped = 0, duplicate_faces_dropped = 0, polygons_triangulated = 0;
  std::uint64_t trailing_bytes_ignored = 0;  // after the declared records (ReadReport); the CLI warns
  std::uint64_t vertices_welded = 0;         // at the position of an earlier referenced vertex (ReadReport)
  std::size_t largest_region = 0, smallest_region = 0;  // own faces
  std::size_t tree_passes = 0;
  double bbox_diagonal = 0, mean_edge = 0;
  bool streamed = false;  // false: went through read_mesh
  // What the input carries besides geometry, values left out (they go into
  // the region files: RegionData::attributes and the wedge arrays).
  MeshAttributes attributes;
  bool cut = false;  // cut at texture wedges (read_mesh's MeshAttributes::cut())
  double seconds = 0;
  // CPU time (user + system) of each pass: reading the input, the k-d tree,
  // assigning faces, writing the region files.
  struct {
    double read = 0, tree = 0, assign = 0, regions = 0;
  } cpu_seconds;
};

// Writes DIR/regions/region_NNNNN.h5 for every region (the caller writes the
// manifest). Throws InputError for a bad input, OutputError when the job
// directory cannot be written, OptionError for region_faces == 0.
PartitionSummary partition_mesh(const std::string& input, const std::string& dir, const PartitionOptions& options);

}  // namespace meshsimp
