// SPDX-License-Identifier: Apache-2.0
// stitch/seam_rounds: the bounded seam pass cuts the stitched mesh into cells
// within the budget, away from the old seams, and keeps a closed input closed
// and manifold on its way to the exact target.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "mesh/io/mesh_io.h"
#include "mesh/soup_mesh.h"
#include "pipeline/pipeline.h"
#include "stitch/seam_rounds.h"
#include "stitch/stitch.h"
#include "tests/support/cli_runner.h"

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

PieceSource one_piece(const MeshPiece& p) {
  return {1, [p](std::size_t) { return p; }};
}

// Cell of every face, by the tree's own lookup.
std::vector<std::uint32_t> cell_of_faces(const MeshPiece& g, const SeamCells& cells) {
  std::vector<std::uint32_t> cell(g.face_count());
  for (std::size_t f = 0; f < g.face_count(); ++f) {
    double c[3];
    face_centroid(g, f, c);
    cell[f] = cells.locate(c);
  }
  return cell;
}

TEST(SeamRounds, CellsHoldEveryFaceOnceWithinTheBudget) {
  const MeshPiece g = grid(41, 13, 20);
  // 960 faces: at budget 100 the first passes sample every 5th face; the
  // counts that decide a cell are exact whatever the sample.
  for (std::size_t budget : {100u, 250u, 479u, 960u}) {
    const SeamCells cells = seam_round_cells(one_piece(g), budget);
    ASSERT_GE(cells.count(), (g.face_count() + budget - 1) / budget);
    std::vector<std::size_t> held(cells.count(), 0);
    for (std::uint32_t c : cell_of_faces(g, cells)) ++held[c];
    for (std::size_t c = 0; c < cells.count(); ++c) {
      EXPECT_EQ(held[c], cells.faces[c]) << "cell " << c << ", budget " << budget;
      EXPECT_LE(held[c], budget);
      EXPECT_GT(held[c], 0u);
    }
  }
}

TEST(SeamRounds, TheCutMovesOffTheOldSeam) {
  // 40 x 12 cells, the old seam in the middle column: the median cut would
  // run along it; the chosen cut must not touch it (no seam vertex shared
  // between the two cells).
  const MeshPiece g = grid(41, 13, 20);
  const SeamCells cells = seam_round_cells(one_piece(g), g.face_count() * 6 / 10);
  ASSERT_EQ(cells.count(), 2u);
  const std::vector<std::uint32_t> cell = cell_of_faces(g, cells);
  std::vector<int> cell_of_vertex(g.vertex_count(), -1);
  std::set<std::uint32_t> shared;
  for (std::size_t f = 0; f < g.face_count(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = g.triangles[3 * f + k];
      if (cell_of_vertex[v] >= 0 && cell_of_vertex[v] != static_cast<int>(cell[f])) shared.insert(v);
      cell_of_vertex[v] = static_cast<int>(cell[f]);
    }
  EXPECT_FALSE(shared.empty());
  for (std::uint32_t v : shared) EXPECT_FALSE(g.frozen[v]) << "cut runs through old seam vertex " << v;
}

// A cell's region marks exactly the vertices other cells use too as its
// border, and the cells' counts add up to the mesh's: the grid cut into
// pieces (column strips sharing their border columns) reads the same as one.
TEST(SeamRounds, CellRegionsFreezeTheCutBorderAndCountEveryVertexOnce) {
  const MeshPiece g = grid(41, 13, 20);
  std::vector<MeshPiece> strips(4);
  for (std::size_t f = 0; f < g.face_count(); ++f) {
    MeshPiece& p = strips[static_cast<std::size_t>(g.positions[3 * g.triangles[3 * f]]) / 10];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = g.triangles[3 * f + k];
      auto at = std::find(p.ids.begin(), p.ids.end(), g.ids[v]);
      if (at == p.ids.end()) {
        p.ids.push_back(g.ids[v]);
        p.positions.insert(p.positions.end(), {g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]});
        p.frozen.push_back(g.frozen[v]);
        at = p.ids.end() - 1;
      }
      p.triangles.push_back(static_cast<std::uint32_t>(at - p.ids.begin()));
    }
  }
  const PieceSource pieces{strips.size(), [&](std::size_t i) { return strips[i]; }};
  for (const PieceSource& source : {one_piece(g), pieces}) {
    const SeamCells cells = seam_round_cells(source, 200);
    const std::vector<std::uint32_t> cell = cell_of_faces(g, cells);
    std::map<std::uint64_t, std::set<std::uint32_t>> cells_of;
    for (std::size_t f = 0; f < g.face_count(); ++f)
      for (int k = 0; k < 3; ++k) cells_of[g.ids[g.triangles[3 * f + k]]].insert(cell[f]);
    std::size_t owned = 0, free = 0;
    for (std::uint32_t c = 0; c < cells.count(); ++c) {
      SeamCellCounts n;
      const RegionData r = seam_cell_region(source, cells, c, SeamReference{}, 1.0, &n);
      owned += n.owned_vertices;
      free += n.free_vertices;
      EXPECT_EQ(r.triangles.size() / 3, cells.faces[c]);
      for (std::size_t v = 0; v < r.vertex_count(); ++v) {
        if (r.roles[v] == kHaloOnly) continue;
        ASSERT_TRUE(cells_of[r.ids[v]].count(c)) << "vertex " << r.ids[v] << " not used by cell " << c;
        EXPECT_EQ(r.roles[v] == kBoundary, cells_of[r.ids[v]].size() > 1) << "vertex " << r.ids[v];
      }
    }
    EXPECT_EQ(owned, g.vertex_count());
    std::size_t interior = 0;
    for (const auto& [id, in] : cells_of) interior += in.size() == 1;
    EXPECT_EQ(free, interior);
  }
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
  const std::string dir = test::scratch_path("rounds");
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
  // The stitched mesh (its pieces merged) is manifold: no soup splits.
  const std::uint64_t key = job_key(run.partition.manifest);
  const MeshPiece stitched = stitch_pieces(run.partition.manifest.region_count, [&](std::size_t r) {
    return read_piece(stitched_path(dir, r), key, r);
  });
  EXPECT_EQ(stitched.face_count(), run.stitch.faces);
  EXPECT_EQ(stitched.vertex_count(), run.stitch.vertices);
  EXPECT_EQ(build_soup_mesh(stitched.positions, stitched.triangles).split_faces, 0u);
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
}

// bun_zipper_res4 (non-manifold: the soup builder copies vertices) in regions
// of 100 faces: the seam round's cells hold copies, whose indices must be the
// same when a cell's curve is recorded (halo included) and when it is
// replayed. They were not: exit 1 "region curve does not match its region
// (collapse 0)".
TEST(SeamRounds, NonManifoldCellsReplayTheirRecordedCurves) {
  const std::string dir = test::scratch_path("rounds_nm");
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

// A wavy n x n vertex grid as OBJ (the seam stage's inputs of two sizes).
std::string wave_grid(int n) {
  const std::string path = test::scratch_path("wave" + std::to_string(n) + ".obj");
  std::ofstream out(path);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = double(i) / (n - 1), y = double(j) / (n - 1);
      out << "v " << x << ' ' << y << ' ' << 0.05 * std::sin(7 * x) * std::cos(5 * y) << '\n';
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i + 1, b = a + 1, c = a + 1 + n, d = a + n;
      out << "f " << a << ' ' << b << ' ' << c << "\nf " << a << ' ' << c << ' ' << d << '\n';
    }
  return path;
}

// Issue 16 item 1: the seam stage never holds the stitched mesh. Two inputs,
// the larger with 4x the faces, in the same 1,000-face regions: the stitched
// mesh grows with the input (4x), the most faces any task of the seam rounds
// holds at once does not (a cell with its halo and one piece: within 4x the
// region size). The counts are the stage's own, not RSS.
TEST(SeamRounds, WorkingSetFollowsTheRegionSizeNotTheInput) {
  std::vector<std::size_t> stitched, held;
  for (int n : {100, 200}) {
    const std::string input = wave_grid(n);
    const std::string dir = test::scratch_path("rounds_ws" + std::to_string(n));
    std::system(("rm -rf '" + dir + "'").c_str());
    JobOptions o;
    o.ratio = 0.1;
    o.region_faces = 1000;
    o.metric = "qem";
    const PipelineRun run = run_pipeline(input, dir, dir + ".ply", o);
    ASSERT_FALSE(run.finish.rounds.empty());
    std::size_t most = 0;
    for (const SeamRoundReport& r : run.finish.rounds) most = std::max(most, r.most_faces_held);
    stitched.push_back(run.stitch.faces);
    held.push_back(most);
    EXPECT_LE(most, 4 * o.region_faces) << n << " x " << n;
    // The rounds reached the target with more faces than the budget: the
    // output is written piece by piece (stitch/write_pieces.h), never held.
    EXPECT_GT(run.finish.faces, o.region_faces);
    EXPECT_LE(run.finish.most_faces_held, 4 * o.region_faces) << n << " x " << n;
    std::system(("rm -rf '" + dir + "' '" + dir + ".ply' '" + input + "'").c_str());
  }
  EXPECT_GT(stitched[1], 4 * stitched[0] * 9 / 10) << "the stitched mesh follows the input";
  EXPECT_GT(stitched[1], 10 * 1000u);
  EXPECT_LT(held[1], held[0] * 3 / 2) << held[0] << " -> " << held[1];
}

// The seam rounds run their cells in parallel and resume cell by cell: 1 or
// 2 threads, and a round missing some of its files (what a kill leaves),
// give the same bytes.
TEST(SeamRounds, ThreadsAndResumedRoundsGiveTheSameBytes) {
  const std::string input = wave_grid(120);
  const std::string dir = test::scratch_path("rounds_threads");
  std::system(("rm -rf '" + dir + "'").c_str());
  JobOptions o;
  o.ratio = 0.05;
  o.region_faces = 800;
  o.metric = "amqe";
  std::string bytes[3];
  for (int attempt = 0; attempt < 3; ++attempt) {
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, attempt == 1 ? 1 : 2);
    if (attempt == 1) std::system(("rm -rf '" + dir + "/seam'").c_str());
    if (attempt == 2)  // a killed round: the index and some curves and pieces gone
      std::system(("cd '" + dir + "/seam' && rm -f round_0.h5 round_0_curve_00001.h5 round_0_piece_0000[02].h5 "
                   "round_1*").c_str());
    const PipelineRun run = run_pipeline(input, dir, dir + ".ply", o);
    ASSERT_FALSE(run.finish.rounds.empty());
    ASSERT_GE(run.finish.rounds[0].cells, 3u);
    bytes[attempt] = test::slurp(dir + ".ply");
    std::remove((dir + ".ply").c_str());
  }
  EXPECT_FALSE(bytes[0].empty());
  EXPECT_TRUE(bytes[1] == bytes[0]) << "1 thread differs from 2";
  EXPECT_TRUE(bytes[2] == bytes[0]) << "the resumed round differs";
  std::system(("rm -rf '" + dir + "' '" + input + "'").c_str());
}

}  // namespace
}  // namespace meshsimp
