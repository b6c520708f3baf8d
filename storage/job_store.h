// SPDX-License-Identifier: Apache-2.0
// The job store: everything the out-of-core pipeline keeps on disk, in one
// directory. Layout, datasets and versions are in docs/storage.md; in short:
//
//   DIR/manifest.h5               input identity, options, region count, stage
//   DIR/regions/region_NNNNN.h5   one partitioned region (input of a worker)
//   DIR/results/result_NNNNN.h5   that region simplified ("done" = it verifies)
//   DIR/results/result_NNNNN.error  why the last attempt failed, if it did
//   DIR/stitched.h5               all results merged by global vertex id
//
// Every file is written under a temporary name and renamed into place, so a
// kill leaves either the old state or the complete new file. Nothing but the
// partition step writes the manifest, so processes working on different
// regions never write the same file. Every file carries a checksum over its
// whole image (storage/hdf5_io.h) and names its job and slot (region index);
// a file that fails either is reported as StoreCorrupt and recomputed by the
// caller, or the caller says which stage to re-run.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "storage/hdf5_io.h"

namespace meshsimp {

// Bumped whenever a file of the store changes meaning; a job directory of
// another version is refused, never half-read (the versions: docs/storage.md).
constexpr std::uint64_t kJobFormatVersion = 6;

// An input file by size and content hash. The hash is a 64-bit FNV-1a variant
// over the file's raw bytes taken 8 at a time (plus an xor-shift per word):
// one read of the file at memory speed, so every `simplify --job` call can
// check it. Not cryptographic; it guards against mixing inputs, not attacks.
struct InputIdentity {
  std::string path;
  std::uint64_t size = 0;
  std::uint64_t hash = 0;
};
// Throws InputError when the file cannot be read.
InputIdentity identify_input(const std::string& path);
std::string hex64(std::uint64_t value);

// What a job computes; fixed when it is partitioned, stored in the manifest.
struct JobOptions {
  std::size_t region_faces =
      125000;                   // at most this many own faces per region (default: bench/pipeline_bench.sh regionsize)
  double halo_width = 4;        // halo reach, in mean input edge lengths
  int strip_rings = 0;          // frozen rings inside each region border (region/region_simplify.h)
  std::string metric = "smqe";  // the engine's default
  // Global targets, as for `meshsimp simplify`; 0 / infinity = unset.
  double ratio = 0;
  std::size_t target_vertices = 0, target_faces = 0;
  // As given on the command line: "" unset, "0.5" model units, "0.1%" of the
  // bounding-box diagonal (resolved with the manifest's bbox_diagonal).
  std::string max_error;
  int optimize_placement = 0, min_subdivision = 1, max_subdivision = 4;
  // The engine's schedule (SimplifyOptions::qem_until): collapses by qem
  // until a region (or seam cell) is down to this multiple of its share of
  // the target, then by `metric`; 0 = `metric` throughout. In the options
  // (and the job key) only when set, so older jobs keep their key.
  double qem_until = 0;
  // --attribute-weight's text (local_simplify/attribute_cost.h), "" = geometry
  // only; the regions weigh the attributes. Kept and keyed only when set.
  std::string attribute_weight;
  // The engine's fitting pass (SimplifyOptions::fit_iterations, flip_rounds,
  // fit_quartic), run on every replayed region with its border frozen
  // (local_simplify/fitting_pass.h) and in the final seam pass; 0 = none. In the
  // options (and the job key) only when set, so older jobs keep their key.
  int fit_iterations = 0;
  int flip_rounds = 3;
  double fit_quartic = 2;

  nlohmann::json to_json() const;
  static JobOptions from_json(const nlohmann::json& j);
  bool operator==(const JobOptions& o) const { return to_json() == o.to_json(); }
};

struct Manifest;
// A --max-error text ("" unset, "0.5" model units, "0.1%" of the bbox
// diagonal) in model units, infinity when unset: for jobs and in core. Throws OptionError.
double resolve_max_error(const std::string& text, double bbox_diagonal);

struct Manifest {
  std::uint64_t format_version = kJobFormatVersion;
  std::string meshsimp_version;
  InputIdentity input;
  JobOptions options;
  std::string state;  // "partitioning" or "partitioned"
  std::uint64_t region_count = 0;
  std::uint64_t input_vertices = 0;  // referenced vertices (what a ratio is of)
  std::uint64_t input_faces = 0;     // triangles after fan-splitting and dropping degenerate ones
  double bbox_diagonal = 0, mean_edge = 0;
  // What the input carries besides geometry (mesh/attributes.h), values left
  // out: names, types and roles of the vertex properties (their values are in
  // the region files, in this order), whether the mesh is cut at texture
  // wedges, the materials and material libraries, what is not carried.
  nlohmann::json attributes = nlohmann::json::object();
};

// What ties a file to its job: the input's hash and the job's options,
// hashed together. Region, result and stitched files carry it (and region
// and result files their region index), so a file of another job, another
// input or another slot is refused as damaged instead of read.
std::uint64_t job_key(const Manifest& manifest);

// Paths inside a job directory.
std::string manifest_path(const std::string& dir);
std::string region_path(const std::string& dir, std::size_t region);
std::string result_path(const std::string& dir, std::size_t region);
std::string error_path(const std::string& dir, std::size_t region);
// The stitched mesh, one piece per region (region r's result replayed to the
// job's threshold): it is never merged on disk, so no stage holds it whole.
std::string stitched_dir(const std::string& dir);
std::string stitched_path(const std::string& dir, std::size_t region);
// Seam round files: `kind` "region" (a cell as a region), "curve" (its
// collapse curve), "piece" (the cell replayed: the next round's input).
// Their slot attribute is seam_slot(round, cell), never a region index.
std::string seam_dir(const std::string& dir);
std::string seam_path(const std::string& dir, std::size_t round, std::size_t cell, const char* kind);
std::size_t seam_slot(std::size_t round, std::size_t cell);
std::string seam_round_path(const std::string& dir, std::size_t round);  // the round's SeamRoundIndex

// Creates DIR, DIR/regions and DIR/results as needed. Throws OutputError, or
// InputError when DIR exists with other files and no manifest (not a job).
void make_job_directory(const std::string& dir);
// Removes the files in `dir` (names starting with '.' are kept; errors are
// ignored: what is left is overwritten or removed by the next attempt).
void remove_files_in(const std::string& dir);
// Removes NAME.tmp-* files (mesh/atomic_file.h) in DIR, DIR/regions and
// DIR/results: what killed runs leave. Only safe while no other process
// writes in DIR (JobLock calls it when it has the directory to itself).
void remove_temporary_files(const std::string& dir);
void write_manifest(const std::string& dir, const Manifest& manifest);
bool manifest_exists(const std::string& dir);
// Throws InputError (with what to do) for a missing manifest, a damaged one,
// or one of another format version.
Manifest read_manifest(const std::string& dir);

// Vertex roles in a region.
enum VertexRole : std::uint8_t {
  kInterior = 0,  // used by faces of this region only
  kBoundary = 1,  // shared with another region: frozen
  kHaloOnly = 2,  // used only by halo faces: frozen, not part of the output
};

// A region as the partitioner writes it. Vertex arrays are parallel; faces
// index them (local indices). `triangles` are the region's own faces, `halo`
// original faces of neighbouring regions near this one (reference surface).
struct RegionData {
  std::vector<double> positions;               // 3 per vertex
  std::vector<std::uint64_t> ids;              // global vertex id: index in the input
  std::vector<std::uint8_t> roles;             // VertexRole
  std::vector<std::uint32_t> triangles, halo;  // 3 per face
  // Attributes (empty for a geometry-only job): the original values, K per
  // vertex in the manifest's order; for a mesh cut at texture wedges the file
  // position each vertex is a copy of, whether that position has several
  // copies (a seam or material border vertex: frozen like a region border),
  // its chart (connected piece of the cut mesh) and material (UINT32_MAX: none).
  // Seam-round cells carry `position` and `wedge` only.
  std::vector<double> attributes;
  std::vector<std::uint64_t> position;
  std::vector<std::uint8_t> wedge;
  std::vector<std::uint32_t> chart, material;
  std::size_t vertex_count() const { return ids.size(); }
};
void write_region(const std::string& path, const RegionData& region, std::uint64_t job_key, std::size_t index);
// Throws StoreCorrupt, also for a region file of another job or index.
RegionData read_region(const std::string& path, std::uint64_t job_key, std::size_t index);

// A simplified piece of the mesh (a region result, or the stitched mesh):
// vertices keep their global ids, `frozen` marks the seam vertices.
struct MeshPiece {
  std::vector<double> positions;
  std::vector<std::uint64_t> ids;
  std::vector<std::uint8_t> frozen;
  std::vector<std::uint32_t> triangles;
  // A cut job's `position` and `wedge` per vertex (RegionData), empty otherwise.
  std::vector<std::uint64_t> position;
  std::vector<std::uint8_t> wedge;
  nlohmann::json stats;  // what produced it (counts, stop reason, error estimate)
  std::size_t vertex_count() const { return ids.size(); }
  std::size_t face_count() const { return triangles.size() / 3; }
};
// `job_key` ties the file to its job: a piece of another job is refused.
// `index` (SIZE_MAX: none) is its slot: the region of a stitched piece, seam_slot for a seam round's.
void write_piece(const std::string& path, const MeshPiece& piece, std::uint64_t job_key,
                 std::size_t index = SIZE_MAX);
MeshPiece read_piece(const std::string& path, std::uint64_t job_key,
                     std::size_t index = SIZE_MAX);  // throws StoreCorrupt

// True when `path` exists and reads back completely with a valid checksum.
bool piece_is_valid(const std::string& path, std::uint64_t job_key, std::size_t index = SIZE_MAX);

// A seam round's cells, written once every cell's region file is: their
// number and the counts the round's target split needs.
struct SeamRoundIndex {
  std::uint64_t cells = 0;
  std::uint64_t vertices = 0, faces = 0;  // of the round's input
  std::uint64_t free_vertices = 0;        // on no cut border
  std::uint64_t seam_vertices = 0, seam_vertices_kept = 0;
  std::uint64_t most_faces_held = 0;
};
void write_seam_round(const std::string& path, const SeamRoundIndex& index, std::uint64_t job_key, std::size_t round);
// False when the file is missing or fails verification (the round is then cut again).
bool read_seam_round(const std::string& path, std::uint64_t job_key, std::size_t round, SeamRoundIndex* index);

// A region's collapse sequence as the engine committed it (its audit trail),
// run past the region's share of the target: the region's error-vs-count
// curve. Vertex indices are those of the region mesh built by
// build_soup_mesh (mesh/soup_mesh.h), so the sequence can be replayed.
struct RegionCurve {
  std::vector<std::uint32_t> removed, kept;  // one per collapse
  std::vector<double> positions;             // 3 per collapse: where `kept` moved
  std::vector<double> costs;                 // the engine's cost of each collapse
  std::uint64_t free_vertices = 0;           // vertices the region may remove
  nlohmann::json stats;
  std::size_t size() const { return costs.size(); }
};
void write_curve(const std::string& path, const RegionCurve& curve, std::uint64_t job_key, std::size_t index);
// Throws StoreCorrupt, also for the curve of another job or region.
RegionCurve read_curve(const std::string& path, std::uint64_t job_key, std::size_t index);
bool curve_is_valid(const std::string& path, std::uint64_t job_key, std::size_t index);

}  // namespace meshsimp
