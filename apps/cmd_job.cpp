// SPDX-License-Identifier: Apache-2.0
// meshsimp job partition|simplify|stitch|finish|status|script: the out-of-core
// pipeline's stages as separate commands (docs/pipeline.md), and a Slurm
// array script driving them (docs/cluster.md).
#include <tbb/global_control.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <mutex>

#include "apps/cli.h"
#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"
#include "local_simplify/preset.h"
#include "pipeline/pipeline.h"

namespace meshsimp::cli {

namespace {

struct JobArgs {
  std::string input, dir, output, report, max_error;
  JobOptions options;
  std::vector<std::size_t> regions;
  bool all = false, quiet = false, overwrite = false, json = false;
  int threads = 0;
  // job script slurm
  std::size_t array_size = 0;
  int cpus_per_task = 0;
  std::string time, mem, partition;
  int reference_rings = -1;
  int seam_rounds = -1;
};

// `text` as one word for sh: single-quoted, inner quotes spliced in.
std::string sh_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `text` inside double quotes for sh (so the single quotes of sh_quote nest).
std::string dq_quote(const std::string& text) {
  std::string q = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\' || c == '$' || c == '`') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string absolute(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  char cwd[PATH_MAX];
  if (!::getcwd(cwd, sizeof cwd)) throw OutputError("cannot read the current directory");
  return std::string(cwd) + "/" + path;
}

std::string this_binary() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("meshsimp");
}

// An sbatch array script: task t simplifies regions [t*n/K, (t+1)*n/K) with
// `job simplify`; the first task to start submits the stitch+finish job with
// an afterany dependency on the array (afterany, so a failed region gives the
// stitch command's clear "regions are not simplified" error instead of a job
// pending forever). `bash SCRIPT finish` runs the same stitch+finish commands.
std::string slurm_script(const JobArgs& a, std::size_t regions) {
  const std::string dir = absolute(a.dir), out = absolute(a.output.empty() ? a.dir + "/result.ply" : a.output);
  const std::size_t tasks = std::min(a.array_size == 0 ? regions : a.array_size, regions);
  const std::string bin = this_binary();
  for (const std::string& p : {dir, out, bin})
    if (p.find_first_of(" \t\n'\"") != std::string::npos)
      throw OptionError(p + ": #SBATCH lines cannot hold paths with spaces or quotes; use another path");
  std::string resources;  // shared by the array and the finish job
  if (!a.time.empty()) resources += "#SBATCH --time=" + a.time + "\n";
  if (!a.mem.empty()) resources += "#SBATCH --mem=" + a.mem + "\n";
  if (!a.partition.empty()) resources += "#SBATCH --partition=" + a.partition + "\n";
  if (a.cpus_per_task > 0) resources += "#SBATCH --cpus-per-task=" + std::to_string(a.cpus_per_task) + "\n";
  std::string finish_flags;
  if (!a.time.empty()) finish_flags += " --time=" + sh_quote(a.time);
  if (!a.mem.empty()) finish_flags += " --mem=" + sh_quote(a.mem);
  if (!a.partition.empty()) finish_flags += " --partition=" + sh_quote(a.partition);
  if (a.cpus_per_task > 0) finish_flags += " --cpus-per-task=" + std::to_string(a.cpus_per_task);
  const std::string finish = sh_quote(bin) + " job stitch " + sh_quote(dir) + " && " + sh_quote(bin) + " job finish " +
                             sh_quote(dir) + " " + sh_quote(out);
  std::string s;
  s += "#!/bin/bash\n";
  s += "# meshsimp job " + dir + ": " + std::to_string(regions) + " regions in " + std::to_string(tasks) +
       " array tasks, then a dependent stitch+finish job writing " + out + ".\n";
  s += "# Submit: sbatch THIS_FILE   (logs: " + dir + "/slurm-*.log)\n";
  s += "# Without Slurm: SLURM_ARRAY_TASK_ID=t bash THIS_FILE for t in 0.." + std::to_string(tasks - 1) +
       " (any order, in parallel), then bash THIS_FILE finish\n";
  s += "#SBATCH --job-name=meshsimp-regions\n";
  s += "#SBATCH --array=0-" + std::to_string(tasks - 1) + "\n";
  s += "#SBATCH --output=" + dir + "/slurm-%A_%a.log\n";
  s += resources;
  s += "set -euo pipefail\n";
  s += "meshsimp=" + sh_quote(bin) + "\n";
  s += "dir=" + sh_quote(dir) + "\n";
  s += "regions=" + std::to_string(regions) + " tasks=" + std::to_string(tasks) + "\n";
  s += "finish=" + dq_quote(finish) + "\n";
  s += "if [ \"${1:-}\" = finish ]; then exec bash -c \"$finish\"; fi\n";
  s += "task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task; see the header of this script}\n";
  s += "if [ -n \"${SLURM_ARRAY_JOB_ID:-}\" ] && [ \"$task\" = \"${SLURM_ARRAY_TASK_MIN:-0}\" ] &&\n";
  s += "   mkdir \"$dir/slurm-finish-$SLURM_ARRAY_JOB_ID\" 2>/dev/null; then\n";
  s += "  sbatch --job-name=meshsimp-finish --dependency=afterany:$SLURM_ARRAY_JOB_ID" + finish_flags +
       " \\\n         --output=\"$dir/slurm-%j-finish.log\" --wrap \"$finish\"\n";
  s += "fi\n";
  s += "args=()\n";
  s += "for ((r = task * regions / tasks; r < (task + 1) * regions / tasks; ++r)); do args+=(--region \"$r\"); done\n";
  s += "exec \"$meshsimp\" job simplify \"$dir\" \"${args[@]}\" ${SLURM_CPUS_PER_TASK:+--threads "
       "\"$SLURM_CPUS_PER_TASK\"}\n";
  return s;
}

ProgressFn progress_of(const std::shared_ptr<Progress>& bar) {
  return [bar](double f) { bar->update(f); };
}

nlohmann::json partition_json(const PartitionStage& p) {
  const PartitionSummary& s = p.summary;
  return {{"reused", p.reused},
          {"regions", p.manifest.region_count},
          {"input_vertices", p.manifest.input_vertices},
          {"input_faces", p.manifest.input_faces},
          {"boundary_vertices", s.boundary_vertices},
          {"halo_faces", s.halo_faces},
          {"largest_region", s.largest_region},
          {"smallest_region", s.smallest_region},
          {"streamed", s.streamed},
          {"repairs",
           {{"polygons_triangulated", s.polygons_triangulated},
            {"degenerate_faces_dropped", s.degenerate_faces_dropped},
            {"duplicate_faces_dropped", s.duplicate_faces_dropped},
            {"vertices_welded", s.vertices_welded},
            {"trailing_bytes_ignored", s.trailing_bytes_ignored}}},
          {"seconds", s.seconds},
          {"cpu_seconds",
           {{"read", s.cpu_seconds.read},
            {"tree", s.cpu_seconds.tree},
            {"assign", s.cpu_seconds.assign},
            {"regions", s.cpu_seconds.regions}}}};
}

nlohmann::json regions_json(const RegionsStage& r) {
  return {{"regions", r.total},     {"already_done", r.already_done},
          {"computed", r.computed}, {"recomputed_damaged", r.recomputed_damaged},
          {"errors", r.errors},     {"seconds", r.seconds}};
}

nlohmann::json stitch_json(const StitchStage& s) {
  return {{"reused", s.reused},
          {"vertices", s.vertices},
          {"faces", s.faces},
          {"seam_vertices", s.seam_vertices},
          {"seconds", s.seconds}};
}

nlohmann::json finish_json(const FinishStage& f) {
  nlohmann::json rounds = nlohmann::json::array();
  for (const SeamRoundReport& r : f.rounds)
    rounds.push_back({{"cells", r.cells},
                      {"seam_vertices", r.seam_vertices},
                      {"seam_vertices_kept", r.seam_vertices_kept},
                      {"input_vertices", r.input_vertices},
                      {"input_faces", r.input_faces},
                      {"vertices", r.vertices},
                      {"faces", r.faces},
                      {"most_faces_held", r.most_faces_held},
                      {"seconds", r.seconds}});
  return {{"seam_rounds", rounds},
          {"dropped", f.dropped},
          {"most_faces_held", f.most_faces_held},
          {"vertices", f.vertices},
          {"faces", f.faces},
          {"collapses", f.seam.collapses},
          {"stop_reason", stop_reason_name(f.seam.stop)},
          {"estimated_rms", f.seam.estimated_rms},
          {"seconds", f.seconds},
          {"reference",
           {{"rings", f.reference_rings},
            {"original_faces", f.reference_original},
            {"stitched_faces", f.reference_stitched}}}};
}

void add_common(CLI::App* cmd, JobArgs& a) {
  cmd->add_option("--report", a.report, "Write a JSON report of the run");
  cmd->add_flag("--overwrite", a.overwrite, "Replace the report (and OUT) if they exist");
  cmd->add_flag("-q,--quiet", a.quiet, "No progress on stderr");
}

void finish_report(const JobArgs& a, nlohmann::json report) {
  if (a.report.empty()) return;
  report["version"] = MESHSIMP_VERSION;
  write_json(a.report, report);
}

// Option binding, one function per subcommand; each returns its subcommand.
CLI::App* bind_partition(CLI::App* job, JobArgs& a) {
  CLI::App* part = job->add_subcommand("partition", "Split IN into regions stored in the job directory DIR");
  part->add_option("input", a.input, "Input mesh (PLY streamed in bounded memory; .obj .off .stl read in memory)")
      ->required();
  part->add_option("dir", a.dir, "Job directory (created; an existing one must be of the same input and options)")
      ->required();
  part->add_option("--region-faces", a.options.region_faces, "At most this many faces per region")
      ->check(count_range(1, std::uint64_t(1) << 31))
      ->capture_default_str();
  part->add_option("--halo", a.options.halo_width, "Halo width around each region, in mean edge lengths")
      ->check(finite_range(0.0, 1000.0))
      ->capture_default_str();
  part->add_option("--strip", a.options.strip_rings,
                   "Frozen rings inside each region border, kept at full resolution for the seam pass")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  auto* targets = part->add_option_group("target", "Global stop condition (at least one)");
  targets->add_option("--vertices", a.options.target_vertices, "Target vertex count")
      ->check(count_range(0, kMaxCount));
  targets->add_option("--faces", a.options.target_faces, "Target face count")->check(count_range(0, kMaxCount));
  targets->add_option("--ratio", a.options.ratio, "Target vertex count as a fraction of the input, in (0, 1]")
      ->check(ratio_range());
  targets->add_option("--max-error", a.options.max_error,
                      "Stop before the running RMS estimate exceeds this (model units, or N% of the bbox diagonal)")
      ->check(max_error_text());
  targets->require_option(1, 0);
  part->add_option("--metric", a.options.metric, "Collapse cost: qem, amqe or smqe")
      ->check(CLI::IsMember({"qem", "amqe", "smqe"}))
      ->capture_default_str();
  // The in-core default's schedule: on dragon_vrip at 1% with the fitting
  // pass it gives the RMS of smqe throughout (0.02625% vs 0.02628%) for 41%
  // of its region-stage CPU (docs/RESULTS-pipeline.md, "Fitting pass").
  a.options.qem_until = simplify_preset("accurate").qem_until;
  part->add_option("--qem-until", a.options.qem_until,
                   "Order a region's collapses by qem until it is down to this multiple of its share of the "
                   "target, then by --metric (0 = --metric throughout)")
      ->check(finite_range(0.0, 1000.0))
      ->capture_default_str();
  // The fitting pass runs on every replayed region and in the seam pass
  // (local_simplify/fitting_pass.h), with the in-core defaults.
  const SimplifyPreset accurate = simplify_preset("accurate");
  a.options.fit_iterations = accurate.fit_iterations;
  a.options.flip_rounds = accurate.flip_rounds;
  a.options.fit_quartic = accurate.fit_quartic;
  part->add_option("--fit", a.options.fit_iterations,
                   "Fitting pass: closest-point refreshes moving each replayed region's vertices (border frozen) and "
                   "the seam pass's toward the input (0 = none)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  part->add_option("--flip-rounds", a.options.flip_rounds,
                   "Rounds of edge flips toward the input, each followed by fitting, in the fitting pass")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  part->add_option("--fit-quartic", a.options.fit_quartic, "Weight of the fitting pass's quartic term")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  // A preset sets the schedule and the fitting pass; options given win.
  part->add_option_function<std::string>(
          "--preset",
          [&a, part](const std::string& name) {
            const SimplifyPreset preset = simplify_preset(name);
            if (part->count("--qem-until") == 0) a.options.qem_until = preset.qem_until;
            if (part->count("--fit") == 0) a.options.fit_iterations = preset.fit_iterations;
            if (part->count("--flip-rounds") == 0) a.options.flip_rounds = preset.flip_rounds;
            if (part->count("--fit-quartic") == 0) a.options.fit_quartic = preset.fit_quartic;
          },
          "fast: --qem-until 1.3 --fit 3 --flip-rounds 1 --fit-quartic 0, as `meshsimp simplify --preset fast`; "
          "accurate: --qem-until 3 and the fitting defaults")
      ->check(CLI::IsMember({"accurate", "fast"}));
  part->add_option("--attribute-weight", a.options.attribute_weight,
                   std::string(kAttributeWeightHelp) + "; weighed in the regions (which hold the values)")
      ->check(attribute_weight_text());
  part->add_option("--optimize-placement", a.options.optimize_placement, "Volume-based placement refinement iterations")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  part->add_option("--min-subdivision", a.options.min_subdivision, "Lowest 1:4 sampling level of a face")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  part->add_option("--max-subdivision", a.options.max_subdivision, "Highest 1:4 sampling level of a face")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  add_common(part, a);
  return part;
}

CLI::App* bind_simplify(CLI::App* job, JobArgs& a) {
  CLI::App* simp = job->add_subcommand("simplify", "Simplify regions of DIR (skips finished ones)");
  simp->add_option("dir", a.dir, "Job directory")->required();
  auto* which = simp->add_option_group("which", "Regions to simplify");
  which->add_option("--region", a.regions, "Region index (repeatable)")->check(count_range(0, std::uint64_t(1) << 31));
  which->add_flag("--all", a.all, "All regions");
  which->require_option(1);
  simp->add_option("--threads", a.threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  add_common(simp, a);
  return simp;
}

CLI::App* bind_stitch(CLI::App* job, JobArgs& a) {
  CLI::App* stitch = job->add_subcommand("stitch", "Merge the simplified regions of DIR");
  stitch->add_option("dir", a.dir, "Job directory")->required();
  add_common(stitch, a);
  return stitch;
}

CLI::App* bind_finish(CLI::App* job, JobArgs& a) {
  CLI::App* fin = job->add_subcommand("finish", "Seam pass to the global target; write OUT");
  fin->add_option("dir", a.dir, "Job directory")->required();
  fin->add_option("output", a.output, "Output mesh; format by extension")->required();
  fin->add_option("--threads", a.threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  fin->add_option("--reference-rings", a.reference_rings,
                  "amqe/smqe: measure against the original faces within this many rings of the seams "
                  "(-1 = from the stitched density, 0 = against the stitched mesh only)")
      ->check(CLI::Range(-1, 1000))
      ->capture_default_str();
  fin->add_option("--seam-rounds", a.seam_rounds,
                  "At most this many bounded seam rounds while the stitched mesh exceeds the region budget "
                  "(-1 = 8, 0 = seam pass in core whatever its size)")
      ->check(CLI::Range(-1, 100))
      ->capture_default_str();
  add_common(fin, a);
  return fin;
}

CLI::App* bind_status(CLI::App* job, JobArgs& a) {
  CLI::App* status = job->add_subcommand("status", "Show the stage, regions done/total and errors of DIR");
  status->add_option("dir", a.dir, "Job directory")->required();
  status->add_flag("--json", a.json, "Print JSON instead of text");
  status->add_option("--report", a.report, "Also write the JSON to this file");
  status->add_flag("--overwrite", a.overwrite, "Replace the report if it exists");
  return status;
}

CLI::App* bind_slurm_script(CLI::App* job, JobArgs& a) {
  CLI::App* script = job->add_subcommand("script", "Print a batch-scheduler script running the stages of DIR");
  script->require_subcommand(1);
  CLI::App* slurm = script->add_subcommand("slurm", "sbatch array job: regions in K tasks, then stitch+finish");
  slurm->add_option("dir", a.dir, "Partitioned job directory, on a filesystem all nodes share")->required();
  slurm->add_option("--output", a.output, "Output mesh the finish job writes (default DIR/result.ply)");
  slurm->add_option("--array-size", a.array_size, "Array tasks, each a batch of regions (default: one per region)")
      ->check(count_range(1, std::uint64_t(1) << 20));
  slurm->add_option("--time", a.time, "sbatch --time of each task, e.g. 01:00:00");
  slurm->add_option("--mem", a.mem, "sbatch --mem of each task, e.g. 8G");
  slurm->add_option("--partition", a.partition, "sbatch --partition");
  slurm->add_option("--cpus-per-task", a.cpus_per_task, "sbatch --cpus-per-task (also the tasks' --threads)")
      ->check(CLI::Range(1, 1024));
  return slurm;
}

// Running, one function per subcommand.
int run_partition(const JobArgs& a, const NoteFn& note_fn) {
  const bool quiet = a.quiet;
  io::regular_file_size(a.input);  // before the stage opens it (a FIFO would block it)
  auto bar = std::make_shared<Progress>("partition", quiet);
  const PartitionStage p = job_partition(a.input, a.dir, a.options, progress_of(bar), note_fn);
  bar->finish();
  warn_trailing_bytes(quiet, a.input, p.summary.trailing_bytes_ignored);
  note(quiet, p.reused ? a.dir + ": already partitioned (" + std::to_string(p.manifest.region_count) + " regions)"
                       : "partitioned into " + std::to_string(p.manifest.region_count) + " regions (" +
                             std::to_string(p.summary.boundary_vertices) + " boundary vertices, " +
                             std::to_string(p.summary.halo_faces) + " halo faces) in " +
                             std::to_string(p.summary.seconds) + " s");
  finish_report(a, {{"command", "job partition"},
                    {"input", a.input},
                    {"dir", a.dir},
                    {"options", a.options.to_json()},
                    {"partition", partition_json(p)}});
  return kOk;
}

int run_simplify_regions(const JobArgs& a, const NoteFn& note_fn) {
  const bool quiet = a.quiet;
  auto bar = std::make_shared<Progress>("regions", quiet);
  const RegionsStage r =
      job_simplify_regions(a.dir, a.all ? std::vector<std::size_t>{} : a.regions, progress_of(bar), note_fn);
  bar->finish();
  note(quiet, "regions: " + std::to_string(r.computed) + " simplified, " + std::to_string(r.already_done) +
                  " already done, " + std::to_string(r.errors.size()) + " failed, in " + std::to_string(r.seconds) +
                  " s");
  for (const std::string& e : r.errors) std::cerr << "meshsimp: error: " << e << '\n';
  finish_report(a, {{"command", "job simplify"}, {"dir", a.dir}, {"regions", regions_json(r)}});
  return r.errors.empty() ? kOk : kInputError;
}

int run_stitch(const JobArgs& a, const NoteFn& note_fn) {
  const bool quiet = a.quiet;
  const StitchStage s = job_stitch(a.dir, note_fn);
  note(quiet, std::string(s.reused ? "already stitched: " : "stitched: ") + std::to_string(s.vertices) + " vertices, " +
                  std::to_string(s.faces) + " faces, " + std::to_string(s.seam_vertices) + " seam vertices");
  finish_report(a, {{"command", "job stitch"}, {"dir", a.dir}, {"stitch", stitch_json(s)}});
  return kOk;
}

int run_finish(const JobArgs& a, const NoteFn& note_fn) {
  const bool quiet = a.quiet;
  check_output_format(a.output);
  check_output_path(a.output, a.overwrite);
  auto bar = std::make_shared<Progress>("seam pass", quiet);
  const FinishStage f = job_finish(a.dir, a.output, progress_of(bar), note_fn, a.reference_rings, a.seam_rounds);
  bar->finish();
  if (!f.dropped.empty() && !quiet) {
    std::string list;
    for (const std::string& d : f.dropped) list += (list.empty() ? "" : ", ") + d;
    std::fprintf(stderr, "meshsimp: warning: %s: not carried to the output: %s\n", a.dir.c_str(), list.c_str());
  }
  note(quiet, "wrote " + a.output + ": " + std::to_string(f.vertices) + " vertices, " + std::to_string(f.faces) +
                  " faces (seam pass stopped: " + stop_reason_name(f.seam.stop) + ")");
  finish_report(a, {{"command", "job finish"}, {"dir", a.dir}, {"output", a.output}, {"finish", finish_json(f)}});
  return kOk;
}

int run_slurm_script(const JobArgs& a) {
  const Manifest m = read_manifest(a.dir);
  if (m.state != "partitioned")
    throw InputError(a.dir + ": the partition did not finish; run `meshsimp job partition` first");
  std::cout << slurm_script(a, m.region_count);
  return kOk;
}

int run_status(const JobArgs& a) {
  const JobStatus st = job_status(a.dir);
  nlohmann::json j = {
      {"dir", a.dir},
      {"stage", st.stage},
      {"input",
       {{"path", st.manifest.input.path}, {"size", st.manifest.input.size}, {"hash", hex64(st.manifest.input.hash)}}},
      {"options", st.manifest.options.to_json()},
      {"regions", st.regions},
      {"done", st.done},
      {"damaged", st.damaged},
      {"failed", st.failed},
      {"errors", st.errors},
      {"stitched", st.stitched}};
  if (a.json) {
    std::cout << json_text(j) << '\n';
  } else {
    std::printf("job %s\n  input   %s (%llu bytes, hash %s)\n  stage   %s\n  regions %zu/%zu done", a.dir.c_str(),
                st.manifest.input.path.c_str(), static_cast<unsigned long long>(st.manifest.input.size),
                hex64(st.manifest.input.hash).c_str(), st.stage.c_str(), st.done, st.regions);
    if (st.damaged) std::printf(", %zu damaged", st.damaged);
    if (st.failed) std::printf(", %zu failed", st.failed);
    std::printf("\n  stitched %s\n", st.stitched ? "yes" : "no");
    for (const std::string& e : st.errors) std::printf("  error: %s\n", e.c_str());
  }
  if (!a.report.empty()) write_json(a.report, j);
  return kOk;
}

}  // namespace

Runner register_job(CLI::App& app) {
  auto args = std::make_shared<JobArgs>();
  CLI::App* job = app.add_subcommand("job", "Out-of-core pipeline stages over a job directory (see docs/pipeline.md)");
  job->require_subcommand(1);
  CLI::App* part = bind_partition(job, *args);
  CLI::App* simp = bind_simplify(job, *args);
  CLI::App* stitch = bind_stitch(job, *args);
  CLI::App* fin = bind_finish(job, *args);
  CLI::App* status = bind_status(job, *args);
  CLI::App* slurm = bind_slurm_script(job, *args);

  return [args, part, simp, stitch, fin, status, slurm]() -> int {
    const JobArgs& a = *args;
    std::unique_ptr<tbb::global_control> threads;
    if (a.threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
    if (!a.report.empty()) check_output_path(a.report, a.overwrite, {a.input, a.output});
    const bool quiet = a.quiet;
    const NoteFn note_fn = [quiet](const std::string& s) { note(quiet, s); };
    if (part->parsed()) return run_partition(a, note_fn);
    if (simp->parsed()) return run_simplify_regions(a, note_fn);
    if (stitch->parsed()) return run_stitch(a, note_fn);
    if (fin->parsed()) return run_finish(a, note_fn);
    if (slurm->parsed()) return run_slurm_script(a);
    if (status->parsed()) return run_status(a);
    return kUsageError;
  };
}

}  // namespace meshsimp::cli
