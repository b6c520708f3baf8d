// SPDX-License-Identifier: Apache-2.0
// stitch/piece_cache: the seam rounds' pieces read back from the scratch
// file exactly as they were put, from any thread, in any order.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "mesh/errors.h"
#include "stitch/piece_cache.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

// Piece i: a fan of i + 1 triangles around vertex 0, ids offset by 1000 i,
// every other vertex frozen, stats naming it.
MeshPiece fan(std::size_t i) {
  MeshPiece p;
  const std::size_t n = i + 3;
  for (std::size_t v = 0; v < n; ++v) {
    p.ids.push_back(1000 * i + v);
    p.positions.insert(p.positions.end(), {0.1 * double(v), 1.0 / double(v + 1), -double(i)});
    p.frozen.push_back(static_cast<std::uint8_t>(v % 2));
  }
  for (std::uint32_t v = 1; v + 1 < n; ++v) p.triangles.insert(p.triangles.end(), {0u, v, v + 1});
  p.stats = {{"piece", i}, {"error", 0.1 * double(i)}};
  if (i % 2 == 1)  // a cut job's pieces carry their wedge fields (job format 6)
    for (std::size_t v = 0; v < n; ++v) p.position.push_back(500 * i + v / 2), p.wedge.push_back(v % 3 == 0);
  return p;
}

void expect_same(const MeshPiece& a, const MeshPiece& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EQ(a.frozen, b.frozen);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.wedge, b.wedge);
  EXPECT_EQ(a.stats, b.stats);
}

TEST(PieceCache, PiecesReadBackAsPutFromAnyThreadInAnyOrder) {
  const std::string dir = test::scratch_path("piece_cache");
  std::filesystem::create_directories(dir);
  constexpr std::size_t kPieces = 40;
  const PieceSource source{kPieces, fan};
  const std::shared_ptr<PieceCache> serial = cache_pieces(source, dir);
  PieceCache parallel(dir, kPieces);
  tbb::parallel_for(std::size_t(0), kPieces, [&](std::size_t i) { parallel.put(kPieces - 1 - i, fan(kPieces - 1 - i)); });
  std::size_t faces = 0;
  for (std::size_t i = 0; i < kPieces; ++i) faces += fan(i).face_count();
  EXPECT_EQ(serial->total_faces(), faces);
  EXPECT_EQ(parallel.total_faces(), faces);
  EXPECT_EQ(parallel.faces(7), 8u);
  const PieceSource cached = cached_pieces(serial);
  ASSERT_EQ(cached.count, kPieces);
  tbb::parallel_for(std::size_t(0), kPieces, [&](std::size_t i) {
    expect_same(cached.load(i), fan(i));
    expect_same(parallel.get(i), fan(i));
  });
  // The scratch file has no name: nothing is left in the directory.
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  EXPECT_THROW(parallel.put(3, fan(3)), std::logic_error);
  PieceCache partial(dir, 2);
  partial.put(1, fan(1));
  EXPECT_THROW(partial.get(0), std::logic_error);
  std::filesystem::remove_all(dir);
}

TEST(PieceCache, AMissingDirectoryFallsBackToTheTemporaryDirectory) {
  // A read-only job directory can still be finished (JobIntegrity.ReadOnlyJobDirectoryCanBeFinished);
  // a directory that cannot hold the file is the same case.
  PieceCache cache(test::scratch_path("piece_cache_missing") + "/no/such/dir", 1);
  cache.put(0, fan(5));
  expect_same(cache.get(0), fan(5));
}

}  // namespace
}  // namespace meshsimp
