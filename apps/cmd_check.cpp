// SPDX-License-Identifier: Apache-2.0
// meshsimp check IN [--reference ORIGINAL]: audits a mesh file as written
// (non-manifold edges and vertices, orientation, degenerate faces, boundary
// loops, components, faces flipped against the reference surface,
// self-intersections). Exit 0 whenever the check ran, whatever it found; the
// counts (and "clean") say what it found. Definitions: audit/mesh_check.h.
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/cli.h"
#include "audit/mesh_check.h"
#include "distance/surface_index.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"

namespace meshsimp::cli {

namespace {

struct CheckArgs {
  std::string input, reference, report;
  bool json = false, quiet = false, overwrite = false, no_self_intersections = false;
};

bool is_clean(const CheckResult& c) {
  return c.nonmanifold_edges == 0 && c.nonmanifold_vertices == 0 && c.inconsistent_edges == 0 &&
         c.degenerate_faces == 0 && c.flipped_faces == 0 && c.self_intersecting_pairs == 0;
}

nlohmann::json to_json(const CheckArgs& a, const ReadReport& read, const CheckResult& c) {
  nlohmann::json j;
  j["input"] = a.input;
  j["vertices"] = c.vertices;
  j["faces"] = c.faces;
  j["edges"] = c.edges;
  j["boundary_edges"] = c.boundary_edges;
  j["boundary_loops"] = c.boundary_loops;
  j["nonmanifold_edges"] = c.nonmanifold_edges;
  j["nonmanifold_vertices"] = c.nonmanifold_vertices;
  j["inconsistent_edges"] = c.inconsistent_edges;
  j["components"] = c.components;
  j["degenerate_faces"] = c.degenerate_faces;
  j["unreferenced_vertices"] = c.unreferenced_vertices;
  // Faces the reader dropped before the check saw them.
  j["faces_with_repeated_corners"] = read.degenerate_faces_dropped;
  j["duplicate_faces"] = read.duplicate_faces_dropped;
  j["polygons_triangulated"] = read.polygons_triangulated;
  if (c.reference_checked) {
    j["reference"] = a.reference;
    j["flipped_faces"] = c.flipped_faces;
    j["flipped_examples"] = c.flipped_examples;
  } else {
    j["reference"] = nullptr;
    j["flipped_faces"] = nullptr;
  }
  if (c.self_intersections_checked) {
    j["self_intersecting_pairs"] = c.self_intersecting_pairs;
    j["self_intersecting_faces"] = c.self_intersecting_faces;
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& [f, g] : c.intersection_examples) pairs.push_back({f, g});
    j["intersection_examples"] = pairs;
  } else {
    j["self_intersecting_pairs"] = nullptr;
    j["self_intersecting_faces"] = nullptr;
  }
  j["clean"] = is_clean(c) && read.degenerate_faces_dropped == 0 && read.duplicate_faces_dropped == 0;
  return j;
}

void print_human(const CheckArgs& a, const ReadReport& read, const CheckResult& c) {
  std::printf("file:                       %s\n", a.input.c_str());
  std::printf("vertices:                   %zu\n", c.vertices);
  std::printf("faces:                      %zu\n", c.faces);
  std::printf("edges:                      %zu\n", c.edges);
  std::printf("boundary edges:             %zu\n", c.boundary_edges);
  std::printf("boundary loops:             %zu\n", c.boundary_loops);
  std::printf("non-manifold edges:         %zu\n", c.nonmanifold_edges);
  std::printf("non-manifold vertices:      %zu\n", c.nonmanifold_vertices);
  std::printf("inconsistent edges:         %zu\n", c.inconsistent_edges);
  std::printf("components:                 %zu\n", c.components);
  std::printf("degenerate faces:           %zu\n", c.degenerate_faces);
  std::printf("unreferenced vertices:      %zu\n", c.unreferenced_vertices);
  std::printf("repeated-corner faces:      %zu\n", read.degenerate_faces_dropped);
  std::printf("duplicate faces:            %zu\n", read.duplicate_faces_dropped);
  if (c.reference_checked)
    std::printf("flipped faces:              %zu (against %s)\n", c.flipped_faces, a.reference.c_str());
  else
    std::printf("flipped faces:              not checked (no --reference)\n");
  if (c.self_intersections_checked)
    std::printf("self-intersecting pairs:    %zu (%zu faces)\n", c.self_intersecting_pairs, c.self_intersecting_faces);
  else
    std::printf("self-intersecting pairs:    not checked\n");
  const bool clean = is_clean(c) && read.degenerate_faces_dropped == 0 && read.duplicate_faces_dropped == 0;
  std::printf("verdict:                    %s\n", clean ? "clean" : "defects found");
}

}  // namespace

Runner register_check(CLI::App& app) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Audit a mesh file: non-manifold edges/vertices, orientation, degenerate faces, boundary loops, "
      "components, faces flipped against a reference, self-intersections (exit 0 when the check ran)");
  cmd->add_option("input", args->input, "Mesh to check (.ply .obj .off .stl, optionally .gz)")->required();
  cmd->add_option("--reference", args->reference,
                  "The surface the mesh should follow (e.g. the simplifier's input): "
                  "count faces whose normal opposes it");
  cmd->add_flag("--no-self-intersections", args->no_self_intersections, "Skip the self-intersection test");
  cmd->add_flag("--json", args->json, "Print the counts as JSON on stdout");
  cmd->add_option("--report", args->report, "Also write the counts as JSON to this file");
  cmd->add_flag("--overwrite", args->overwrite, "Replace the --report file if it exists");
  cmd->add_flag("-q,--quiet", args->quiet, "No status lines on stderr");

  return [args]() -> int {
    const CheckArgs& a = *args;
    if (!a.report.empty()) check_output_path(a.report, a.overwrite, {a.input, a.reference});
    note(a.quiet, "reading " + a.input);
    ReadReport read;
    const TriangleSoup soup = read_triangle_soup(a.input, &read);
    std::unique_ptr<SurfaceIndex> reference;
    if (!a.reference.empty()) {
      note(a.quiet, "reading " + a.reference);
      reference = std::make_unique<SurfaceIndex>(read_mesh(a.reference));
    }
    CheckOptions options;
    options.self_intersections = !a.no_self_intersections;
    const CheckResult result = check_mesh(soup, reference.get(), options);
    print_result(
        to_json(a, read, result), a.json, [&] { print_human(a, read, result); }, a.report, a.quiet);
    return kOk;
  };
}

}  // namespace meshsimp::cli
