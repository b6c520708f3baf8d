// SPDX-License-Identifier: Apache-2.0
// stitch/seam_rounds: the bounded seam pass cuts the stitched mesh into cells
// within the budget, away from the old seams, and keeps a closed input closed
// and manifold on its way to the exact target.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <set>

#include "mesh/io/mesh_io.h"
#include "mesh/soup_mesh.h"
#include "pipeline/pipeline.h"
#include "stitch/seam_rounds.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

// An nx x ny vertex grid in the plane, 2 triangles per cell; the vertex
// column x = seam_column is frozen (an old seam).
MeshPiece grid(int nx, int ny, int seam_column) {
  MeshPiece p;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      p.ids.push_back(static_cast<std::uint64_t>(j * nx + i));
      p.positions.insert(p.positions.end(), {double(i), double(j), 0.0});
      p.frozen.push_back(i == seam_column);
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const auto a = std::uint32_t(j * nx + i), b = a + 1, c = a + 1 + nx, d = a + nx;
      p.triangles.insert(p.triangles.end(), {a, b, c, a, c, d});
    }
  return p;
}

TEST(SeamRounds, CellsHoldEveryFaceOnceWithinTheBudget) {
  const MeshPiece g = grid(41, 13, 20);
  for (std::size_t budget : {100u, 250u, 479u, 960u}) {
    const auto cells = seam_round_cells(g, budget, 1.0);
    std::vector<int> seen(g.face_count(), 0);
    for (const auto& cell : cells) {
      EXPECT_LE(cell.size(), budget);
      EXPECT_FALSE(cell.empty());
      for (std::uint32_t f : cell) ++seen[f];
    }
    for (std::size_t f = 0; f < seen.size(); ++f) ASSERT_EQ(seen[f], 1) << "face " << f << ", budget " << budget;
  }
}

TEST(SeamRounds, TheCutMovesOffTheOldSeam) {
  // 40 x 12 cells, the old seam in the middle column: the median cut would
  // run along it; the chosen cut must not touch it (no seam vertex shared
  // between the two cells).
  const MeshPiece g = grid(41, 13, 20);
  const auto cells = seam_round_cells(g, g.face_count() * 6 / 10, 1.0);
  ASSERT_EQ(cells.size(), 2u);
  std::vector<int> cell_of_vertex(g.vertex_count(), -1);
  std::set<std::uint32_t> shared;
  for (int c = 0; c < 2; ++c)
    for (std::uint32_t f : cells[c])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = g.triangles[3 * f + k];
        if (cell_of_vertex[v] >= 0 && cell_of_vertex[v] != c) shared.insert(v);
        cell_of_vertex[v] = c;
      }
  EXPECT_FALSE(shared.empty());
  for (std::uint32_t v : shared) EXPECT_FALSE(g.frozen[v]) << "cut runs through old seam vertex " << v;
}

TEST(SeamRounds, CollapsesNeededFollowsTheFirstTarget) {
  EXPECT_EQ(collapses_needed(1000, 2000, 400, 0, false), 600u);
  EXPECT_EQ(collapses_needed(1000, 2000, 0, 1000, false), 500u);
  EXPECT_EQ(collapses_needed(1000, 2000, 400, 1600, false), 200u);  // faces first
  EXPECT_EQ(collapses_needed(1000, 2000, 1200, 0, false), 0u);
  EXPECT_EQ(collapses_needed(1000, 2000, 0, 0, true), SIZE_MAX);
  EXPECT_EQ(collapses_needed(1000, 2000, 0, 0, false), 0u);
}

// fandisk (closed) in 9 regions of 1,500 faces to 10%: the stitched mesh
// (2,560 faces) exceeds the budget, so one seam round runs first.
TEST(SeamRounds, PipelineWithRoundsStaysClosedManifoldAndHitsTheTarget) {
  const std::string dir = ::testing::TempDir() + "meshsimp_rounds_" + std::to_string(::getpid());
  const std::string out = dir + ".ply";
  std::system(("rm -rf '" + dir + "'").c_str());
  JobOptions o;
  o.ratio = 0.1;
  o.region_faces = 1500;
  const PipelineRun run = run_pipeline(kData + "/fandisk.off", dir, out, o);
  ASSERT_GT(run.stitch.faces, o.region_faces);
  ASSERT_EQ(run.finish.rounds.size(), 1u);
  const SeamRoundReport& r = run.finish.rounds[0];
  EXPECT_GE(r.cells, 2u);
  EXPECT_LE(r.faces, o.region_faces);
  // Almost every old seam vertex lies inside a cell and was released.
  EXPECT_EQ(r.seam_vertices, run.stitch.seam_vertices);
  EXPECT_LT(r.seam_vertices_kept * 10, r.seam_vertices) << r.seam_vertices_kept << " of " << r.seam_vertices;
  const TriMesh mesh = read_mesh(out);
  EXPECT_EQ(mesh.n_vertices(), 648u);  // round(0.1 x 6,475)
  for (auto e : mesh.edges()) ASSERT_FALSE(mesh.is_boundary(e)) << "crack at edge " << e.idx();
  // The stitched mesh and the round's result are manifold: no soup splits.
  const MeshPiece stitched = read_piece(dir + "/stitched.h5", job_key(run.partition.manifest));
  EXPECT_EQ(build_soup_mesh(stitched.positions, stitched.triangles).split_faces, 0u);
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
}

// bun_zipper_res4 (non-manifold: the soup builder copies vertices) in regions
// of 100 faces: the seam round's cells hold copies, whose indices must be the
// same when a cell's curve is recorded (halo included) and when it is
// replayed. They were not: exit 1 "region curve does not match its region
// (collapse 0)".
TEST(SeamRounds, NonManifoldCellsReplayTheirRecordedCurves) {
  const std::string dir = ::testing::TempDir() + "meshsimp_rounds_nm_" + std::to_string(::getpid());
  const std::string out = dir + ".ply";
  std::system(("rm -rf '" + dir + "'").c_str());
  JobOptions o;
  o.ratio = 0.2;
  o.region_faces = 100;
  const PipelineRun run = run_pipeline(kData + "/bun_zipper_res4.ply", dir, out, o);
  ASSERT_FALSE(run.finish.rounds.empty());
  // The file's vertices (read_mesh would count the copies it makes of the
  // non-manifold ones, mesh/twin_vertices.h).
  const std::size_t vertices = read_triangle_soup(out).points.size();
  // The target is round(0.2 x 453) = 91. The seam pass keeps the copies as
  // twins and collapses them as groups, so it gets there (it stopped at 99,
  // with the copies cut apart, before the pipeline kept twins).
  EXPECT_EQ(vertices, 91u);
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
}

}  // namespace
}  // namespace meshsimp
