// SPDX-License-Identifier: Apache-2.0
// meshsimp measure A B: Metro-style two-sided distance between two meshes,
// printed for people (default) or as JSON, optionally with B written out
// coloured by its per-vertex distance to A.
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "apps/cli.h"
#include "audit/measure.h"
#include "audit/measure_attributes.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"

namespace meshsimp::cli {

namespace {

struct MeasureArgs {
  std::string a, b, report, colored;
  std::size_t samples = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  bool json = false, quiet = false, overwrite = false, attributes = false;
};

bool ends_with_ply(std::string path) {
  std::transform(path.begin(), path.end(), path.begin(), [](unsigned char c) { return std::tolower(c); });
  return path.size() >= 4 && path.compare(path.size() - 4, 4, ".ply") == 0;
}

// Blue (0) -> cyan -> green -> yellow -> red (1).
std::array<unsigned char, 3> ramp(double t) {
  t = std::min(1.0, std::max(0.0, t));
  const double s = 4 * t;
  const int segment = std::min(3, static_cast<int>(s));
  const auto up = static_cast<unsigned char>(std::lround(255 * (s - segment)));
  const auto down = static_cast<unsigned char>(255 - up);
  switch (segment) {
    case 0:
      return {0, up, 255};
    case 1:
      return {0, 255, down};
    case 2:
      return {up, 255, 0};
    default:
      return {255, down, 0};
  }
}

nlohmann::json one_sided_json(const OneSidedDistance& d) {
  return {{"max", d.max},
          {"mean", d.mean},
          {"rms", d.rms},
          {"samples", d.samples},
          {"vertex_samples", d.vertex_samples},
          {"edge_samples", d.edge_samples},
          {"face_samples", d.face_samples},
          {"area", d.area}};
}

nlohmann::json distance_json(const MeasureArgs& a, const MeshDistance& d) {
  const double diag = d.bbox_diagonal > 0 ? d.bbox_diagonal : 1.0;
  return {{"a", a.a},
          {"b", a.b},
          {"forward", one_sided_json(d.forward)},
          {"backward", one_sided_json(d.backward)},
          {"hausdorff", d.hausdorff},
          {"rms", d.rms},
          {"max_rms", d.max_rms},
          {"mean", d.mean},
          {"bbox_diagonal", d.bbox_diagonal},
          {"quadratic_error", d.quadratic_error},
          {"relative",
           {{"hausdorff", d.hausdorff / diag},
            {"rms", d.rms / diag},
            {"max_rms", d.max_rms / diag},
            {"mean", d.mean / diag}}}};
}

void print_human(const MeasureArgs& a, const MeshDistance& d) {
  const double diag = d.bbox_diagonal > 0 ? d.bbox_diagonal : 1.0;
  auto cell = [diag](double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g (%.4g%%)", x, 100 * x / diag);
    return std::string(buf);
  };
  std::printf("A: %s\nB: %s\n", a.a.c_str(), a.b.c_str());
  std::printf("bbox diagonal of A: %.6g (percentages below are of it)\n\n", d.bbox_diagonal);
  std::printf("%-8s %10s  %-24s %-24s %s\n", "", "samples", "max", "mean", "rms");
  for (const auto& [name, s] : {std::make_pair("A -> B", &d.forward), std::make_pair("B -> A", &d.backward)})
    std::printf("%-8s %10zu  %-24s %-24s %s\n", name, s->samples, cell(s->max).c_str(), cell(s->mean).c_str(),
                cell(s->rms).c_str());
  std::printf("\nHausdorff distance   %s\n", cell(d.hausdorff).c_str());
  std::printf("two-sided RMS        %s  (sqrt((rms_AB^2 + rms_BA^2) / 2))\n", cell(d.rms).c_str());
  std::printf("larger one-sided RMS %s\n", cell(d.max_rms).c_str());
  std::printf("larger one-sided mean %s\n", cell(d.mean).c_str());
  std::printf("quadratic error      %.6g  (eq. 3.3: (int_A d^2 + int_B d^2) / (area_A + area_B); sqrt %s)\n",
              d.quadratic_error, cell(std::sqrt(d.quadratic_error)).c_str());
}

}  // namespace

Runner register_measure(CLI::App& app) {
  auto args = std::make_shared<MeasureArgs>();
  CLI::App* cmd = app.add_subcommand(
      "measure",
      "Two-sided Metro-style distance between meshes A and B (vertices, edges and faces sampled; exact closest "
      "points). A is usually the original, B the simplified mesh.");
  cmd->add_option("a", args->a, "Mesh A (the reference; its bbox diagonal scales the relative errors)")->required();
  cmd->add_option("b", args->b, "Mesh B")->required();
  cmd->add_option("--samples", args->samples,
                  "Samples per direction, composed as Metro does: all vertices, edges at the square root of the "
                  "face density, faces (default: 10 x the larger face count)")
      ->check(count_range(0, 1000000000));
  cmd->add_option("--seed", args->seed, "Seed of the face-sample jitter (results are deterministic per seed)")
      ->check(count_range(0, std::numeric_limits<std::uint64_t>::max() / 2))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print the result as JSON on stdout instead of the table");
  cmd->add_option("--report", args->report, "Also write the JSON result to this file");
  cmd->add_option("--colored", args->colored,
                  "Write B as PLY with per-vertex distance to A as colour (blue 0 -> red Hausdorff) and as float "
                  "quality");
  cmd->add_flag("--attributes", args->attributes,
                "Also the attribute errors, for what A carries (B must carry it too), both directions: with vertex "
                "colours, RMS and max of the RGB distance, 0..255 per channel, each sample's colour against the other "
                "surface's at its closest point; with normals (B's too), the angle between them the same way, in "
                "degrees; with texture coordinates, the texture deviation: each sample's 3D "
                "distance to the other surface's point of the same texture coordinate and material (the nearest one "
                "where charts overlap)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace the report and coloured mesh if they exist");
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");

  return [args]() -> int {
    const MeasureArgs& a = *args;
    std::unique_ptr<tbb::global_control> threads;
    if (a.threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
    if (!a.colored.empty() && !ends_with_ply(a.colored))
      throw OptionError("--colored: the coloured mesh must be a .ply file (got '" + a.colored + "')");
    if (!a.report.empty() && a.report == a.colored) throw OptionError("--report and --colored name the same file");
    if (!a.report.empty()) check_output_path(a.report, a.overwrite, {a.a, a.b});
    if (!a.colored.empty()) check_output_path(a.colored, a.overwrite, {a.a, a.b});

    note(a.quiet, "reading " + a.a);
    const TriMesh mesh_a = read_mesh(a.a);
    note(a.quiet, "reading " + a.b);
    const TriMesh mesh_b = read_mesh(a.b);

    MeasureOptions options;
    options.samples = a.samples;
    options.seed = a.seed;
    Progress progress("measure", a.quiet);
    options.progress = [&progress](double f) { progress.update(f); };
    const MeshDistance d = measure_distance(mesh_a, mesh_b, options);
    progress.finish();

    nlohmann::json result = distance_json(a, d);
    ColorError color, normal;
    TextureDeviation texture;
    bool has_color = false, has_texture = false, has_normal = false;
    if (a.attributes) {
      MeshAttributes colors_a, colors_b;
      const TriMesh cut_a = read_mesh(a.a, nullptr, &colors_a), cut_b = read_mesh(a.b, nullptr, &colors_b);
      // What A carries is measured; B must carry it too.
      has_color = colors_a.has_color(), has_texture = colors_a.has_texcoord(), has_normal = colors_a.has_normal();
      if (!has_color && !has_texture && !has_normal)
        throw OptionError("--attributes: mesh A has no vertex colours, normals or texture coordinates");
      // Normals only where both have them: an output may leave them to be
      // recomputed (glTF viewers, peers), which says nothing of its colours.
      if (has_normal && !colors_b.has_normal()) {
        if (!has_color && !has_texture) throw OptionError("--attributes: mesh B has no normals");
        note(a.quiet, "mesh B has no normals: the normal error is not measured");
        has_normal = false;
      }
      if (has_color) {
        note(a.quiet, "measuring the colour error");
        color = measure_color(cut_a, colors_a, cut_b, colors_b, a.samples, a.seed);
        result["color"] = {
            {"rms", color.rms},
            {"max", color.max},
            {"a_to_b", {{"rms", color.forward.rms}, {"max", color.forward.max}, {"samples", color.forward.samples}}},
            {"b_to_a", {{"rms", color.backward.rms}, {"max", color.backward.max}, {"samples", color.backward.samples}}},
            {"units", "RGB distance, 0..255 per channel"}};
      }
      if (has_normal) {
        note(a.quiet, "measuring the normal error");
        normal = measure_normal(cut_a, colors_a, cut_b, colors_b, a.samples, a.seed);
        result["normal"] = {
            {"rms", normal.rms},
            {"max", normal.max},
            {"a_to_b", {{"rms", normal.forward.rms}, {"max", normal.forward.max}, {"samples", normal.forward.samples}}},
            {"b_to_a", {{"rms", normal.backward.rms}, {"max", normal.backward.max}, {"samples", normal.backward.samples}}},
            {"units", "degrees between the interpolated normals"}};
      }
      if (has_texture) {
        note(a.quiet, "measuring the texture deviation");
        texture = measure_texture_deviation(cut_a, colors_a, cut_b, colors_b, a.samples, a.seed);
        const auto side = [](const OneSidedTextureDeviation& s) {
          return nlohmann::json{{"rms", s.rms},
                                {"max", s.max},
                                {"samples", s.samples},
                                {"outside", s.outside},
                                {"outside_rms", s.outside_rms}};
        };
        result["texture_deviation"] = {
            {"rms", texture.rms},
            {"max", texture.max},
            {"a_to_b", side(texture.forward)},
            {"b_to_a", side(texture.backward)},
            {"units",
             "model units: 3D distance to the other surface's point of the same texture coordinate and material"}};
      }
    }
    print_result(
        result, a.json,
        [&] {
          print_human(a, d);
          if (has_color)
            std::printf("colour error (RGB distance, 0..255 per channel): rms %.6g  max %.6g  | A->B rms %.6g max %.6g | B->A rms %.6g max %.6g\n",
                        color.rms, color.max, color.forward.rms, color.forward.max, color.backward.rms, color.backward.max);
          if (has_normal)
            std::printf("normal error (degrees): rms %.6g  max %.6g  | A->B rms %.6g max %.6g | B->A rms %.6g max %.6g\n",
                        normal.rms, normal.max, normal.forward.rms, normal.forward.max, normal.backward.rms,
                        normal.backward.max);
          if (has_texture)
            std::printf(
                "texture deviation (3D distance to the point of the same texture coordinate and material, %% of "
                "bbox diagonal): rms %.6g (%.4f%%)  max %.6g (%.4f%%)  | A->B rms %.6g max %.6g, %zu of %zu samples "
                "outside B's atlas (rms %.6g) | B->A rms %.6g max %.6g, %zu of %zu outside A's (rms %.6g)\n",
                texture.rms, 100 * texture.rms / d.bbox_diagonal, texture.max, 100 * texture.max / d.bbox_diagonal,
                texture.forward.rms, texture.forward.max, texture.forward.outside, texture.forward.samples,
                texture.forward.outside_rms, texture.backward.rms, texture.backward.max, texture.backward.outside,
                texture.backward.samples, texture.backward.outside_rms);
        },
        a.report, a.quiet);

    if (!a.colored.empty()) {
      const SurfaceIndex index_a(mesh_a);
      const std::vector<double> distances = vertex_distances(mesh_b, index_a);
      std::vector<std::array<unsigned char, 3>> colors(distances.size());
      std::vector<float> quality(distances.size());
      for (std::size_t i = 0; i < distances.size(); ++i) {
        colors[i] = ramp(d.hausdorff > 0 ? distances[i] / d.hausdorff : 0.0);
        quality[i] = static_cast<float>(distances[i]);
      }
      WriteOptions write_options;
      write_options.vertex_colors = &colors;
      write_options.vertex_quality = &quality;
      write_mesh(mesh_b, a.colored, write_options);
      note(a.quiet, "wrote " + a.colored + " (B coloured by distance to A over [0, " + std::to_string(d.hausdorff) +
                        "], distance in vertex quality)");
    }
    return kOk;
  };
}

}  // namespace meshsimp::cli
