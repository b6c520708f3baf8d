// SPDX-License-Identifier: Apache-2.0
// meshsimp simplify IN OUT: read, simplify in core, write, optionally measure.
#include <tbb/global_control.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/cli.h"
#include "audit/measure.h"
#include "local_simplify/attribute_cost.h"
#include "local_simplify/preset.h"
#include "local_simplify/simplify_attributes.h"
#include "local_simplify/simplify.h"
#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"
#include "mesh/io/mesh_io.h"
#include "partition/ply_stream.h"
#include "pipeline/pipeline.h"
#include "storage/job_store.h"

namespace meshsimp::cli {

namespace {

struct SimplifyArgs {
  std::string input, output, metric = "smqe", report, max_error;
  std::string weld_tolerance;  // --weld-tolerance: T, T% or none; empty = exact positions
  std::size_t vertices = 0, faces = 0;
  double ratio = 0;
  int optimize_placement = 0, threads = 0, min_subdivision = 1, max_subdivision = 4;
  // The preset's (local_simplify/preset.h) unless given.
  int fit = simplify_preset("accurate").fit_iterations;
  int flip_rounds = simplify_preset("accurate").flip_rounds;
  double fit_quartic = simplify_preset("accurate").fit_quartic;
  double qem_until = simplify_preset("accurate").qem_until;
  std::string preset = "accurate";
  bool quiet = false, overwrite = false, measure = false, strict = false;
  bool recompute_normals = false, float_positions = false;
  bool no_self_intersections = false;  // --no-self-intersections
  std::string max_deviation;           // --max-deviation: E or E%; empty = off
  std::string ply_format = "binary";
  std::string attribute_weight;  // --attribute-weight color=W,uv=W,normal=W; empty = geometry only
  std::string job;                    // --job DIR: out-of-core pipeline
  std::size_t region_faces = 125000;  // its region size (chosen by bench: docs/RESULTS-pipeline.md)
  // PLY inputs with more faces go through the pipeline without --job (in
  // core the engine needs ~500 bytes per input face: 2.5 GB at this limit).
  std::size_t in_core_limit = 5000000;
};

int run_with_job(const SimplifyArgs& a, const std::string& job);  // below

// The face count a PLY header declares, or 0 when the header is one the
// streaming reader refuses or the count cannot be true (under 4 bytes a
// face in an uncompressed file): the in-core reader then reads it and
// gives its own message, or the mesh.
std::uint64_t declared_ply_faces(const std::string& path) {
  std::uint64_t faces = 0;
  try {
    faces = PlyStream(path).face_count();
  } catch (const InputError&) {
    return 0;
  }
  std::string suffix = path.size() >= 3 ? path.substr(path.size() - 3) : path;
  for (char& c : suffix) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool gz = suffix == ".gz";
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!gz && (ec || faces > bytes / 4)) return 0;
  return faces;
}

}  // namespace

// --weld-tolerance's text as ReadOptions: T (model units), T% (of the
// bounding-box diagonal), or "none"; empty = exact positions.
ReadOptions weld_options(const std::string& text) {
  ReadOptions o;
  if (text.empty()) return o;
  if (text == "none") {
    o.weld_tolerance = -1;
    return o;
  }
  o.weld_percent = text.back() == '%';
  const std::string number = text.substr(0, text.size() - (o.weld_percent ? 1 : 0));
  try {
    std::size_t used = 0;
    o.weld_tolerance = std::stod(number, &used);
    if (used != number.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw OptionError("--weld-tolerance: not a number: '" + text + "'");
  }
  if (!(o.weld_tolerance >= 0) || !std::isfinite(o.weld_tolerance))
    throw OptionError("--weld-tolerance must be a finite number >= 0, N% or none");
  return o;
}

// --max-deviation's text in model units (resolve_max_error's syntax, its own name in errors).
double resolve_max_deviation(const std::string& text, double bbox_diagonal) {
  try {
    return resolve_max_error(text, bbox_diagonal);
  } catch (const OptionError&) {
    throw OptionError("--max-deviation must be a number >= 0 or N% (of the bbox diagonal), got '" + text + "'");
  }
}

CLI::Validator max_error_text() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          resolve_max_error(text, 1.0);
        } catch (const std::exception& e) {
          return e.what();
        }
        return "";
      },
      "VALUE or N%");
}

CLI::Validator attribute_weight_text() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          parse_attribute_weights(text);
        } catch (const std::exception& e) {
          return e.what();
        }
        return "";
      },
      "color=W,uv=W,normal=W");
}

const char* const kAttributeWeightHelp =
    "Add the attributes' error to the collapse cost (Garland-Heckbert / Hoppe quadrics): color=W,uv=W,normal=W, "
    "any of them; W = 1 weighs an attribute difference of 1 (colour channels in [0, 1]) like a distance of one "
    "bbox diagonal; default 0 (geometry only)";

namespace {

void bind_simplify_options(CLI::App* cmd, SimplifyArgs& a) {
  cmd->add_option("input", a.input, "Input mesh (.ply .obj .off .stl, optionally .gz)")->required();
  cmd->add_option("output", a.output, "Output mesh; format by extension")->required();
  auto* targets = cmd->add_option_group("target", "Stop condition (at least one; the first reached stops)");
  targets->add_option("--vertices", a.vertices, "Target vertex count")->check(count_range(0, kMaxCount));
  targets->add_option("--faces", a.faces, "Target face count")->check(count_range(0, kMaxCount));
  targets->add_option("--ratio", a.ratio, "Target vertex count as a fraction of the input, in (0, 1]")
      ->check(ratio_range());
  targets->add_option(
      "--max-error", a.max_error,
      "Stop before the metric's running RMS estimate exceeds this (model units, or N% of the bbox diagonal)")
      ->check(max_error_text());
  targets->add_option("--max-deviation", a.max_deviation,
                      "Guaranteed two-sided bound (model units, or N% of the bbox diagonal): refuse every collapse "
                      "that could put a point of either surface farther than this from the other; stop when none "
                      "is left; no fitting pass then; in core only")
      ->check(max_error_text());
  targets->require_option(1, 0);
  cmd->add_option("--weld-tolerance", a.weld_tolerance,
                  "Weld vertices within this distance of an earlier one before linking faces (model units, N% of "
                  "the bbox diagonal, or none; default: exact same position; in core only)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              weld_options(text);
            } catch (const std::exception& e) {
              return e.what();
            }
            return "";
          },
          "T, T% or none"));
  cmd->add_option("--preset", a.preset,
                  "accurate (the defaults below) or fast (--qem-until 1.3 --fit 3 --flip-rounds 1 --fit-quartic 0, "
                  "about 1.7x CGAL Lindstrom-Turk's time, 2/3 of the default's); options given explicitly override the preset's")
      ->check(CLI::IsMember({"accurate", "fast"}))
      ->capture_default_str();
  cmd->parse_complete_callback([cmd, &a] {
    const SimplifyPreset preset = simplify_preset(a.preset);
    if (cmd->count("--qem-until") == 0) a.qem_until = preset.qem_until;
    if (cmd->count("--fit") == 0) a.fit = preset.fit_iterations;
    if (cmd->count("--flip-rounds") == 0) a.flip_rounds = preset.flip_rounds;
    if (cmd->count("--fit-quartic") == 0) a.fit_quartic = preset.fit_quartic;
  });
  cmd->add_option("--metric", a.metric, "Collapse cost: qem, amqe or smqe")
      ->check(CLI::IsMember({"qem", "amqe", "smqe"}))
      ->capture_default_str();
  cmd->add_option("--optimize-placement", a.optimize_placement,
                  "Volume-based placement refinement iterations (thesis 4.6)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--fit", a.fit,
                  "Final fitting pass: closest-point refreshes moving the vertices toward the input, both directions")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--fit-quartic", a.fit_quartic,
                  "Weight of the fitting pass's quartic term (d^2 + W d^4 / mean d^2): pulls in the largest "
                  "distances, the Hausdorff distance; 0 = plain least squares")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--flip-rounds", a.flip_rounds,
                  "Rounds of edge flips toward the input, each followed by fitting, in the fitting pass (0 = no flips)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_flag("--no-self-intersections", a.no_self_intersections,
               "Refuse every collapse after which a face would cross another (the test meshsimp check counts); "
               "no fitting pass then; in core only");
  cmd->add_option("--qem-until", a.qem_until,
                  "Order collapses by qem until this multiple of the target vertex count, then by --metric "
                  "(the thesis's schedule; 0 = --metric throughout)")
      ->check(finite_range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--min-subdivision", a.min_subdivision, "Lowest 1:4 sampling level of a face")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  cmd->add_option("--max-subdivision", a.max_subdivision, "Highest 1:4 sampling level of a face")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  cmd->add_option("--threads", a.threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--report", a.report, "Write a JSON report of the run");
  cmd->add_flag("--measure", a.measure, "Measure the two-sided distance to the input and print it");
  cmd->add_flag("--overwrite", a.overwrite, "Replace OUT (and the report) if they exist");
  cmd->add_flag("-q,--quiet", a.quiet, "No progress on stderr");
  cmd->add_flag("--strict", a.strict,
                "Exit with code 5 when the run stops above its target (the output is still written)");
  cmd->add_flag("--recompute-normals", a.recompute_normals,
                "Output normals from the output's faces instead of the input's, interpolated (inputs with normals)");
  cmd->add_option("--attribute-weight", a.attribute_weight, kAttributeWeightHelp)->check(attribute_weight_text());
  cmd->add_option("--ply-format", a.ply_format, "PLY output encoding")
      ->check(CLI::IsMember({"ascii", "binary"}))
      ->capture_default_str();
  cmd->add_flag("--float", a.float_positions, "PLY output: coordinates as float (default double)");
  cmd->add_option("--job", a.job,
                  "Run out of core in this job directory (resumes an interrupted run; docs/pipeline.md)");
  cmd->add_option("--region-faces", a.region_faces, "Out of core: at most this many faces per region")
      ->check(count_range(1, std::uint64_t(1) << 31))
      ->capture_default_str();
  cmd->add_option("--in-core-limit", a.in_core_limit,
                  "PLY inputs with more faces run out of core without --job, in the job directory OUT.job "
                  "(resumed if a run was killed, removed after success); 0 = always in core")
      ->check(count_range(0, kMaxCount))
      ->capture_default_str();
}

// The per-rule refusal counts for the report; a missed target is a warning
// (so --quiet, only errors, leaves it out): a job script sees it in the
// report's target_reached, or as exit code 5 with --strict.
nlohmann::json refusals(const SimplifyArgs& a, const SimplifyResult& result, bool reached) {
  nlohmann::json refused = nlohmann::json::object();
  std::string text;
  std::size_t edges = 0;
  for (std::size_t k = 1; k < kRefusalKinds; ++k) {
    refused[refusal_name(static_cast<Refusal>(k))] = result.refused[k];
    edges += result.refused[k];
    if (result.refused[k] > 0)
      text += std::string(text.empty() ? "" : ", ") + refusal_name(static_cast<Refusal>(k)) + " " +
              std::to_string(result.refused[k]);
  }
  std::string topology;
  if (result.floor_computed) {
    topology = "; topology: " + describe(result.floor);
    if (result.target_vertices > 0)
      topology += result.floor.vertices > result.target_vertices
                      ? ", above the target " + std::to_string(result.target_vertices) + ": the topology forbids it"
                      : ", not above the target " + std::to_string(result.target_vertices) +
                            ": the rules above stopped it";
  }
  if (!reached && !a.quiet)
    std::fprintf(stderr,
                 "meshsimp: warning: %s: target not reached, stopped at %zu vertices, %zu faces: %s; the %zu edges "
                 "left were refused by: %s%s\n",
                 a.input.c_str(), result.vertices, result.faces, stop_reason_name(result.stop), edges,
                 text.empty() ? "none" : text.c_str(), topology.c_str());
  return refused;
}

// The report's "topological_floor" (null when the target was reached).
nlohmann::json floor_json(const SimplifyResult& result) {
  if (!result.floor_computed) return nullptr;
  const TopologicalFloor& f = result.floor;
  return {{"vertices", f.vertices},
          {"components", f.components},
          {"closed_components", f.closed_components},
          {"boundary_loops", f.boundary_loops},
          {"genus", f.genus},
          {"nonmanifold_components", f.nonmanifold_components},
          {"forbids_target",
           result.target_vertices > 0 ? nlohmann::json(f.vertices > result.target_vertices) : nlohmann::json()}};
}

// What is not carried from IN to OUT, named on stderr (unless --quiet);
// the report's "dropped" lists the same.
std::vector<std::string> dropped_attributes(const SimplifyArgs& a, const MeshAttributes& attributes) {
  std::vector<std::string> dropped = attributes.dropped;
  for (const std::string& d : unwritable_attributes(attributes, a.output)) dropped.push_back(d + " (" + a.output + " cannot hold it)");
  if (!dropped.empty() && !a.quiet) {
    std::string list;
    for (const std::string& d : dropped) list += (list.empty() ? "" : ", ") + d;
    std::fprintf(stderr, "meshsimp: warning: %s: not carried to the output: %s\n", a.input.c_str(), list.c_str());
  }
  return dropped;
}

// In core: read, simplify, write, optionally measure; the JSON report.
int run_in_core(const SimplifyArgs& a) {
  note(a.quiet, "reading " + a.input);
  ReadReport read_report;
  MeshAttributes attributes;
  TriMesh mesh = read_mesh(a.input, &read_report, &attributes, weld_options(a.weld_tolerance));
  warn_trailing_bytes(a.quiet, a.input, read_report.trailing_bytes_ignored);
  const std::vector<std::string> dropped = dropped_attributes(a, attributes);
  const TriMesh original = a.measure ? mesh : TriMesh();

  SimplifyOptions options;
  options.metric = parse_metric(a.metric);
  options.target_vertices = a.vertices;
  options.target_faces = a.faces;
  options.target_ratio = a.ratio;
  options.max_error = resolve_max_error(a.max_error, bounding_box(mesh).diagonal());
  options.optimize_placement = a.optimize_placement;
  options.min_subdivision = a.min_subdivision;
  options.max_subdivision = a.max_subdivision;
  options.fit_iterations = a.fit;
  options.qem_until = a.qem_until;
  options.flip_rounds = a.flip_rounds;
  options.fit_quartic = a.fit_quartic;
  options.no_self_intersections = a.no_self_intersections;
  options.max_deviation = resolve_max_deviation(a.max_deviation, bounding_box(mesh).diagonal());
  if (a.float_positions && std::isfinite(options.max_deviation)) {
    // Float coordinates move each written vertex by up to 2^-24 of its largest coordinate per axis.
    double extent = 0;
    for (auto v : mesh.vertices())
      for (int k = 0; k < 3; ++k) extent = std::max(extent, std::abs(mesh.point(v)[k]));
    options.max_deviation = std::max(0.0, options.max_deviation - std::sqrt(3.0) * std::ldexp(extent, -23));
  }
  const AttributeWeights attribute_weights =
      a.attribute_weight.empty() ? AttributeWeights() : parse_attribute_weights(a.attribute_weight);
  weigh_attributes(attributes, attribute_weights, bounding_box(mesh).diagonal(), a.input, &options);
  Progress progress("simplify (" + a.metric + ")", a.quiet);
  options.progress = [&progress](double f) { progress.update(f); };
  TransferOptions transfer;
  transfer.recompute_normals = a.recompute_normals;
  MeshAttributes carried;
  if (!attributes.empty())
    note(a.quiet, std::string("carrying the attributes: ") +
                      (attributes.cut() ? "texture seams and material borders simplified along themselves, " : "") +
                      "values from the input's closest points");
  const SimplifyResult result = simplify_with_attributes(mesh, options, attributes, transfer, &carried);
  progress.finish();
  note(a.quiet, "simplified " + std::to_string(result.input_vertices) + " -> " + std::to_string(result.vertices) +
                    " vertices, " + std::to_string(result.input_faces) + " -> " + std::to_string(result.faces) +
                    " faces in " + std::to_string(result.seconds) + " s (stopped: " + stop_reason_name(result.stop) +
                    ")");
  const bool reached = target_reached(result.stop);
  const nlohmann::json refused = refusals(a, result, reached);
  if (result.unproved_steps > 0 && !a.quiet)
    std::fprintf(stderr, "meshsimp: warning: %s: --max-deviation not proved for %zu twin-group steps\n", a.input.c_str(),
                 result.unproved_steps);
  WriteOptions write_options;
  write_options.binary = a.ply_format == "binary";
  write_options.float_positions = a.float_positions;
  write_options.attributes = &carried;
  write_mesh(mesh, a.output, write_options);

  nlohmann::json report = {
      {"command", "simplify"},
      {"version", MESHSIMP_VERSION},
      {"input", {{"path", a.input}, {"vertices", result.input_vertices}, {"faces", result.input_faces}}},
      {"output", {{"path", a.output}, {"vertices", result.vertices}, {"faces", result.faces}}},
      {"preset", a.preset},
      {"metric", a.metric},
      {"optimize_placement", a.optimize_placement},
      {"qem_until", a.qem_until},
      {"fit", a.fit},
      {"flip_rounds", a.flip_rounds},
      {"fit_quartic", a.fit_quartic},
      {"no_self_intersections", a.no_self_intersections},
      {"attribute_weight",
       {{"color", attribute_weights.color}, {"uv", attribute_weights.uv}, {"normal", attribute_weights.normal}}},
      {"max_deviation", std::isfinite(options.max_deviation) ? nlohmann::json(options.max_deviation) : nlohmann::json()},
      {"flips", result.flips},
      {"fit_seconds", result.fit_seconds},
      {"collapses", result.collapses},
      {"rejected_candidates", result.rejected_candidates},
      {"estimated_rms", result.estimated_rms},
      {"stop_reason", stop_reason_name(result.stop)},
      {"target_reached", reached},
      {"refused", refused},
      {"topological_floor", floor_json(result)},
      {"seconds", result.seconds},
      {"repairs", read_report_json(read_report)},
      {"dropped", dropped}};
  if (std::isfinite(options.max_deviation)) report["unproved_steps"] = result.unproved_steps;
  if (a.measure) {
    note(a.quiet, "measuring the two-sided distance to the input");
    const MeshDistance d = measure_distance(original, mesh);
    const double diag = d.bbox_diagonal > 0 ? d.bbox_diagonal : 1;
    std::printf("two-sided distance to the input (%% of bbox diagonal %.6g):\n", d.bbox_diagonal);
    std::printf("  hausdorff %.6g (%.4f%%)  rms %.6g (%.4f%%, sqrt((rms_io^2 + rms_oi^2) / 2))  mean %.6g (%.4f%%)\n",
                d.hausdorff, 100 * d.hausdorff / diag, d.rms, 100 * d.rms / diag, d.mean, 100 * d.mean / diag);
    std::printf("  input->output max %.6g rms %.6g | output->input max %.6g rms %.6g\n", d.forward.max, d.forward.rms,
                d.backward.max, d.backward.rms);
    report["distance"] = {{"hausdorff", d.hausdorff},
                          {"rms", d.rms},
                          {"max_rms", d.max_rms},
                          {"mean", d.mean},
                          {"bbox_diagonal", d.bbox_diagonal},
                          {"quadratic_error", d.quadratic_error}};
  }
  if (!a.report.empty()) write_json(a.report, report);
  return !reached && a.strict ? kTargetNotReached : kOk;
}

// Out of core with --job, or without it when a PLY input is above
// --in-core-limit; in core otherwise.
int run_simplify(const SimplifyArgs& a) {
  std::unique_ptr<tbb::global_control> threads;
  if (a.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
  check_output_format(a.output);
  io::regular_file_size(a.input);  // before the job stages open it (a FIFO would block them)
  check_output_path(a.output, a.overwrite, {a.input});
  if (!a.report.empty()) check_output_path(a.report, a.overwrite, {a.input, a.output});
  if (!a.job.empty()) return run_with_job(a, a.job);
  if (a.in_core_limit > 0 && is_ply_path(a.input)) {
    const std::uint64_t faces = declared_ply_faces(a.input);
    if (faces > a.in_core_limit) {
      if (a.measure)
        throw OptionError("--measure reads the input into memory, but " + a.input + " has " + std::to_string(faces) +
                          " faces, above --in-core-limit " + std::to_string(a.in_core_limit) +
                          ": measure with meshsimp measure afterwards");
      const std::string job = a.output + ".job";
      note(a.quiet, a.input + ": " + std::to_string(faces) + " faces > --in-core-limit " +
                        std::to_string(a.in_core_limit) + ": out of core, job directory " + job);
      // A kill or a full disk keeps the directory for the rerun to resume;
      // bad input (nothing to resume) removes it if this run made it.
      const bool existed = std::filesystem::exists(job);
      try {
        const int rc = run_with_job(a, job);
        std::filesystem::remove_all(job);
        return rc;
      } catch (const InputError&) {
        if (!existed) std::filesystem::remove_all(job);
        throw;
      }
    }
  }
  return run_in_core(a);
}

}  // namespace

Runner register_simplify(CLI::App& app) {
  auto args = std::make_shared<SimplifyArgs>();
  CLI::App* cmd = app.add_subcommand("simplify", "Simplify a mesh by edge collapse (in core)");
  bind_simplify_options(cmd, *args);
  return [args]() -> int { return run_simplify(*args); };
}

namespace {

// simplify --job DIR: every pipeline stage, each resuming where a killed run
// stopped (pipeline/pipeline.h).
int run_with_job(const SimplifyArgs& a, const std::string& job) {
  if (a.measure) throw OptionError("--measure is not available with --job (use meshsimp measure afterwards)");
  if (!a.weld_tolerance.empty()) throw OptionError("--weld-tolerance is not available with --job (in core only)");
  if (a.no_self_intersections) throw OptionError("--no-self-intersections is not available with --job (in core only)");
  if (!a.max_deviation.empty()) throw OptionError("--max-deviation is not available with --job (in core only)");
  // The job writes its output as job finish does (binary PLY, double
  // coordinates, normals renormalised): refused, not ignored.
  if (a.recompute_normals) throw OptionError("--recompute-normals is not available with --job (in core only)");
  if (a.float_positions) throw OptionError("--float is not available with --job (in core only)");
  if (a.ply_format != "binary") throw OptionError("--ply-format ascii is not available with --job (in core only)");
  // Out of core the attributes are carried as in core (docs/attributes.md);
  // what is not is named, as in core.
  const std::vector<std::string> dropped = dropped_attributes(a, attribute_names(a.input));
  JobOptions o;
  o.region_faces = a.region_faces;
  o.metric = a.metric;
  o.ratio = a.ratio;
  o.target_vertices = a.vertices;
  o.target_faces = a.faces;
  o.max_error = a.max_error;
  o.optimize_placement = a.optimize_placement;
  o.min_subdivision = a.min_subdivision;
  o.max_subdivision = a.max_subdivision;
  o.qem_until = a.qem_until;  // the preset's (the in-core default's) unless given
  o.fit_iterations = a.fit;  // on every replayed region and in the seam pass
  o.flip_rounds = a.flip_rounds;
  o.fit_quartic = a.fit_quartic;
  // Checked against the input by job_partition, before the job directory is made.
  if (!a.attribute_weight.empty() && parse_attribute_weights(a.attribute_weight).any())
    o.attribute_weight = a.attribute_weight;
  std::vector<std::shared_ptr<Progress>> bars;
  auto stage_progress = [&](const std::string& name) -> ProgressFn {
    for (auto& bar : bars) bar->finish();  // the previous stage is over
    bars.push_back(std::make_shared<Progress>(name, a.quiet));
    auto bar = bars.back();
    return [bar](double f) { bar->update(f); };
  };
  const PipelineRun run =
      run_pipeline(a.input, job, a.output, o, stage_progress, [&](const std::string& s) { note(a.quiet, s); });
  for (auto& bar : bars) bar->finish();
  warn_trailing_bytes(a.quiet, a.input, run.partition.summary.trailing_bytes_ignored);
  const bool reached = run.finish.target_reached;
  const nlohmann::json refused = refusals(a, run.finish.seam, reached);
  note(a.quiet, "wrote " + a.output + ": " + std::to_string(run.finish.vertices) + " vertices, " +
                    std::to_string(run.finish.faces) + " faces (" +
                    std::to_string(run.partition.manifest.region_count) +
                    " regions, seam pass stopped: " + stop_reason_name(run.finish.seam.stop) + ")");
  if (!a.report.empty())
    write_json(a.report,
               {{"command", "simplify"},
                {"version", MESHSIMP_VERSION},
                {"job", job},
                {"job_kept", job == a.job},
                {"input",
                 {{"path", a.input},
                  {"vertices", run.partition.manifest.input_vertices},
                  {"faces", run.partition.manifest.input_faces}}},
                {"output", {{"path", a.output}, {"vertices", run.finish.vertices}, {"faces", run.finish.faces}}},
                {"metric", a.metric},
                {"regions", run.partition.manifest.region_count},
                {"region_stage",
                 {{"computed", run.regions.computed},
                  {"already_done", run.regions.already_done},
                  {"recomputed_damaged", run.regions.recomputed_damaged},
                  {"seconds", run.regions.seconds}}},
                {"stitched",
                 {{"vertices", run.stitch.vertices},
                  {"faces", run.stitch.faces},
                  {"seam_vertices", run.stitch.seam_vertices}}},
                {"stop_reason", stop_reason_name(run.finish.seam.stop)},
                {"target_reached", reached},
                {"refused", refused},
                {"topological_floor", floor_json(run.finish.seam)},
                {"estimated_rms", run.finish.seam.estimated_rms},
                {"dropped", dropped}});
  return !reached && a.strict ? kTargetNotReached : kOk;
}

}  // namespace

}  // namespace meshsimp::cli
