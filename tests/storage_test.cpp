// SPDX-License-Identifier: Apache-2.0
// storage/: HDF5 round trips, checksum and truncation detection, manifest
// versioning, input identity.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "mesh/errors.h"
#include "storage/hdf5_io.h"
#include "storage/job_store.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

std::string temp_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "meshsimp_storage_" + std::to_string(::getpid()) + "_" + name;
  std::system(("rm -rf '" + dir + "'").c_str());
  make_job_directory(dir);
  return dir;
}

using meshsimp::test::slurp;
void spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

RegionData sample_region(std::size_t n) {
  RegionData r;
  for (std::size_t i = 0; i < n; ++i) {
    r.positions.insert(r.positions.end(), {0.1 * i, 1.0 / (i + 1), -3.0 * i});
    r.ids.push_back(1000000007ull * i);
    r.roles.push_back(static_cast<std::uint8_t>(i % 3));
  }
  for (std::size_t i = 0; i + 2 < n; ++i)
    r.triangles.insert(r.triangles.end(), {std::uint32_t(i), std::uint32_t(i + 1), std::uint32_t(i + 2)});
  r.halo = {0, 2, 1};
  return r;
}

TEST(Storage, RegionRoundTripIsExact) {
  const std::string dir = temp_dir("region");
  const RegionData r = sample_region(50000);  // several chunks
  write_region(region_path(dir, 3), r);
  const RegionData back = read_region(region_path(dir, 3));
  EXPECT_EQ(back.positions, r.positions);
  EXPECT_EQ(back.ids, r.ids);
  EXPECT_EQ(back.roles, r.roles);
  EXPECT_EQ(back.triangles, r.triangles);
  EXPECT_EQ(back.halo, r.halo);
}

TEST(Storage, EmptyDatasetsRoundTrip) {
  const std::string dir = temp_dir("empty");
  RegionData r = sample_region(3);
  r.halo.clear();
  write_region(region_path(dir, 0), r);
  EXPECT_TRUE(read_region(region_path(dir, 0)).halo.empty());
}

TEST(Storage, PieceRoundTripAndInputBinding) {
  const std::string dir = temp_dir("piece");
  MeshPiece p;
  p.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  p.ids = {5, 9, 11};
  p.frozen = {1, 0, 1};
  p.triangles = {0, 1, 2};
  p.stats = {{"stop_reason", "target vertices"}};
  write_piece(result_path(dir, 0), p, 0xabcdef);
  const MeshPiece back = read_piece(result_path(dir, 0), 0xabcdef);
  EXPECT_EQ(back.positions, p.positions);
  EXPECT_EQ(back.ids, p.ids);
  EXPECT_EQ(back.frozen, p.frozen);
  EXPECT_EQ(back.triangles, p.triangles);
  EXPECT_EQ(back.stats, p.stats);
  EXPECT_TRUE(piece_is_valid(result_path(dir, 0), 0xabcdef));
  EXPECT_FALSE(piece_is_valid(result_path(dir, 0), 0x123));     // another input's result
  EXPECT_FALSE(piece_is_valid(result_path(dir, 1), 0xabcdef));  // missing
}

TEST(Storage, FlippedByteInDataIsDetectedByTheChecksum) {
  const std::string dir = temp_dir("flip");
  const std::string path = region_path(dir, 0);
  write_region(path, sample_region(20000));
  std::string bytes = slurp(path);
  // Flip bytes spread over the file's data area; whichever chunk or metadata
  // block each hits, the read must fail, never return altered numbers.
  int detected = 0, trials = 0;
  for (std::size_t at = bytes.size() / 4; at < bytes.size() * 3 / 4; at += bytes.size() / 20) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    spit(path, bad);
    ++trials;
    try {
      const RegionData r = read_region(path);
      const RegionData good = sample_region(20000);
      EXPECT_TRUE(r.positions == good.positions && r.ids == good.ids && r.triangles == good.triangles)
          << "corruption at byte " << at << " went unnoticed";
    } catch (const StoreCorrupt&) {
      ++detected;
    }
  }
  EXPECT_GT(detected, trials / 2);
}

TEST(Storage, TruncatedFileIsCorrupt) {
  const std::string dir = temp_dir("trunc");
  const std::string path = result_path(dir, 0);
  MeshPiece p;
  p.positions.assign(30000, 1.5);
  p.ids.assign(10000, 7);
  p.frozen.assign(10000, 0);
  write_piece(path, p, 1);
  const std::string bytes = slurp(path);
  spit(path, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(read_piece(path, 1), StoreCorrupt);
  EXPECT_FALSE(piece_is_valid(path, 1));
  spit(path, "");
  EXPECT_FALSE(piece_is_valid(path, 1));
}

TEST(Storage, ManifestRoundTripAndVersionCheck) {
  const std::string dir = temp_dir("manifest");
  Manifest m;
  m.meshsimp_version = "test";
  m.input = {"/some/input.ply", 1234, 0xfeedfacecafebeefull};
  m.options.region_faces = 777;
  m.options.ratio = 0.01;
  m.options.max_error = "0.5%";
  m.state = "partitioned";
  m.region_count = 12;
  m.input_vertices = 100;
  m.input_faces = 196;
  m.bbox_diagonal = 2.5;
  write_manifest(dir, m);
  const Manifest back = read_manifest(dir);
  EXPECT_EQ(back.input.path, m.input.path);
  EXPECT_EQ(back.input.size, m.input.size);
  EXPECT_EQ(back.input.hash, m.input.hash);
  EXPECT_TRUE(back.options == m.options);
  EXPECT_EQ(back.region_count, 12u);
  EXPECT_EQ(back.state, "partitioned");
  EXPECT_DOUBLE_EQ(resolve_max_error(back.options.max_error, back.bbox_diagonal), 0.0125);

  m.format_version = kJobFormatVersion + 1;
  write_manifest(dir, m);
  try {
    read_manifest(dir);
    FAIL() << "a manifest of another version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format version"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_manifest(dir + "/nonexistent"), InputError);
}

TEST(Storage, InputIdentityFollowsContent) {
  const std::string dir = temp_dir("identity");
  const std::string path = dir + "/file.bin";
  std::string bytes(100003, 'x');
  spit(path, bytes);
  const InputIdentity a = identify_input(path);
  EXPECT_EQ(a.size, bytes.size());
  EXPECT_EQ(identify_input(path).hash, a.hash);
  bytes[50000] = 'y';
  spit(path, bytes);
  EXPECT_NE(identify_input(path).hash, a.hash);
  bytes[50000] = 'x';
  bytes.push_back('\0');  // a zero byte at the end changes the size, hence the hash
  spit(path, bytes);
  EXPECT_NE(identify_input(path).hash, a.hash);
  EXPECT_THROW(identify_input(dir + "/missing"), InputError);
}

}  // namespace
}  // namespace meshsimp
