// SPDX-License-Identifier: Apache-2.0
#include "pipeline/pipeline.h"

#include <sys/stat.h>
#include <unistd.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "distance/surface_index.h"
#include "local_simplify/attribute_cost.h"
#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/writer.h"
#include "mesh/soup_mesh.h"
#include "region/region_simplify.h"
#include "stitch/job_attributes.h"
#include "stitch/piece_cache.h"
#include "stitch/seam_pass.h"
#include "stitch/seam_reference.h"
#include "stitch/seam_rounds.h"
#include "stitch/stitch.h"
#include "stitch/write_pieces.h"
#include "storage/job_lock.h"

namespace meshsimp {

namespace {

// Rounds are a safety net, not a search: each releases almost every seam.
constexpr int kMaxSeamRounds = 8;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

void say(const NoteFn& note, const std::string& text) {
  if (note) note(text);
}

Manifest read_partitioned(const std::string& dir) {
  Manifest m = read_manifest(dir);
  if (m.state != "partitioned")
    throw InputError(dir + ": the partition did not finish; re-run `meshsimp job partition " + m.input.path + " " +
                     dir + "`");
  return m;
}

// Region file r of the job, or StoreCorrupt saying which stage rebuilds it.
RegionData load_region(const std::string& dir, const Manifest& m, std::size_t r) {
  try {
    return read_region(region_path(dir, r), job_key(m), r);
  } catch (const StoreCorrupt& e) {
    throw StoreCorrupt(std::string(e.what()) + "; the partition is damaged: re-run `meshsimp job partition " +
                       m.input.path + " " + dir + "` (it partitions again)");
  }
}

// The job's input may not be overwritten by its output (then the job could
// never resume): the same file (device and inode) is refused, --overwrite or not.
void refuse_job_input_as_output(const Manifest& m, const std::string& output) {
  struct stat in {}, out {};
  if (::stat(output.c_str(), &out) == 0 && ::stat(m.input.path.c_str(), &in) == 0 && in.st_dev == out.st_dev &&
      in.st_ino == out.st_ino)
    throw OutputError(output + ": is the job's input (" + m.input.path + "); refusing to overwrite it");
}

SimplifyOptions engine_options(const JobOptions& o) {
  SimplifyOptions e;
  e.metric = parse_metric(o.metric);
  e.optimize_placement = o.optimize_placement;
  e.min_subdivision = o.min_subdivision;
  e.max_subdivision = o.max_subdivision;
  e.qem_until = o.qem_until;
  return e;
}

// The fitting pass of a replayed region (local_simplify/fitting_pass.h).
FittingPassOptions region_fit(const JobOptions& o) { return {o.fit_iterations, o.flip_rounds, o.fit_quartic}; }

// The share of free vertices a region keeps: the global target as a fraction
// of the input, the smallest when several targets are given (the first
// reached stops, as in core).
double keep_fraction(const Manifest& m) {
  const JobOptions& o = m.options;
  double f = 0;
  auto take = [&](double x) { f = f > 0 ? std::min(f, x) : x; };
  if (o.ratio > 0) take(o.ratio);
  if (o.target_vertices > 0 && m.input_vertices > 0)
    take(static_cast<double>(o.target_vertices) / static_cast<double>(m.input_vertices));
  if (o.target_faces > 0 && m.input_faces > 0)
    take(static_cast<double>(o.target_faces) / static_cast<double>(m.input_faces));
  return std::min(f, 1.0);
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, [&](const std::string& tmp) {
    errno = 0;
    std::ofstream out(tmp);
    out << text << '\n';
    out.close();
    if (!out) throw OutputError(path + ": cannot write: " + std::strerror(errno ? errno : EIO));
  });
}

// The stitched pieces and the seam rounds made from them.
void remove_stale_stitch(const std::string& dir) {
  remove_files_in(stitched_dir(dir));
  remove_files_in(seam_dir(dir));
}

void make_directory(const std::string& path) {
  if (::mkdir(path.c_str(), 0777) != 0 && errno != EEXIST)
    throw OutputError(path + ": cannot create the directory: " + std::strerror(errno));
}

// The piece at `path` when it exists and verifies (else it is recomputed).
std::optional<MeshPiece> valid_piece(const std::string& path, std::uint64_t key, std::size_t slot) {
  if (!file_exists(path)) return std::nullopt;
  try {
    return read_piece(path, key, slot);
  } catch (const StoreCorrupt&) {
    return std::nullopt;
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

PartitionStage job_partition(const std::string& input, const std::string& dir, const JobOptions& options,
                             const ProgressFn& progress, const NoteFn& note) {
  const auto start = std::chrono::steady_clock::now();
  PartitionStage stage;
  resolve_max_error(options.max_error, 1);  // a bad --max-error is refused before any work (OptionError)
  if (!options.attribute_weight.empty()) {
    // What is weighed must be in the input: refused now, not by every region.
    SimplifyOptions names_only;
    weigh_attributes(attribute_names(input), parse_attribute_weights(options.attribute_weight), 1, input,
                     &names_only);
  }
  make_job_directory(dir);  // the lock file lives in it
  const JobLock lock(dir, JobLock::Mode::exclusive);
  say(note, "identifying " + input);
  const InputIdentity id = identify_input(input);
  if (manifest_exists(dir)) {
    const Manifest old = read_manifest(dir);
    if (old.input.size != id.size || old.input.hash != id.hash)
      throw InputError(dir + ": job directory belongs to another input (" + old.input.path + ", " +
                       std::to_string(old.input.size) + " bytes, hash " + hex64(old.input.hash) + "; " + input +
                       " has " + std::to_string(id.size) + " bytes, hash " + hex64(id.hash) +
                       "); use a new directory or delete this one");
    if (!(old.options == options))
      throw InputError(dir + ": job directory was made with other options (" + old.options.to_json().dump() + " vs " +
                       options.to_json().dump() + "); use a new directory or delete this one");
    if (old.state == "partitioned") {
      bool intact = true;
      for (std::size_t r = 0; r < old.region_count && intact; ++r) {
        try {
          read_region(region_path(dir, r), job_key(old), r);
        } catch (const StoreCorrupt& e) {
          say(note, std::string(e.what()) + "; partitioning again");
          intact = false;
        }
      }
      if (intact) {
        stage.manifest = old;
        stage.reused = true;
        return stage;
      }
    }
  }
  make_job_directory(dir);
  Manifest m;
  m.meshsimp_version = MESHSIMP_VERSION;
  m.input = id;
  // Absolute, so that `job finish` run from elsewhere still recognises the
  // input it must not overwrite.
  m.input.path = std::filesystem::absolute(input).lexically_normal().string();
  m.options = options;
  m.state = "partitioning";
  write_manifest(dir, m);
  PartitionOptions po;
  po.region_faces = options.region_faces;
  po.halo_width = options.halo_width;
  po.job_key = job_key(m);
  po.progress = progress;
  // Files of an earlier (interrupted or damaged) partition are stale now.
  remove_files_in(dir + "/regions");
  remove_files_in(dir + "/results");
  remove_stale_stitch(dir);
  say(note, "partitioning " + input + " into regions of at most " + std::to_string(options.region_faces) + " faces");
  stage.summary = partition_mesh(input, dir, po);
  m.state = "partitioned";
  m.region_count = stage.summary.regions;
  m.input_vertices = stage.summary.input_vertices;
  m.input_faces = stage.summary.input_faces;
  m.bbox_diagonal = stage.summary.bbox_diagonal;
  m.mean_edge = stage.summary.mean_edge;
  m.attributes = attribute_layout(stage.summary.attributes, stage.summary.cut);
  write_manifest(dir, m);
  stage.manifest = m;
  stage.summary.seconds = seconds_since(start);
  return stage;
}

RegionsStage job_simplify_regions(const std::string& dir, const std::vector<std::size_t>& regions,
                                  const ProgressFn& progress, const NoteFn& note) {
  const auto start = std::chrono::steady_clock::now();
  const JobLock lock(dir, JobLock::Mode::shared);
  const Manifest m = read_partitioned(dir);
  const std::uint64_t key = job_key(m);
  std::vector<std::size_t> todo;
  RegionsStage stage;
  std::vector<std::size_t> wanted = regions;
  if (wanted.empty())
    for (std::size_t r = 0; r < m.region_count; ++r) wanted.push_back(r);
  // `--region 2 --region 2` is region 2 once, not two threads writing one file.
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  for (std::size_t r : wanted) {
    if (r >= m.region_count)
      throw OptionError("--region " + std::to_string(r) + ": the job has regions 0.." +
                        std::to_string(m.region_count - 1));
    const std::string path = result_path(dir, r);
    if (curve_is_valid(path, key, r)) {
      ++stage.already_done;
      continue;
    }
    if (file_exists(path)) {
      ++stage.recomputed_damaged;
      say(note, path + ": damaged (checksum or truncation); recomputing region " + std::to_string(r));
    }
    todo.push_back(r);
  }
  stage.total = wanted.size();
  // New region results make a stitched mesh from older ones stale.
  if (!todo.empty()) remove_stale_stitch(dir);
  RegionSimplifyOptions ro;
  ro.engine = engine_options(m.options);
  ro.keep_fraction = keep_fraction(m);
  ro.strip_rings = m.options.strip_rings;
  ro.max_error = resolve_max_error(m.options.max_error, m.bbox_diagonal);
  // The attribute-aware cost weighs in the regions, which hold the values;
  // seam cells and the seam pass hold geometry only (docs/attributes.md).
  if (!m.options.attribute_weight.empty()) {
    ro.attribute_weights = parse_attribute_weights(m.options.attribute_weight);
    ro.attribute_layout = layout_attributes(m.attributes);
    ro.diagonal = m.bbox_diagonal;
  }
  std::mutex mutex;  // guards stage.errors and the callbacks
  std::atomic<std::size_t> finished{0};
  // Largest regions first would balance better, but the order does not
  // change any result; index order keeps the log readable.
  tbb::parallel_for(
      std::size_t(0), todo.size(),
      [&](std::size_t i) {
        const std::size_t r = todo[i];
        try {
          const RegionData region = load_region(dir, m, r);
          const RegionCurve curve = region_curve(region, ro);
          write_curve(result_path(dir, r), curve, key, r);
          std::remove(error_path(dir, r).c_str());
        } catch (const OutputError&) {
          throw;  // disk full or unwritable: stop the stage, keep finished regions
        } catch (const std::exception& e) {
          const std::string why = e.what();
          try {
            write_text_atomically(error_path(dir, r), why);
          } catch (const std::exception&) {}
          std::lock_guard<std::mutex> lock(mutex);
          stage.errors.push_back("region " + std::to_string(r) + ": " + why);
        }
        const std::size_t n = ++finished;
        std::lock_guard<std::mutex> lock(mutex);
        if (progress) progress(static_cast<double>(n) / static_cast<double>(todo.size()));
      },
      tbb::simple_partitioner());
  stage.computed = todo.size() - stage.errors.size();
  std::sort(stage.errors.begin(), stage.errors.end());
  stage.seconds = seconds_since(start);
  return stage;
}

// The stitched mesh as pieces, one per region: region r's piece in
// DIR/stitched/piece_r.h5, read one at a time (an InputError names a missing
// or damaged piece and `job stitch`).
PieceSource stitched_pieces(const std::string& dir, const Manifest& m) {
  const std::uint64_t key = job_key(m);
  return {static_cast<std::size_t>(m.region_count), [dir, key](std::size_t r) {
            try {
              return read_piece(stitched_path(dir, r), key, r);
            } catch (const StoreCorrupt& e) {
              throw InputError(file_exists(stitched_path(dir, r))
                                   ? std::string(e.what()) + "; run `meshsimp job stitch " + dir + "` again"
                                   : dir + ": not stitched yet; run `meshsimp job stitch " + dir + "`");
            }
          }};
}

namespace {

// Region r's stitched piece: its curve replayed to `collapses` (capped at the
// curve's length), the fitting pass, written to DIR/stitched/piece_r.h5.
MeshPiece stitch_region(const std::string& dir, const Manifest& m, std::size_t r, std::size_t collapses) {
  const std::uint64_t key = job_key(m);
  const RegionData region = load_region(dir, m, r);
  const RegionCurve curve = read_curve(result_path(dir, r), key, r);
  MeshPiece piece =
      replay_region(region, curve, std::min(collapses, curve.size()), region_fit(m.options), m.options.strip_rings);
  write_piece(stitched_path(dir, r), piece, key, r);
  return piece;
}

}  // namespace

void job_stitch_region(const std::string& dir, std::size_t region, std::size_t collapses) {
  const JobLock lock(dir, JobLock::Mode::shared);
  const Manifest m = read_partitioned(dir);
  if (region >= m.region_count)
    throw OptionError("stitch region " + std::to_string(region) + ": the job has regions 0.." +
                      std::to_string(m.region_count - 1));
  stitch_region(dir, m, region, collapses);
}

StitchStage job_stitch(const std::string& dir, const NoteFn& note, const RegionReplays& region_replays) {
  const auto start = std::chrono::steady_clock::now();
  const JobLock lock(dir, JobLock::Mode::shared);
  const Manifest m = read_partitioned(dir);
  const std::uint64_t key = job_key(m);
  StitchStage stage;
  // Counts: a seam vertex is in every piece that uses it; the seam ids (8
  // bytes per seam vertex and piece) are the one array here that follows the
  // input. Each piece is counted from its one read (a resumed stitch) or as
  // it is replayed.
  std::vector<std::size_t> faces(m.region_count), free_vertices(m.region_count);
  std::vector<std::vector<std::uint64_t>> seams(m.region_count);
  const auto count = [&](std::size_t r, const MeshPiece& p) {
    faces[r] = p.face_count();
    for (std::size_t v = 0; v < p.vertex_count(); ++v)
      if (p.frozen[v])
        seams[r].push_back(p.ids[v]);
      else
        ++free_vertices[r];
  };
  std::vector<char> valid(m.region_count, 0);
  tbb::parallel_for(
      std::size_t(0), static_cast<std::size_t>(m.region_count),
      [&](std::size_t r) {
        if (const std::optional<MeshPiece> p = valid_piece(stitched_path(dir, r), key, r)) {
          count(r, *p);
          valid[r] = 1;
        }
      },
      tbb::simple_partitioner());
  std::vector<std::size_t> todo;
  for (std::size_t r = 0; r < m.region_count; ++r)
    if (!valid[r]) todo.push_back(r);
  stage.reused = todo.empty();
  if (!todo.empty()) {
    std::vector<std::size_t> missing;
    for (std::size_t r = 0; r < m.region_count; ++r)
      if (!curve_is_valid(result_path(dir, r), key, r)) missing.push_back(r);
    if (!missing.empty()) {
      std::string list;
      for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
      if (missing.size() > 10) list += ", ...";
      throw InputError(dir + ": " + std::to_string(missing.size()) + " of " + std::to_string(m.region_count) +
                       " regions are not simplified (or damaged): " + list + "; run `meshsimp job simplify " + dir +
                       " --all`");
    }
    // One cost threshold for all regions (region/region_simplify.h), then
    // each region's curve replayed up to its share, in parallel, each piece
    // written as it is done: the stitched mesh is never merged.
    std::vector<CurveSamples> samples(m.region_count);
    std::size_t free_total = 0;
    for (std::size_t r = 0; r < m.region_count; ++r) {
      const RegionCurve c = read_curve(result_path(dir, r), key, r);
      samples[r] = sample_curve(c.costs);
      free_total += c.free_vertices;
    }
    const double keep = keep_fraction(m);
    std::size_t needed = SIZE_MAX;  // max_error only: keep every recorded collapse
    if (keep > 0)
      needed = free_total - std::min<std::size_t>(free_total, std::llround(keep * static_cast<double>(free_total)));
    const std::vector<std::size_t> k = split_by_threshold(samples, needed);
    samples.clear();
    say(note, "replaying " + std::to_string(todo.size()) + " regions to one cost threshold");
    make_directory(stitched_dir(dir));
    make_directory(seam_dir(dir));
    remove_files_in(seam_dir(dir));  // rounds cut from older pieces
    if (region_replays) {
      std::vector<std::size_t> collapses(todo.size());
      for (std::size_t i = 0; i < todo.size(); ++i) collapses[i] = k[todo[i]];
      region_replays(todo, collapses);
      tbb::parallel_for(
          std::size_t(0), todo.size(),
          [&](std::size_t i) {
            const std::size_t r = todo[i];
            const std::optional<MeshPiece> p = valid_piece(stitched_path(dir, r), key, r);
            if (!p)
              throw InputError(stitched_path(dir, r) +
                               ": missing or damaged after the replays; run `meshsimp job stitch " + dir + "` again");
            count(r, *p);
          },
          tbb::simple_partitioner());
    } else {
      tbb::parallel_for(
          std::size_t(0), todo.size(),
          [&](std::size_t i) { count(todo[i], stitch_region(dir, m, todo[i], k[todo[i]])); },
          tbb::simple_partitioner());
    }
  }
  std::vector<std::uint64_t> all_seams;
  for (std::size_t r = 0; r < m.region_count; ++r) {
    stage.faces += faces[r];
    stage.vertices += free_vertices[r];
    all_seams.insert(all_seams.end(), seams[r].begin(), seams[r].end());
    std::vector<std::uint64_t>().swap(seams[r]);
  }
  std::sort(all_seams.begin(), all_seams.end());
  stage.seam_vertices = static_cast<std::size_t>(std::unique(all_seams.begin(), all_seams.end()) - all_seams.begin());
  stage.vertices += stage.seam_vertices;
  stage.seconds = seconds_since(start);
  return stage;
}

namespace {

// job_finish, step 1: the engine with the job's global targets, the numbers
// the in-core command would use on the whole input.
SimplifyOptions finish_engine_options(const Manifest& m, const ProgressFn& progress) {
  SimplifyOptions engine = engine_options(m.options);
  const JobOptions& o = m.options;
  engine.target_vertices = o.target_vertices;
  if (o.ratio > 0)
    engine.target_vertices =
        std::max<std::size_t>(engine.target_vertices,
                              static_cast<std::size_t>(std::llround(o.ratio * static_cast<double>(m.input_vertices))));
  engine.target_faces = o.target_faces;
  engine.max_error = resolve_max_error(o.max_error, m.bbox_diagonal);
  // The seam pass ends with the fitting pass too: it moves the vertices its
  // collapses placed (and, less, the regions' fitted ones) toward the
  // reference, the original along the seams.
  engine.fit_iterations = o.fit_iterations;
  engine.flip_rounds = o.flip_rounds;
  engine.fit_quartic = o.fit_quartic;
  engine.progress = progress;
  return engine;
}

// Step 2: the original faces near the seams, what amqe/smqe measure against
// there (empty for qem or reference_rings == 0). `stitched_rings` gets how
// many rings of stitched faces along the seams the band replaces.
SeamReference original_seam_band(const std::string& dir, const Manifest& m, const PieceSource& stitched,
                                 const SimplifyOptions& engine, int reference_rings, const NoteFn& note,
                                 int* stitched_rings, FinishStage* stage) {
  SeamReference band;
  *stitched_rings = 0;
  if (engine.metric == Metric::qem || reference_rings == 0) return band;
  // The original band reaches 3 interior (stitched) edge lengths from a
  // seam, the excluded stitched faces 2 rings, so the two overlap instead
  // of leaving a gap. The band is capped at twice the region budget (the
  // region stage holds two regions at once with 2 threads; memory should
  // follow the region size, not the input); a narrower band excludes fewer
  // stitched rings.
  const double q = std::max(1.0, interior_edge_length(stitched) / m.mean_edge);  // stitched edge in original rings
  if (reference_rings < 0) reference_rings = static_cast<int>(std::clamp(std::ceil(3 * q), 2.0, 256.0));
  const auto load = [&](std::size_t r) { return load_region(dir, m, r); };
  reference_rings = seam_band_rings(m.region_count, load, reference_rings, 2 * m.options.region_faces);
  *stitched_rings = std::clamp(static_cast<int>(reference_rings / (1.5 * q)), 0, 2);
  say(note, "measuring the seam pass against the original faces within " + std::to_string(reference_rings) +
                " rings of the seams");
  // reference_rings == 0: not even one ring fits; against the stitched mesh alone.
  if (reference_rings > 0) band = seam_band(m.region_count, load, reference_rings);
  stage->reference_rings = reference_rings;
  return band;
}

// Cell `c` of seam round `round` as written by its cut; a damaged one makes
// the next run cut the round again.
RegionData seam_cell(const std::string& dir, std::uint64_t key, std::size_t round, std::size_t c) {
  try {
    return read_region(seam_path(dir, round, c, "region"), key, seam_slot(round, c));
  } catch (const StoreCorrupt& e) {
    std::remove(seam_round_path(dir, round).c_str());
    throw InputError(std::string(e.what()) + "; run `meshsimp job finish` again (it cuts the round again)");
  }
}

void seam_cell_curve(const std::string& dir, const Manifest& m, std::size_t round, std::size_t c,
                     const RegionSimplifyOptions& ro) {
  const std::uint64_t key = job_key(m);
  const std::string path = seam_path(dir, round, c, "curve");
  if (!curve_is_valid(path, key, seam_slot(round, c)))
    write_curve(path, region_curve(seam_cell(dir, key, round, c), ro), key, seam_slot(round, c));
}

// Step 3, bounded memory: while the stitched mesh is larger than a region,
// seam rounds (stitch/seam_rounds.h) re-cut it with the seams inside the
// cells. Every round works from pieces on disk and leaves its result there
// (DIR/seam/round_R_*), so it resumes after a kill cell by cell: the cells as
// regions (all written before round_R.h5, which records them), their curves,
// then their pieces. `current` becomes the last round's pieces. After a round
// the frozen vertices are cut borders, not seams along the band:
// `stitched_rings` becomes 0.
void run_seam_rounds(const std::string& dir, const Manifest& m, const SeamReference& band,
                     const SimplifyOptions& engine, int max_seam_rounds, const NoteFn& note,
                     const CellCurves& cell_curves, std::shared_ptr<PieceCache>* current, int* stitched_rings,
                     FinishStage* stage) {
  const std::uint64_t key = job_key(m);
  const std::size_t budget = m.options.region_faces;
  // The vertex count of the rounds' input, known once a round has counted
  // it (the stitched pieces repeat their seam vertices): the target may be
  // met already, then no round is cut.
  std::size_t known_vertices = SIZE_MAX;
  for (int round = 0; round < max_seam_rounds; ++round) {
    const auto start = std::chrono::steady_clock::now();
    const std::size_t faces = (*current)->total_faces();
    if (faces <= budget) break;
    const PieceSource pieces = cached_pieces(*current);
    if (known_vertices != SIZE_MAX &&
        collapses_needed(known_vertices, faces, engine.target_vertices, std::max(engine.target_faces, budget * 9 / 10),
                         std::isfinite(engine.max_error)) == 0)
      break;
    const auto path = [&](const char* kind, std::size_t c) { return seam_path(dir, round, c, kind); };
    const auto slot = [&](std::size_t c) { return seam_slot(round, c); };
    SeamRoundIndex index;
    if (!read_seam_round(seam_round_path(dir, round), key, round, &index)) {
      say(note, "seam round " + std::to_string(round + 1) + ": " + std::to_string(faces) +
                    " faces, more than the region budget (" + std::to_string(budget) + "); cutting it into cells");
      make_directory(seam_dir(dir));
      const SeamCells cells = seam_round_cells(pieces, budget);
      std::vector<SeamCellCounts> counts(cells.count());
      const double margin = 4 * cells.width;
      tbb::parallel_for(
          std::size_t(0), cells.count(),
          [&](std::size_t c) {
            const RegionData region =
                seam_cell_region(pieces, cells, static_cast<std::uint32_t>(c), band, margin, &counts[c]);
            write_region(path("region", c), region, key, slot(c));
          },
          tbb::simple_partitioner());
      index.cells = cells.count();
      index.faces = cells.input_faces;
      index.most_faces_held = cells.most_faces_held;
      for (const SeamCellCounts& n : counts) {
        index.vertices += n.owned_vertices;
        index.free_vertices += n.free_vertices;
        index.seam_vertices += n.seam_vertices;
        index.seam_vertices_kept += n.seam_vertices_kept;
        index.most_faces_held = std::max<std::uint64_t>(index.most_faces_held, n.faces_held);
      }
      write_seam_round(seam_round_path(dir, round), index, key, round);
    }
    // A round only needs to bring the mesh within the budget; what is left
    // goes to the in-core pass, which sees every vertex free and the global
    // order (on fandisk, 9 regions, 10%: a round run to the target itself
    // gave +31% two-sided RMS over the in-core seam pass).
    const std::size_t needed =
        collapses_needed(index.vertices, index.faces, engine.target_vertices,
                         std::max(engine.target_faces, budget * 9 / 10), std::isfinite(engine.max_error));
    if (needed == 0) break;
    RegionSimplifyOptions ro;
    ro.engine = engine_options(m.options);
    ro.max_error = engine.max_error;
    ro.keep_fraction = 0;  // max_error only: run to max_error, keep all
    if (needed != SIZE_MAX && index.free_vertices > 0)
      ro.keep_fraction =
          std::clamp(1.0 - static_cast<double>(needed) / static_cast<double>(index.free_vertices), 1e-9, 1.0);
    const auto region_of = [&](std::size_t c) { return seam_cell(dir, key, round, c); };
    if (cell_curves) {
      cell_curves(round, index.cells, ro.keep_fraction);
    } else {
      tbb::parallel_for(
          std::size_t(0), static_cast<std::size_t>(index.cells),
          [&](std::size_t c) { seam_cell_curve(dir, m, round, c, ro); }, tbb::simple_partitioner());
    }
    std::vector<CurveSamples> samples(index.cells);
    for (std::size_t c = 0; c < index.cells; ++c)
      samples[c] = sample_curve(read_curve(path("curve", c), key, slot(c)).costs, 1);
    const std::vector<std::size_t> k = split_by_threshold(samples, needed);
    samples.clear();
    // The next round's input: each piece cached as it is replayed (or from
    // its one read when a resumed round wrote it already).
    auto next = std::make_shared<PieceCache>(dir, static_cast<std::size_t>(index.cells));
    std::vector<std::size_t> kept(index.cells);
    tbb::parallel_for(
        std::size_t(0), static_cast<std::size_t>(index.cells),
        [&](std::size_t c) {
          const RegionCurve curve = read_curve(path("curve", c), key, slot(c));
          kept[c] = std::min(k[c], curve.size());
          std::optional<MeshPiece> piece = valid_piece(path("piece", c), key, slot(c));
          if (!piece) {
            // No fitting pass here: the in-core pass after the rounds fits
            // every vertex (dragon_vrip 1%, 20k-face regions, one round:
            // two-sided RMS 0.02818% without, 0.02822% with a fit per cell).
            piece = replay_region(region_of(c), curve, kept[c]);
            write_piece(path("piece", c), *piece, key, slot(c));
          }
          next->put(c, *piece);
        },
        tbb::simple_partitioner());
    SeamRoundReport report;
    report.cells = index.cells;
    report.seam_vertices = index.seam_vertices;
    report.seam_vertices_kept = index.seam_vertices_kept;
    report.input_vertices = index.vertices;
    report.input_faces = index.faces;
    std::size_t collapses = 0;
    for (std::size_t n : kept) collapses += n;
    report.vertices = index.vertices - collapses;
    known_vertices = report.vertices;
    report.most_faces_held = index.most_faces_held;
    *current = std::move(next);
    report.faces = (*current)->total_faces();
    report.seconds = seconds_since(start);
    stage->rounds.push_back(report);
    stage->most_faces_held = std::max(stage->most_faces_held, report.most_faces_held);
    say(note, "seam round " + std::to_string(round + 1) + ": " + std::to_string(report.cells) + " cells, " +
                  std::to_string(report.seam_vertices - report.seam_vertices_kept) + " of " +
                  std::to_string(report.seam_vertices) + " seam vertices released, " + std::to_string(report.vertices) +
                  " vertices, " + std::to_string(report.faces) + " faces left");
    *stitched_rings = 0;
    if (collapses == 0) break;
  }
}

bool last_faces_over_budget(const PieceSource& pieces, std::size_t budget) {
  std::size_t faces = 0;
  for (std::size_t i = 0; i < pieces.count && faces <= budget; ++i) faces += pieces.load(i).face_count();
  return faces > budget;
}

// A .ply name (any case); write_mesh decides the format by the same extension.
bool is_ply(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".ply";
}

// Step 4: the output mesh. The seam pass to the exact target, measuring
// against the band plus the stitched mesh elsewhere; or, when the result of
// the rounds is itself larger than a region, that result as it is.
TriMesh finish_mesh(const MeshPiece& s, SeamReference band, int stitched_rings, SimplifyOptions engine,
                    std::size_t budget, int max_seam_rounds, const NoteFn& note, FinishStage* stage,
                    std::vector<std::uint64_t>* ids) {
  if (s.face_count() > budget && max_seam_rounds > 0) {
    const std::size_t short_by =
        collapses_needed(s.vertex_count(), s.face_count(), engine.target_vertices, engine.target_faces, false);
    if (short_by == 0) {
      // The rounds reached the count target (or only --max-error was given); no in-core pass.
      say(note, "the simplified mesh has " + std::to_string(s.face_count()) +
                    " faces, more than the region budget; keeping the seam rounds' result");
      stage->seam.input_vertices = stage->seam.vertices = s.vertex_count();
      stage->seam.input_faces = stage->seam.faces = s.face_count();
      // stage->seam.stop stays not_run: the in-core seam pass did not run.
      stage->target_reached = true;
      SoupMesh soup = build_soup_mesh(s.positions, s.triangles);
      if (ids) {
        ids->assign(soup.mesh.n_vertices(), UINT64_MAX);
        for (const auto v : soup.mesh.vertices()) (*ids)[v.idx()] = s.ids[soup.mesh.property(soup.source, v)];
      }
      return twinned_mesh(std::move(soup));
    }
    // The rounds stopped short of the target: small regions leave too many
    // seams frozen (bun_zipper_res3 at 20%, 300-face regions: 514 vertices
    // for 377). Within twice the larger of the budget and the target, the
    // in-core pass finishes: its memory follows the output's size, which this
    // stage holds anyway. Beyond that the region size cannot work: refused,
    // never a silent miss.
    const std::size_t target_faces = engine.target_faces > 0 ? engine.target_faces : 2 * engine.target_vertices;
    if (s.face_count() > 2 * std::max(budget, target_faces))
      throw OptionError("--region-faces " + std::to_string(budget) +
                        " is too small for this job: the seam rounds stopped at " + std::to_string(s.vertex_count()) +
                        " vertices, " + std::to_string(s.face_count()) +
                        " faces, short of the target; partition again into a new directory with --region-faces " +
                        std::to_string(target_faces) + " or more");
    say(note, "the seam rounds stopped " + std::to_string(short_by) +
                  " collapses short of the target; the seam pass finishes in core");
  }
  std::unique_ptr<SurfaceIndex> reference;
  if (stage->reference_rings > 0) {
    add_stitched_faces(band, s, stitched_rings);
    stage->reference_original = band.original_faces;
    stage->reference_stitched = band.stitched_faces;
    reference = std::make_unique<SurfaceIndex>(std::move(band.vertices), std::move(band.triangles));
    engine.reference = reference.get();
  }
  say(note,
      "seam pass on " + std::to_string(s.vertex_count()) + " vertices, " + std::to_string(s.face_count()) + " faces");
  TriMesh mesh = seam_pass(s, engine, &stage->seam, ids);
  stage->target_reached = target_reached(stage->seam.stop);
  return mesh;
}

}  // namespace

void job_seam_cell_curve(const std::string& dir, std::size_t round, std::size_t cell, double keep_fraction) {
  const JobLock lock(dir, JobLock::Mode::shared);
  const Manifest m = read_partitioned(dir);
  RegionSimplifyOptions ro;
  ro.engine = engine_options(m.options);
  ro.max_error = resolve_max_error(m.options.max_error, m.bbox_diagonal);
  ro.keep_fraction = keep_fraction;
  seam_cell_curve(dir, m, round, cell, ro);
}

FinishStage job_finish(const std::string& dir, const std::string& output, const ProgressFn& progress,
                       const NoteFn& note, int reference_rings, int max_seam_rounds, const CellCurves& cell_curves) {
  const auto start = std::chrono::steady_clock::now();
  const JobLock lock(dir, JobLock::Mode::shared);
  const Manifest m = read_partitioned(dir);
  refuse_job_input_as_output(m, output);
  FinishStage stage;
  const SimplifyOptions engine = finish_engine_options(m, progress);
  // Every stitched piece is read from the store once; the passes below read the cache.
  std::shared_ptr<PieceCache> pieces = cache_pieces(stitched_pieces(dir, m), dir);
  int stitched_rings = 0;
  SeamReference band =
      original_seam_band(dir, m, cached_pieces(pieces), engine, reference_rings, note, &stitched_rings, &stage);
  if (max_seam_rounds < 0) max_seam_rounds = kMaxSeamRounds;
  run_seam_rounds(dir, m, band, engine, max_seam_rounds, note, cell_curves, &pieces, &stitched_rings, &stage);
  const PieceSource last = cached_pieces(std::move(pieces));
  const bool attributes = layout_has_attributes(m.attributes);
  {
    const MeshAttributes layout = layout_attributes(m.attributes);
    stage.dropped = layout.dropped;
    for (const std::string& d : unwritable_attributes(layout, output))
      stage.dropped.push_back(d + " (" + output + " cannot hold it)");
  }
  // The rounds reached the target with more faces than the budget: no
  // in-core pass, and a PLY output of geometry alone is written piece by
  // piece (attributes are given from the regions to the merged mesh).
  if (max_seam_rounds > 0 && !attributes && is_ply(output) && last_faces_over_budget(last, m.options.region_faces)) {
    const WrittenPieces counted = count_pieces(last);
    if (collapses_needed(counted.vertices, counted.faces, engine.target_vertices, engine.target_faces, false) == 0) {
      say(note, "the simplified mesh has " + std::to_string(counted.faces) +
                    " faces, more than the region budget; writing the seam rounds' result piece by piece");
      const WrittenPieces written = write_pieces_ply(last, output);
      stage.seam.input_vertices = stage.seam.vertices = written.vertices;
      stage.seam.input_faces = stage.seam.faces = written.faces;
      stage.target_reached = true;  // stage.seam.stop stays not_run: no in-core seam pass
      stage.most_faces_held = std::max(stage.most_faces_held, written.most_faces_held);
      stage.vertices = written.vertices;
      stage.faces = written.faces;
      stage.seconds = seconds_since(start);
      return stage;
    }
  }
  // Within the budget now (unless the rounds stopped short or are off, or
  // the output is not a geometry-only PLY file): merged in memory.
  const MeshPiece s = stitch_pieces(last.count, last.load);
  stage.most_faces_held = std::max(stage.most_faces_held, s.face_count() + band.triangles.size());
  std::vector<std::uint64_t> ids;
  const TriMesh mesh = finish_mesh(s, std::move(band), stitched_rings, engine, m.options.region_faces, max_seam_rounds,
                                   note, &stage, attributes ? &ids : nullptr);
  if (attributes) {
    // The output's values from the original, region by region (stitch/job_attributes.h).
    say(note, "giving the output the input's attributes at its closest points");
    const MeshAttributes carried = transfer_job_attributes(
        m.attributes, m.region_count, [&](std::size_t r) { return load_region(dir, m, r); }, mesh, ids);
    WriteOptions write;
    write.attributes = &carried;
    write_mesh(mesh, output, write);
  } else {
    write_mesh(mesh, output);
  }
  const io::LiveMesh written = io::live_elements(mesh);  // twins once, as written
  stage.vertices = written.vertices.size();
  stage.faces = written.faces.size();
  stage.seconds = seconds_since(start);
  return stage;
}

PipelineRun run_pipeline(const std::string& input, const std::string& dir, const std::string& output,
                         const JobOptions& options, const StageProgress& stage_progress, const NoteFn& note) {
  auto bar = [&](const std::string& name) { return stage_progress ? stage_progress(name) : ProgressFn(); };
  PipelineRun run;
  run.partition = job_partition(input, dir, options, bar("partition"), note);
  if (run.partition.reused) say(note, dir + ": partition already done, resuming");
  run.regions = job_simplify_regions(dir, {}, bar("regions"), note);
  if (!run.regions.errors.empty()) {
    std::string text;
    for (const std::string& e : run.regions.errors) text += "\n  " + e;
    throw InputError(dir + ": " + std::to_string(run.regions.errors.size()) + " regions failed:" + text);
  }
  run.stitch = job_stitch(dir, note);
  run.finish = job_finish(dir, output, bar("seam pass"), note);
  return run;
}

JobStatus job_status(const std::string& dir) {
  JobStatus st;
  st.manifest = read_manifest(dir);
  st.regions = st.manifest.region_count;
  if (st.manifest.state != "partitioned") {
    st.stage = "partitioning";
    return st;
  }
  const std::uint64_t key = job_key(st.manifest);
  for (std::size_t r = 0; r < st.regions; ++r) {
    if (curve_is_valid(result_path(dir, r), key, r)) {
      ++st.done;
      continue;
    }
    if (file_exists(result_path(dir, r))) ++st.damaged;
    if (file_exists(error_path(dir, r))) {
      ++st.failed;
      st.errors.push_back("region " + std::to_string(r) + ": " + read_text(error_path(dir, r)));
    }
  }
  st.stitched = st.regions > 0;
  for (std::size_t r = 0; r < st.regions && st.stitched; ++r) st.stitched = piece_is_valid(stitched_path(dir, r), key, r);
  st.stage = st.stitched ? "finishing" : st.done == st.regions ? "stitching" : "simplifying";
  return st;
}

}  // namespace meshsimp
