// SPDX-License-Identifier: Apache-2.0
// partition/stream_stats.h: the streaming `info` counts. On files read_mesh
// neither welds, reorients nor cuts, exactly the in-core counts; on a
// non-manifold edge the file's own counts; sorts that spill to run files give
// the same; a truncated file is the reader's error.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/mesh_stats.h"
#include "partition/stream_stats.h"
#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string ascii_ply(const std::vector<Vec3>& points, const std::vector<std::vector<int>>& faces) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(points.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                  std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  char buf[128];
  for (const Vec3& p : points) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    s += buf;
  }
  for (const auto& f : faces) {
    s += std::to_string(f.size());
    for (int v : f) s += " " + std::to_string(v);
    s += "\n";
  }
  return s;
}

// Every count both give, equal (area and box to the bit).
void expect_same_as_in_core(const std::string& path, const StreamStatsOptions& options = {}) {
  test::ScratchDir dir;
  const StreamStats s = stream_stats(path, dir.file("scratch"), options);
  ReadReport report;
  const MeshStats m = compute_stats(read_mesh(path, &report));
  ASSERT_EQ(report.vertices_welded, 0u) << path;  // else the counts may differ by design
  ASSERT_EQ(report.faces_reoriented, 0u) << path;
  ASSERT_EQ(report.nonmanifold_faces_split, 0u) << path;
  EXPECT_EQ(s.vertices, m.vertices) << path;
  EXPECT_EQ(s.faces, m.faces) << path;
  EXPECT_EQ(s.edges, m.edges) << path;
  EXPECT_EQ(s.boundary_edges, m.boundary_edges) << path;
  EXPECT_EQ(s.nonmanifold_edges, 0u) << path;
  EXPECT_EQ(s.degenerate_faces, m.degenerate_faces) << path;
  EXPECT_EQ(s.bbox_min, m.bbox_min) << path;
  EXPECT_EQ(s.bbox_max, m.bbox_max) << path;
  EXPECT_EQ(s.bbox_diagonal, m.bbox_diagonal) << path;
  EXPECT_EQ(s.area, m.area) << path;
  EXPECT_EQ(s.polygons_triangulated, report.polygons_triangulated) << path;
  EXPECT_EQ(s.degenerate_faces_dropped, report.degenerate_faces_dropped) << path;
  EXPECT_EQ(s.duplicate_faces_dropped, report.duplicate_faces_dropped) << path;
  EXPECT_EQ(s.unreferenced_vertices_removed, report.unreferenced_vertices_removed) << path;
}

TEST(StreamStats, ASquareWithItsRepairsCountsAsInCore) {
  test::ScratchDir dir;
  const std::string path = dir.file("square.ply");
  // A quad (fan-split), a face with a repeated corner, the first triangle
  // again reversed (a duplicate), a zero-area sliver, an unused vertex.
  write(path, ascii_ply({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}},
                        {{0, 1, 2, 3}, {0, 0, 1}, {0, 2, 1}, {5, 6, 7}}));
  expect_same_as_in_core(path);
  const StreamStats s = stream_stats(path, dir.file("scratch"));
  EXPECT_EQ(s.faces, 3u);
  EXPECT_EQ(s.edges, 8u);           // square 5, sliver 3
  EXPECT_EQ(s.boundary_edges, 7u);  // all but the square's diagonal
  EXPECT_EQ(s.degenerate_faces, 1u);
  EXPECT_EQ(s.duplicate_faces_dropped, 1u);
  EXPECT_EQ(s.degenerate_faces_dropped, 1u);
  EXPECT_EQ(s.polygons_triangulated, 1u);
  EXPECT_EQ(s.unreferenced_vertices_removed, 1u);
  EXPECT_DOUBLE_EQ(s.area, 1.0);
}

TEST(StreamStats, ClosedScansCountAsInCore) {
  expect_same_as_in_core(kData + "/beethoven.ply");
  test::ScratchDir dir;
  const std::string path = dir.file("tetrahedron.ply");
  write(path, ascii_ply({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}));
  expect_same_as_in_core(path);
  const StreamStats s = stream_stats(path, dir.file("scratch"));
  EXPECT_EQ(s.edges, 6u);
  EXPECT_EQ(s.boundary_edges, 0u);
}

TEST(StreamStats, ThreeFacesOnAnEdgeAreANonManifoldEdge) {
  test::ScratchDir dir;
  const std::string path = dir.file("fin.ply");
  write(path, ascii_ply({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  const StreamStats s = stream_stats(path, dir.file("scratch"));
  EXPECT_EQ(s.vertices, 5u);
  EXPECT_EQ(s.faces, 3u);
  EXPECT_EQ(s.edges, 7u);
  EXPECT_EQ(s.nonmanifold_edges, 1u);
  EXPECT_EQ(s.boundary_edges, 6u);
}

TEST(StreamStats, SortsSpillingToRunFilesGiveTheSameCounts) {
  // A 40 x 40 grid: 3200 triangles, 9600 edge uses: several runs of 1024.
  std::vector<Vec3> points;
  std::vector<std::vector<int>> faces;
  const int n = 40;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.push_back({i * 0.1, j * 0.1, 0.01 * ((i * 7 + j * 3) % 5)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  faces.push_back({5, 6, 47});  // a duplicate, far from its first
  test::ScratchDir dir;
  const std::string path = dir.file("grid.ply");
  write(path, ascii_ply(points, faces));
  StreamStatsOptions small;
  small.memory_bytes = 1;  // the floor: 1024 records a run
  small.cache_bytes = 1;   // four blocks
  expect_same_as_in_core(path, small);
  const StreamStats s = stream_stats(path, dir.file("scratch"), small);
  EXPECT_EQ(s.faces, 3200u);
  EXPECT_EQ(s.duplicate_faces_dropped, 1u);
  EXPECT_EQ(s.boundary_edges, 160u);
  EXPECT_EQ(s.edges, 3u * n * n + 2u * n);
}

TEST(StreamStats, ATruncatedFileIsTheReadersError) {
  test::ScratchDir dir;
  const std::string path = kData + "/defects/truncated_binary.ply";
  try {
    stream_stats(path, dir.file("scratch"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  const test::RunResult r = test::run_meshsimp("info --stream '" + path + "'");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("meshsimp: error: " + path + ": "), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(StreamStats, CliStreamGivesTheInCoreJson) {
  const std::string path = kData + "/beethoven.ply";
  const test::RunResult a = test::run_meshsimp("info --json --in-core '" + path + "'");
  const test::RunResult b = test::run_meshsimp("info --json --stream '" + path + "'");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json x = nlohmann::json::parse(a.out), y = nlohmann::json::parse(b.out);
  EXPECT_EQ(y["streamed"], true);
  for (const char* key : {"vertices", "faces", "edges", "boundary_edges", "degenerate_faces", "isolated_vertices",
                          "bbox_min", "bbox_max", "bbox_diagonal", "area", "properties", "dropped", "materials",
                          "material_libraries", "texture_wedges"})
    EXPECT_EQ(x[key], y[key]) << key;
  EXPECT_TRUE(y["components"].is_null());
  const test::RunResult off = test::run_meshsimp("info --stream '" + kData + "/bones.off'");
  EXPECT_EQ(off.code, 2) << off.err;
}

}  // namespace
}  // namespace meshsimp
