// SPDX-License-Identifier: Apache-2.0
// stitch/write_pieces: a mesh held as pieces, written piece by piece, gives
// the bytes of the in-memory path (merged, built, written by write_mesh).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "mesh/io/mesh_io.h"
#include "mesh/soup_mesh.h"
#include "pipeline/pipeline.h"
#include "stitch/stitch.h"
#include "stitch/write_pieces.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

std::string in_memory_bytes(const PieceSource& pieces, const std::string& path) {
  const MeshPiece s = stitch_pieces(pieces.count, pieces.load);
  write_mesh(twinned_mesh(build_soup_mesh(s.positions, s.triangles)), path);
  return test::slurp(path);
}

// An nx x ny grid cut into column strips that share their border columns;
// ids spread out (every 3rd, then shuffled by a multiplier) so places are
// not the ids, and every strip holds one vertex no face uses.
std::vector<MeshPiece> strips(int nx, int ny, int count) {
  std::vector<MeshPiece> out(static_cast<std::size_t>(count));
  const auto id_of = [&](int i, int j) { return static_cast<std::uint64_t>((j * nx + i) * 7919 % 100003) * 3; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      MeshPiece& p = out[static_cast<std::size_t>(i * count / (nx - 1))];
      const int corners[2][3][2] = {{{i, j}, {i + 1, j}, {i + 1, j + 1}}, {{i, j}, {i + 1, j + 1}, {i, j + 1}}};
      for (const auto& face : corners)
        for (const auto& c : face) {
          const std::uint64_t id = id_of(c[0], c[1]);
          auto at = std::find(p.ids.begin(), p.ids.end(), id);
          if (at == p.ids.end()) {
            p.ids.push_back(id);
            p.positions.insert(p.positions.end(), {double(c[0]), double(c[1]), 0.25 * double((c[0] * c[1]) % 5)});
            p.frozen.push_back(0);
            at = p.ids.end() - 1;
          }
          p.triangles.push_back(static_cast<std::uint32_t>(at - p.ids.begin()));
        }
    }
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].ids.push_back(999999 + k);
    out[k].positions.insert(out[k].positions.end(), {-1.0, -1.0, -1.0});
    out[k].frozen.push_back(0);
  }
  return out;
}

TEST(WritePieces, PiecesWrittenOneByOneGiveTheInMemoryBytes) {
  const std::vector<MeshPiece> parts = strips(30, 17, 5);
  const PieceSource pieces{parts.size(), [&](std::size_t i) { return parts[i]; }};
  const std::string memory = test::scratch_path("pieces_memory.ply"), streamed = test::scratch_path("pieces_streamed.ply");
  const std::string expected = in_memory_bytes(pieces, memory);
  // A buffer of 1, 7 and 1M vertices: flushed after every vertex, often, once.
  for (std::size_t buffer : {std::size_t(1), std::size_t(7), std::size_t(1) << 20}) {
    const WrittenPieces w = write_pieces_ply(pieces, streamed, buffer);
    EXPECT_EQ(w.vertices, 30u * 17u);
    EXPECT_EQ(w.faces, 2u * 29u * 16u);
    EXPECT_TRUE(test::slurp(streamed) == expected) << "buffer " << buffer;
    const WrittenPieces counted = count_pieces(pieces);
    EXPECT_EQ(counted.vertices, w.vertices);
    EXPECT_EQ(counted.faces, w.faces);
  }
  std::size_t largest = 0;
  for (const MeshPiece& p : parts) largest = std::max(largest, p.face_count());
  EXPECT_EQ(write_pieces_ply(pieces, streamed).most_faces_held, largest);
  std::remove(memory.c_str());
  std::remove(streamed.c_str());
}

TEST(WritePieces, AnUnwritableOutputIsAnOutputErrorAndLeavesNoFile) {
  const std::vector<MeshPiece> parts = strips(5, 5, 2);
  const PieceSource pieces{parts.size(), [&](std::size_t i) { return parts[i]; }};
  const std::string path = test::scratch_path("no_such_dir") + "/out.ply";
  try {
    write_pieces_ply(pieces, path);
    ADD_FAILURE() << "wrote into a missing directory";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// A job whose output is larger than the region budget: `job finish` writes
// the last round's pieces one by one; the bytes are those of the in-memory
// path on the same pieces (read back from the job's seam/ files).
TEST(WritePieces, AJobOutputLargerThanTheBudgetIsTheInMemoryBytes) {
  const std::string input = test::scratch_path("streamed_out.obj");
  {
    std::ofstream out(input);
    const int n = 90;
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
  }
  const std::string dir = test::scratch_path("streamed_out.job"), out = dir + ".ply";
  std::system(("rm -rf '" + dir + "'").c_str());
  JobOptions o;
  o.ratio = 0.5;
  o.region_faces = 1000;
  o.metric = "qem";
  const PipelineRun run = run_pipeline(input, dir, out, o);
  ASSERT_FALSE(run.finish.rounds.empty());
  ASSERT_GT(run.finish.faces, 2 * o.region_faces) << "the output must be larger than the budget";
  EXPECT_EQ(run.finish.seam.stop, StopReason::not_run) << "no in-core pass";
  // In memory the output itself was the largest thing held.
  EXPECT_LE(run.finish.most_faces_held, 4 * o.region_faces);
  EXPECT_LT(run.finish.most_faces_held, run.finish.faces) << "the output was never held";
  const std::size_t round = run.finish.rounds.size() - 1, cells = run.finish.rounds.back().cells;
  const Manifest m = read_manifest(dir);
  const PieceSource last{cells, [&](std::size_t c) {
                           return read_piece(seam_path(dir, round, c, "piece"), job_key(m), seam_slot(round, c));
                         }};
  const std::string memory = test::scratch_path("streamed_out_memory.ply");
  EXPECT_TRUE(test::slurp(out) == in_memory_bytes(last, memory));
  std::system(("rm -rf '" + dir + "' '" + out + "' '" + memory + "' '" + input + "'").c_str());
}

}  // namespace
}  // namespace meshsimp
