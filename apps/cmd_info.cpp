// SPDX-License-Identifier: Apache-2.0
// meshsimp info IN: what the reader repaired and the mesh's counts.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>

#include "apps/cli.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/ply_decoder.h"
#include "mesh/mesh_stats.h"
#include "partition/ply_stream.h"
#include "partition/stream_stats.h"

namespace meshsimp::cli {

namespace {

struct InfoArgs {
  std::string input, report;
  bool json = false, quiet = false, overwrite = false, stream = false, in_core = false;
};

// A PLY declaring more faces than this is streamed unless --in-core says
// otherwise (in core, 4M faces take ~1.2 GB).
constexpr std::uint64_t kStreamAboveFaces = 4000000;

bool should_stream(const InfoArgs& a) {
  if (a.in_core || !is_ply_path(a.input)) return false;
  if (a.stream) return true;
  ply::Input input(a.input);  // the header only: its errors are the in-core reader's
  const ply::Header h = ply::read_header(a.input, input);
  const std::uint64_t faces =
      (h.face >= 0 ? h.elements[h.face].count : 0) + (h.strips >= 0 ? h.elements[h.strips].count : 0);
  return faces > kStreamAboveFaces;
}

// The streaming pass's scratch directory: a new one under $TMPDIR (/tmp).
std::string scratch_directory() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/meshsimp-info-XXXXXX";
  if (!::mkdtemp(pattern.data()))
    throw OutputError(pattern + ": cannot create a scratch directory: " + std::strerror(errno) + " (set TMPDIR)");
  return pattern;
}

// The keys both paths share: what the file carries, and its name.
nlohmann::json attribute_json(const std::string& input, const MeshAttributes& a) {
  nlohmann::json j;
  j["properties"] = nlohmann::json::array();
  for (const VertexProperty& p : a.vertex)
    j["properties"].push_back({{"name", p.name}, {"type", p.type}, {"kind", role_kind(p.role)}});
  j["materials"] = a.materials;
  j["material_libraries"] = a.material_libraries;
  j["texture_wedges"] = a.cut() ? a.position.size() : 0;  // the streamed header has no wedges: 0
  j["dropped"] = a.dropped;
  j["input"] = input;
  return j;
}

// The in-core keys, from the streaming passes; what they do not count is null
// (stream_stats.h says which and why).
nlohmann::json stream_json(const std::string& input, const StreamStats& s, const MeshAttributes& a) {
  nlohmann::json j = attribute_json(input, a);
  j["streamed"] = true;
  j["read_repairs"] = {{"polygons_triangulated", s.polygons_triangulated},
                       {"degenerate_faces_dropped", s.degenerate_faces_dropped},
                       {"duplicate_faces_dropped", s.duplicate_faces_dropped},
                       {"faces_reoriented", nullptr},
                       {"nonmanifold_faces_split", nullptr},
                       {"unreferenced_vertices_removed", s.unreferenced_vertices_removed},
                       {"vertices_welded", nullptr},
                       {"trailing_bytes_ignored", s.trailing_bytes_ignored}};
  j["vertices"] = s.vertices;
  j["faces"] = s.faces;
  j["edges"] = s.edges;
  j["boundary_edges"] = s.boundary_edges;
  j["nonmanifold_edges"] = s.nonmanifold_edges;
  j["boundary_loops"] = nullptr;
  j["nonmanifold_vertices"] = nullptr;
  j["components"] = nullptr;
  j["degenerate_faces"] = s.degenerate_faces;
  j["isolated_vertices"] = 0;
  j["bbox_min"] = {s.bbox_min[0], s.bbox_min[1], s.bbox_min[2]};
  j["bbox_max"] = {s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]};
  j["bbox_diagonal"] = s.bbox_diagonal;
  j["area"] = s.area;
  return j;
}

void print_stream_human(const std::string& input, const StreamStats& s, const MeshAttributes& a) {
  std::printf("file:                   %s (streamed: not welded, reoriented or cut at non-manifold spots)\n",
              input.c_str());
  std::printf("vertices:               %llu\n", static_cast<unsigned long long>(s.vertices));
  std::printf("faces:                  %llu\n", static_cast<unsigned long long>(s.faces));
  std::printf("edges:                  %llu\n", static_cast<unsigned long long>(s.edges));
  std::printf("boundary edges:         %llu\n", static_cast<unsigned long long>(s.boundary_edges));
  std::printf("non-manifold edges:     %llu\n", static_cast<unsigned long long>(s.nonmanifold_edges));
  std::printf("degenerate faces:       %llu\n", static_cast<unsigned long long>(s.degenerate_faces));
  std::printf("bbox min:               %.9g %.9g %.9g\n", s.bbox_min[0], s.bbox_min[1], s.bbox_min[2]);
  std::printf("bbox max:               %.9g %.9g %.9g\n", s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]);
  std::printf("bbox diagonal:          %.9g\n", s.bbox_diagonal);
  std::printf("area:                   %.9g\n", s.area);
  std::printf(
      "read repairs:           %llu polygons triangulated, %llu degenerate faces dropped, "
      "%llu duplicate faces dropped, %llu unreferenced vertices removed\n",
      static_cast<unsigned long long>(s.polygons_triangulated),
      static_cast<unsigned long long>(s.degenerate_faces_dropped),
      static_cast<unsigned long long>(s.duplicate_faces_dropped),
      static_cast<unsigned long long>(s.unreferenced_vertices_removed));
  std::string list;
  for (const VertexProperty& p : a.vertex) list += (list.empty() ? "" : ", ") + p.name + " " + p.type + " (" + role_kind(p.role) + ")";
  std::printf("vertex properties:      %s\n", list.empty() ? "none" : list.c_str());
  list.clear();
  for (const std::string& d : a.dropped) list += (list.empty() ? "" : ", ") + d;
  if (!list.empty()) std::printf("not carried:            %s\n", list.c_str());
}

nlohmann::json to_json(const std::string& input, const ReadReport& r, const MeshStats& s, const MeshAttributes& a) {
  nlohmann::json j = attribute_json(input, a);
  j["read_repairs"] = read_report_json(r);
  j["vertices"] = s.vertices;
  j["faces"] = s.faces;
  j["edges"] = s.edges;
  j["boundary_edges"] = s.boundary_edges;
  j["boundary_loops"] = s.boundary_loops;
  j["nonmanifold_vertices"] = s.nonmanifold_vertices;
  j["components"] = s.components;
  j["degenerate_faces"] = s.degenerate_faces;
  j["isolated_vertices"] = s.isolated_vertices;
  j["bbox_min"] = {s.bbox_min[0], s.bbox_min[1], s.bbox_min[2]};
  j["bbox_max"] = {s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]};
  j["bbox_diagonal"] = s.bbox_diagonal;
  j["area"] = s.area;
  return j;
}

void print_human(const std::string& input, const ReadReport& r, const MeshStats& s, const MeshAttributes& a) {
  std::printf("file:                   %s\n", input.c_str());
  std::printf("vertices:               %zu\n", s.vertices);
  std::printf("faces:                  %zu\n", s.faces);
  std::printf("edges:                  %zu\n", s.edges);
  std::printf("boundary edges:         %zu\n", s.boundary_edges);
  std::printf("boundary loops:         %zu\n", s.boundary_loops);
  std::printf("non-manifold vertices:  %zu\n", s.nonmanifold_vertices);
  std::printf("components:             %zu\n", s.components);
  std::printf("degenerate faces:       %zu\n", s.degenerate_faces);
  std::printf("isolated vertices:      %zu\n", s.isolated_vertices);
  std::printf("bbox min:               %.9g %.9g %.9g\n", s.bbox_min[0], s.bbox_min[1], s.bbox_min[2]);
  std::printf("bbox max:               %.9g %.9g %.9g\n", s.bbox_max[0], s.bbox_max[1], s.bbox_max[2]);
  std::printf("bbox diagonal:          %.9g\n", s.bbox_diagonal);
  std::printf("area:                   %.9g\n", s.area);
  std::printf(
      "read repairs:           %zu polygons triangulated, %zu degenerate faces dropped, "
      "%zu duplicate faces dropped, %zu faces reoriented, %zu non-manifold faces split off, "
      "%zu unreferenced vertices removed\n",
      r.polygons_triangulated, r.degenerate_faces_dropped, r.duplicate_faces_dropped, r.faces_reoriented,
      r.nonmanifold_faces_split, r.unreferenced_vertices_removed);
  std::string list;
  for (const VertexProperty& p : a.vertex) list += (list.empty() ? "" : ", ") + p.name + " " + p.type + " (" + role_kind(p.role) + ")";
  std::printf("vertex properties:      %s\n", list.empty() ? "none" : list.c_str());
  if (!a.materials.empty() || !a.material_libraries.empty()) {
    list.clear();
    for (const std::string& m : a.materials) list += (list.empty() ? "" : ", ") + m;
    std::string libraries;
    for (const std::string& m : a.material_libraries) libraries += (libraries.empty() ? "" : ", ") + m;
    std::printf("materials:              %s (mtllib %s)\n", list.c_str(), libraries.c_str());
  }
  if (a.cut()) std::printf("texture wedges:         %zu (vertices once cut at texture seams)\n", a.position.size());
  if (!a.dropped.empty()) {
    list.clear();
    for (const std::string& d : a.dropped) list += (list.empty() ? "" : ", ") + d;
    std::printf("not carried:            %s\n", list.c_str());
  }
}

}  // namespace

Runner register_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info",
                                     "Print a mesh's counts (vertices, boundaries, components, ...) "
                                     "and what the reader repaired");
  cmd->add_option("input", args->input, "Input mesh (.ply .obj .off .stl, optionally .gz)")->required();
  cmd->add_flag("--json", args->json, "Print the statistics as JSON on stdout");
  cmd->add_option("--report", args->report, "Also write the statistics as JSON to this file");
  cmd->add_flag("--overwrite", args->overwrite, "Replace the --report file if it exists");
  cmd->add_flag("-q,--quiet", args->quiet, "No status lines on stderr");
  auto* stream = cmd->add_flag("--stream", args->stream,
                               "PLY: count in streaming passes in bounded memory (scratch files in $TMPDIR); the "
                               "default for a PLY of more than 4M faces. Not welded, reoriented or cut at "
                               "non-manifold spots; no boundary loops, components or non-manifold vertices");
  cmd->add_flag("--in-core", args->in_core, "Read the mesh in memory whatever its size")->excludes(stream);

  return [args]() -> int {
    const InfoArgs& a = *args;
    if (!a.report.empty()) check_output_path(a.report, a.overwrite, {a.input});
    if (a.stream && !is_ply_path(a.input)) throw OptionError("--stream reads PLY files only: " + a.input);
    if (should_stream(a)) {
      const std::string scratch = scratch_directory();
      const StreamStats stats = stream_stats(a.input, scratch);
      warn_trailing_bytes(a.quiet, a.input, stats.trailing_bytes_ignored);
      const MeshAttributes attributes = attribute_names(a.input);  // the header's, as in core
      print_result(
          stream_json(a.input, stats, attributes), a.json, [&] { print_stream_human(a.input, stats, attributes); },
          a.report, a.quiet);
      return kOk;
    }
    ReadReport repairs;
    const TriMesh mesh = read_mesh(a.input, &repairs);
    warn_trailing_bytes(a.quiet, a.input, repairs.trailing_bytes_ignored);
    const MeshStats stats = compute_stats(mesh);
    // Apart: the counts above are the uncut mesh's (OBJ attributes cut at
    // texture seams; for a PLY this reads the header only).
    const MeshAttributes attributes = attribute_names(a.input);
    print_result(
        to_json(a.input, repairs, stats, attributes), a.json,
        [&] { print_human(a.input, repairs, stats, attributes); }, a.report, a.quiet);
    return kOk;
  };
}

}  // namespace meshsimp::cli
