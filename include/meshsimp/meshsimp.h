// SPDX-License-Identifier: Apache-2.0
// meshsimp's public C++ interface (docs/api.md): what the `meshsimp` command
// does, as functions. Link `meshsimp::meshsimp` (find_package(meshsimp CONFIG));
// this header and meshsimp/errors.h are all a program sees: the standard
// library only, no OpenMesh, Embree or TBB headers.
//
// Errors are the typed exceptions of meshsimp/errors.h, with the messages the
// command prints: InputError (unreadable or unusable input, exit code 3),
// OutputError (cannot write, exit code 4), OptionError (bad option, exit code 2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "meshsimp/errors.h"

namespace meshsimp {

const char* version();  // "0.1.0", as `meshsimp --version`

// A triangle mesh as flat arrays: x, y, z per vertex; three vertex indices
// per triangle (counter-clockwise seen from outside).
struct Mesh {
  std::vector<double> positions;
  std::vector<std::uint32_t> triangles;
  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t face_count() const { return triangles.size() / 3; }
};

// What the reader repaired (README "Input checks"); all zero for a clean mesh.
// Arrays given to simplify() get the same checks and repairs as a file.
struct Repairs {
  std::size_t polygons_triangulated = 0, degenerate_faces_dropped = 0, duplicate_faces_dropped = 0,
              faces_reoriented = 0, nonmanifold_faces_split = 0, unreferenced_vertices_removed = 0;
};

// Reads .ply .obj .off .stl (also .gz) as `meshsimp simplify` does.
Mesh read(const std::string& path, Repairs* repairs = nullptr);
// Writes by extension (binary PLY/STL), atomically: the same mesh gives the same bytes.
void write(const Mesh& mesh, const std::string& path);

// The options of `meshsimp simplify`, with its defaults. At least one of
// vertices, faces, ratio, max_error, max_deviation must be set.
struct Options {
  std::string metric = "smqe";  // qem, amqe or smqe
  std::size_t vertices = 0;     // target vertex count (0 = unset)
  std::size_t faces = 0;        // target face count (0 = unset)
  double ratio = 0;             // target vertex count as a fraction of the input, in (0, 1]
  std::string max_error;        // "" unset, "0.5" model units, "0.1%" of the bounding-box diagonal
  // A guaranteed two-sided bound (--max-deviation; same syntax as max_error;
  // in core only): a collapse is made only when it is proved that afterwards
  // every point of the result is within it of the input and every point of
  // the input within it of the result; the run stops (stop_reason "max
  // deviation") when no collapse is left under it, and the fitting pass does
  // not run. Proved on the surfaces as held in double precision (a file
  // written with float coordinates moves by their rounding); conservative: it
  // may stop before the true distance reaches the bound, never after.
  // Report::distance's Hausdorff (sampled) is at most this.
  std::string max_deviation;
  // "accurate" (the defaults: qem_until 3, fit 8, flip_rounds 3) or "fast"
  // (--preset fast: qem_until 1.3, fit 3, flip_rounds 1, no quartic fit term; about 2/3 of the
  // time, two-sided RMS a few % higher: README, docs/RESULTS-engine.md).
  // fit, qem_until and flip_rounds set here override the preset's.
  std::string preset = "accurate";
  int optimize_placement = 0, min_subdivision = 1, max_subdivision = 4;
  std::optional<int> fit;           // fitting solves after the last collapse (--fit)
  std::optional<double> qem_until;  // qem down to this multiple of the target, then `metric` (--qem-until)
  std::optional<int> flip_rounds;   // rounds of edge flips toward the input, each then fitting (--flip-rounds)
  // The attribute-aware cost (--attribute-weight, docs/attributes.md): "color=W,uv=W,normal=W", any
  // subset, W >= 0; "" = geometry only. It weighs the attributes of the input file (simplify_file,
  // run_job); arrays carry none, so simplify() refuses a weight > 0 (OptionError), as the command
  // refuses a weight on an attribute its input lacks.
  std::string attribute_weight;
  int threads = 0;                  // 0 = all cores; the result does not depend on it
  bool measure = false;  // fill Report::distance (--measure)
  // Called with the fraction done (0..1), from the calling thread; last with 1.
  std::function<void(double)> progress;
};

// Metro-style two-sided distance (docs/measure.md), as `meshsimp measure`
// prints it; A is the first mesh, B the second.
struct Distance {
  double hausdorff = 0, rms = 0, max_rms = 0, mean = 0, bbox_diagonal = 0, quadratic_error = 0;
  double forward_max = 0, forward_rms = 0, forward_mean = 0;     // samples on A, distances to B
  double backward_max = 0, backward_rms = 0, backward_mean = 0;  // samples on B, distances to A
};

// The fields of `meshsimp simplify --report`.
struct Report {
  std::size_t input_vertices = 0, input_faces = 0, vertices = 0, faces = 0;
  std::size_t collapses = 0, rejected_candidates = 0;
  double estimated_rms = 0;
  std::string stop_reason;
  // false: the run stopped above its target (`meshsimp simplify --strict`
  // exits 5); `refused` then counts the edges left by the rule that refused
  // them (rule name -> count, every rule listed).
  bool target_reached = false;
  std::map<std::string, std::size_t> refused;
  // The schedule the run used: the preset's, or the Options' where set.
  std::string preset;
  double qem_until = 0;
  int fit = 0, flip_rounds = 0;
  std::size_t flips = 0;  // edges flipped in the fitting pass
  double seconds = 0, fit_seconds = 0;
  Repairs repairs;
  std::optional<Distance> distance;  // with Options::measure
};

struct Simplified {
  Mesh mesh;
  Report report;
};

// In core, as `meshsimp simplify IN OUT`: the same mesh and options give the
// same output as the command (bytes, once written).
Simplified simplify(const Mesh& mesh, const Options& options);
// `meshsimp simplify input output` (in core; format by extension). The
// output is written atomically; an existing one is replaced.
Report simplify_file(const std::string& input, const std::string& output, const Options& options);

// `meshsimp measure A B`: samples per direction, 0 = 10 x the larger face
// count; the same seed gives the same numbers.
Distance measure(const Mesh& a, const Mesh& b, std::size_t samples = 0, std::uint64_t seed = 1);

// `meshsimp simplify input output --job dir` (docs/pipeline.md): partition,
// simplify the regions, stitch, seam pass; each stage resumes where a killed
// run stopped. Options::preset, qem_until, fit and flip_rounds apply as in
// core (the fitting pass runs on every replayed region, its border frozen,
// and in the seam pass); measure does not apply out of core.
struct JobReport {
  std::size_t input_vertices = 0, input_faces = 0, vertices = 0, faces = 0, regions = 0;
  std::size_t regions_computed = 0, regions_already_done = 0;
  double estimated_rms = 0;
  std::string stop_reason;  // of the seam pass ("not run" when the seam rounds met the target)
  bool target_reached = false;
  std::map<std::string, std::size_t> refused;  // as in Report, for the seam pass
};
JobReport run_job(const std::string& input, const std::string& job_dir, const std::string& output,
                  const Options& options, std::size_t region_faces = 125000);

}  // namespace meshsimp
