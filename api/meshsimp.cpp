// SPDX-License-Identifier: Apache-2.0
// The public facade (include/meshsimp/meshsimp.h) over the stages: the same
// calls, in the same order, as apps/cmd_simplify.cpp and apps/cmd_measure.cpp,
// so a program gets the command's results.
#include "meshsimp/meshsimp.h"

#include <tbb/global_control.h>

#include <memory>

#include "audit/measure.h"
#include "local_simplify/attribute_cost.h"
#include "local_simplify/preset.h"
#include "local_simplify/simplify.h"
#include "local_simplify/simplify_attributes.h"
#include "mesh/bounding_box.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/soup_repair.h"
#include "mesh/io/writer.h"
#include "mesh/openmesh_log.h"
#include "mesh/soup_mesh.h"
#include "pipeline/pipeline.h"
#include "storage/job_store.h"

namespace meshsimp {

namespace {

const char* const kArrays = "mesh arrays";  // stands for the file name in error messages

void check_arrays(const Mesh& mesh) {
  if (mesh.positions.size() % 3 != 0)
    throw InputError(std::string(kArrays) + ": " + std::to_string(mesh.positions.size()) +
                     " position values, not 3 per vertex");
  if (mesh.triangles.size() % 3 != 0)
    throw InputError(std::string(kArrays) + ": " + std::to_string(mesh.triangles.size()) +
                     " triangle indices, not 3 per triangle");
  const std::size_t nv = mesh.vertex_count();
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k)
    if (mesh.triangles[k] >= nv)
      throw InputError(std::string(kArrays) + ": triangle " + std::to_string(k / 3) + " (counting from 0) refers to vertex " +
                       std::to_string(mesh.triangles[k]) + " but the mesh has only " + std::to_string(nv) +
                       " vertices");
}

// The reader's checks and repairs (mesh/io/soup_repair.h) on arrays instead
// of a file: a mesh from read() comes back as the TriMesh read_mesh built.
TriMesh to_trimesh(const Mesh& mesh, ReadReport* report) {
  check_arrays(mesh);
  io::SoupImporter soup;
  soup.points.reserve(mesh.vertex_count());
  for (std::size_t i = 0; i < mesh.positions.size(); i += 3)
    soup.points.emplace_back(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]);
  soup.corners.assign(mesh.triangles.begin(), mesh.triangles.end());
  soup.starts.reserve(mesh.face_count());
  for (std::size_t f = 0; f < mesh.face_count(); ++f) soup.starts.push_back(3 * f);
  if (soup.starts.empty()) throw InputError(std::string(kArrays) + ": no triangles");
  return io::build_mesh(kArrays, soup, report);
}

// The arrays a file written from `mesh` would hold (twins merged, as the
// writer does: mesh/twin_vertices.h).
Mesh to_arrays(const TriMesh& mesh) {
  const io::LiveMesh live = io::live_elements(mesh);
  Mesh out;
  out.positions.reserve(3 * live.vertices.size());
  for (const int v : live.vertices)
    for (int k = 0; k < 3; ++k) out.positions.push_back(mesh.point(TriMesh::VertexHandle(v))[k]);
  out.triangles.reserve(3 * live.faces.size());
  for (const auto& t : live.faces)
    for (const int v : t) out.triangles.push_back(static_cast<std::uint32_t>(v));
  return out;
}

Repairs to_repairs(const ReadReport& r) {
  return {r.polygons_triangulated, r.degenerate_faces_dropped, r.duplicate_faces_dropped,
          r.faces_reoriented,      r.nonmanifold_faces_split,  r.unreferenced_vertices_removed};
}

std::map<std::string, std::size_t> refusal_counts(const SimplifyResult& r) {
  std::map<std::string, std::size_t> counts;
  for (std::size_t k = 1; k < kRefusalKinds; ++k) counts[refusal_name(static_cast<Refusal>(k))] = r.refused[k];
  return counts;
}

Distance to_distance(const MeshDistance& d) {
  Distance out;
  out.hausdorff = d.hausdorff;
  out.rms = d.rms;
  out.max_rms = d.max_rms;
  out.mean = d.mean;
  out.bbox_diagonal = d.bbox_diagonal;
  out.quadratic_error = d.quadratic_error;
  out.forward_max = d.forward.max;
  out.forward_rms = d.forward.rms;
  out.forward_mean = d.forward.mean;
  out.backward_max = d.backward.max;
  out.backward_rms = d.backward.rms;
  out.backward_mean = d.backward.mean;
  return out;
}

// The ranges the command line checks (apps/cmd_simplify.cpp), with its option names.
void check_options(const Options& o) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw OptionError(what);
  };
  require(o.vertices > 0 || o.faces > 0 || o.ratio > 0 || !o.max_error.empty() || !o.max_deviation.empty(),
          "no stop condition: set vertices, faces, ratio, max_error or max_deviation");
  if (!o.max_deviation.empty()) resolve_max_error(o.max_deviation, 1);  // a bad number is an OptionError
  require(o.ratio >= 0 && o.ratio <= 1, "ratio " + std::to_string(o.ratio) + " is not in (0, 1]");
  require(o.optimize_placement >= 0 && o.optimize_placement <= 100, "optimize_placement is not in [0, 100]");
  simplify_preset(o.preset);  // throws OptionError naming the presets
  require(o.fit.value_or(0) >= 0 && o.fit.value_or(0) <= 20, "fit is not in [0, 20]");
  require(o.qem_until.value_or(0) >= 0 && o.qem_until.value_or(0) <= 1e6, "qem_until is not in [0, 1e6]");
  require(o.flip_rounds.value_or(0) >= 0 && o.flip_rounds.value_or(0) <= 20, "flip_rounds is not in [0, 20]");
  require(o.min_subdivision >= 0 && o.min_subdivision <= 6, "min_subdivision is not in [0, 6]");
  require(o.max_subdivision >= 0 && o.max_subdivision <= 6, "max_subdivision is not in [0, 6]");
  require(o.threads >= 0 && o.threads <= 1024, "threads is not in [0, 1024]");
  parse_metric(o.metric);  // throws OptionError naming the metric
  if (!o.attribute_weight.empty()) parse_attribute_weights(o.attribute_weight);  // throws OptionError
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

// run_in_core of apps/cmd_simplify.cpp without the printing; `source` names
// the input in errors.
Report simplify_in_place(TriMesh& mesh, const Options& o, const std::string& source,
                         const MeshAttributes& attributes = {}, MeshAttributes* carried = nullptr) {
  check_options(o);
  const auto threads = limit_threads(o.threads);
  const TriMesh original = o.measure ? mesh : TriMesh();
  SimplifyOptions options;
  options.metric = parse_metric(o.metric);
  options.target_vertices = o.vertices;
  options.target_faces = o.faces;
  options.target_ratio = o.ratio;
  options.max_error = resolve_max_error(o.max_error, bounding_box(mesh).diagonal());
  options.max_deviation = resolve_max_error(o.max_deviation, bounding_box(mesh).diagonal());
  options.optimize_placement = o.optimize_placement;
  options.min_subdivision = o.min_subdivision;
  options.max_subdivision = o.max_subdivision;
  const SimplifyPreset preset = simplify_preset(o.preset);
  options.fit_iterations = o.fit.value_or(preset.fit_iterations);
  options.qem_until = o.qem_until.value_or(preset.qem_until);
  options.flip_rounds = o.flip_rounds.value_or(preset.flip_rounds);
  options.fit_quartic = preset.fit_quartic;
  options.progress = o.progress;
  if (!o.attribute_weight.empty())
    weigh_attributes(attributes, parse_attribute_weights(o.attribute_weight), bounding_box(mesh).diagonal(), source,
                     &options);
  MeshAttributes none;
  const SimplifyResult r = simplify_with_attributes(mesh, options, attributes, {}, carried ? carried : &none);
  if (o.progress) o.progress(1.0);  // the engine's last call may be short of 1 (a stop before the target)
  Report report;
  report.input_vertices = r.input_vertices;
  report.input_faces = r.input_faces;
  report.vertices = r.vertices;
  report.faces = r.faces;
  report.collapses = r.collapses;
  report.rejected_candidates = r.rejected_candidates;
  report.estimated_rms = r.estimated_rms;
  report.stop_reason = stop_reason_name(r.stop);
  report.target_reached = target_reached(r.stop);
  report.refused = refusal_counts(r);
  report.preset = o.preset;
  report.qem_until = options.qem_until;
  report.fit = options.fit_iterations;
  report.flip_rounds = options.flip_rounds;
  report.flips = r.flips;
  report.seconds = r.seconds;
  report.fit_seconds = r.fit_seconds;
  if (o.measure) report.distance = to_distance(measure_distance(original, mesh));
  return report;
}

}  // namespace

const char* version() { return MESHSIMP_VERSION; }

Mesh read(const std::string& path, Repairs* repairs) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  ReadReport report;
  const Mesh mesh = to_arrays(read_mesh(path, &report));
  if (repairs) *repairs = to_repairs(report);
  return mesh;
}

void write(const Mesh& mesh, const std::string& path) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  check_arrays(mesh);
  // As given: no reorientation; a face OpenMesh cannot link gets copied
  // corners, written back as the one vertex they stand for.
  write_mesh(twinned_mesh(build_soup_mesh(mesh.positions, mesh.triangles)), path);
}

Simplified simplify(const Mesh& mesh, const Options& options) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  ReadReport read_report;
  TriMesh working = to_trimesh(mesh, &read_report);
  Simplified out;
  out.report = simplify_in_place(working, options, kArrays);
  out.report.repairs = to_repairs(read_report);
  out.mesh = to_arrays(working);
  return out;
}

Report simplify_file(const std::string& input, const std::string& output, const Options& options) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  ReadReport read_report;
  MeshAttributes attributes, carried;
  TriMesh mesh = read_mesh(input, &read_report, &attributes);
  Report report = simplify_in_place(mesh, options, input, attributes, &carried);
  report.repairs = to_repairs(read_report);
  WriteOptions write_options;
  write_options.attributes = &carried;
  write_mesh(mesh, output, write_options);
  return report;
}

Distance measure(const Mesh& a, const Mesh& b, std::size_t samples, std::uint64_t seed) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  ReadReport ra, rb;
  const TriMesh mesh_a = to_trimesh(a, &ra), mesh_b = to_trimesh(b, &rb);
  MeasureOptions options;
  options.samples = samples;
  options.seed = seed;
  return to_distance(measure_distance(mesh_a, mesh_b, options));
}

JobReport run_job(const std::string& input, const std::string& job_dir, const std::string& output,
                  const Options& options, std::size_t region_faces) {
  route_openmesh_log();  // as main() does: OpenMesh's log off the console
  check_options(options);
  if (options.measure) throw OptionError("measure is not available out of core (measure the output afterwards)");
  if (!options.max_deviation.empty()) throw OptionError("max_deviation is not available out of core");
  const auto threads = limit_threads(options.threads);
  JobOptions o;
  o.region_faces = region_faces;
  o.metric = options.metric;
  o.ratio = options.ratio;
  o.target_vertices = options.vertices;
  o.target_faces = options.faces;
  o.max_error = options.max_error;
  o.optimize_placement = options.optimize_placement;
  o.min_subdivision = options.min_subdivision;
  o.max_subdivision = options.max_subdivision;
  // The schedule and the fitting pass (on every replayed region and in the seam pass), as `simplify --job`.
  const SimplifyPreset preset = simplify_preset(options.preset);
  o.qem_until = options.qem_until.value_or(preset.qem_until);
  o.fit_iterations = options.fit.value_or(preset.fit_iterations);
  o.flip_rounds = options.flip_rounds.value_or(preset.flip_rounds);
  o.fit_quartic = preset.fit_quartic;
  // Keyed only when it weighs (as `simplify --job`); job_partition checks it against the input.
  if (!options.attribute_weight.empty() && parse_attribute_weights(options.attribute_weight).any())
    o.attribute_weight = options.attribute_weight;
  const ProgressFn progress = options.progress;
  const PipelineRun run = run_pipeline(input, job_dir, output, o, [&](const std::string&) { return progress; });
  JobReport report;
  report.input_vertices = run.partition.manifest.input_vertices;
  report.input_faces = run.partition.manifest.input_faces;
  report.vertices = run.finish.vertices;
  report.faces = run.finish.faces;
  report.regions = run.partition.manifest.region_count;
  report.regions_computed = run.regions.computed;
  report.regions_already_done = run.regions.already_done;
  report.estimated_rms = run.finish.seam.estimated_rms;
  report.stop_reason = stop_reason_name(run.finish.seam.stop);
  report.target_reached = run.finish.target_reached;
  report.refused = refusal_counts(run.finish.seam);
  return report;
}

}  // namespace meshsimp
