// SPDX-License-Identifier: Apache-2.0
// storage/: HDF5 round trips, checksum and truncation detection, manifest
// versioning, input identity.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <fcntl.h>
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
  const std::string dir = test::scratch_path("storage_" + name);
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
  write_region(region_path(dir, 3), r, 42, 3);
  const RegionData back = read_region(region_path(dir, 3), 42, 3);
  EXPECT_EQ(back.positions, r.positions);
  EXPECT_EQ(back.ids, r.ids);
  EXPECT_EQ(back.roles, r.roles);
  EXPECT_EQ(back.triangles, r.triangles);
  EXPECT_EQ(back.halo, r.halo);
  EXPECT_TRUE(back.attributes.empty() && back.position.empty() && back.chart.empty());
}

// Format 6: a region of a job with attributes holds every vertex's values
// (K per vertex) and, for a mesh cut at texture wedges, its position, wedge
// flag, chart and material; a piece holds position and wedge.
TEST(Storage, AttributeArraysRoundTrip) {
  const std::string dir = temp_dir("attributes");
  RegionData r = sample_region(2000);
  const std::size_t n = r.vertex_count();
  for (std::size_t v = 0; v < n; ++v) {
    r.attributes.insert(r.attributes.end(), {v * 0.5, 255.0 - v % 256, -1.25});
    r.position.push_back(v / 2);
    r.wedge.push_back(v % 3 == 0);
    r.chart.push_back(static_cast<std::uint32_t>(v % 7));
    r.material.push_back(v % 5 == 0 ? UINT32_MAX : 2);
  }
  write_region(region_path(dir, 1), r, 42, 1);
  const RegionData back = read_region(region_path(dir, 1), 42, 1);
  EXPECT_EQ(back.attributes, r.attributes);
  EXPECT_EQ(back.position, r.position);
  EXPECT_EQ(back.wedge, r.wedge);
  EXPECT_EQ(back.chart, r.chart);
  EXPECT_EQ(back.material, r.material);

  MeshPiece p;
  p.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  p.ids = {5, 9, 11};
  p.frozen = {1, 0, 1};
  p.triangles = {0, 1, 2};
  p.position = {4, 4, 7};
  p.wedge = {1, 1, 0};
  write_piece(result_path(dir, 0), p, 42, 0);
  const MeshPiece piece = read_piece(result_path(dir, 0), 42, 0);
  EXPECT_EQ(piece.position, p.position);
  EXPECT_EQ(piece.wedge, p.wedge);
}

TEST(Storage, EmptyDatasetsRoundTrip) {
  const std::string dir = temp_dir("empty");
  RegionData r = sample_region(3);
  r.halo.clear();
  write_region(region_path(dir, 0), r, 42, 0);
  EXPECT_TRUE(read_region(region_path(dir, 0), 42, 0).halo.empty());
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
  write_region(path, sample_region(20000), 42, 0);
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
      const RegionData r = read_region(path, 42, 0);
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
  m.attributes = {{"vertex", {{{"name", "red"}, {"type", "uchar"}, {"role", 1}}}}, {"cut", false}};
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
  EXPECT_EQ(back.attributes, m.attributes);
  EXPECT_DOUBLE_EQ(resolve_max_error(back.options.max_error, back.bbox_diagonal), 0.0125);

  // Version 4 merged the stitched mesh into one stitched.h5 (job stitch and
  // finish held it whole); version 5 held geometry only (its output dropped
  // the input's attributes): both refused by name, never half-read.
  for (const std::uint64_t old : {4u, 5u}) {
    m.format_version = old;
    write_manifest(dir, m);
    try {
      read_manifest(dir);
      FAIL() << "a version-" << old << " manifest was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("job directory has format version " + std::to_string(old) +
                                           ", this meshsimp reads version 6; re-run the job in a new directory"),
                std::string::npos)
          << e.what();
    }
  }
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

// Issue 13: a file belongs to one slot of one job. A region file or result
// copied over another region's, or taken from another job, is refused.
TEST(Storage, FilesAreTiedToTheirJobAndRegion) {
  const std::string dir = temp_dir("slot");
  write_region(region_path(dir, 1), sample_region(10), 42, 1);
  ASSERT_EQ(std::system(("cp '" + region_path(dir, 1) + "' '" + region_path(dir, 0) + "'").c_str()), 0);
  try {
    read_region(region_path(dir, 0), 42, 0);
    FAIL() << "region 1's file was read as region 0";
  } catch (const StoreCorrupt& e) {
    EXPECT_NE(std::string(e.what()).find("is the file of region 1, not of region 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_region(region_path(dir, 1), 43, 1), StoreCorrupt);  // another job's
  RegionCurve c;
  c.removed = {1};
  c.kept = {2};
  c.positions = {0, 0, 0};
  c.costs = {0.5};
  write_curve(result_path(dir, 1), c, 42, 1);
  EXPECT_TRUE(curve_is_valid(result_path(dir, 1), 42, 1));
  EXPECT_FALSE(curve_is_valid(result_path(dir, 1), 42, 0));
  EXPECT_FALSE(curve_is_valid(result_path(dir, 1), 43, 1));
  // The key follows the input and every option.
  Manifest m;
  m.input.hash = 7;
  const std::uint64_t key = job_key(m);
  m.options.ratio = 0.5;
  EXPECT_NE(job_key(m), key);
  m.options.ratio = 0;
  m.input.hash = 8;
  EXPECT_NE(job_key(m), key);
  // qem_until is in the options (and the key) only when set: jobs made
  // before it existed keep their key; set, it is kept and changes the key.
  m.input.hash = 7;
  EXPECT_EQ(m.options.to_json().count("qem_until"), 0u);
  EXPECT_EQ(job_key(m), key);
  m.options.qem_until = 1.3;
  EXPECT_NE(job_key(m), key);
  EXPECT_EQ(JobOptions::from_json(m.options.to_json()).qem_until, 1.3);
}

// Issue 13, item 1: HDF5's fletcher32 covers chunk data only, so a flipped
// bit in a datatype, a dataspace or an attribute read back as a wrong value
// (an output at the origin, a region missing) with exit 0. Every single-bit
// flip anywhere in a file of each kind must now fail the read or read back
// what was written.
// One flipped bit per byte (bit at % 8, so every bit position is hit), in
// place: the file keeps its size, as on a bad disk.
template <class Read, class Same>
void every_bit_flip_is_caught(const std::string& path, Read read, Same same, const char* what) {
  const std::string bytes = slurp(path);
  const int fd = ::open(path.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0) << path;
  std::size_t caught = 0, silent = 0;
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    const char bad = static_cast<char>(bytes[at] ^ (1 << (at % 8)));
    ASSERT_EQ(::pwrite(fd, &bad, 1, static_cast<off_t>(at)), 1);
    try {
      if (!same(read())) ++silent;
    } catch (const InputError&) {  // StoreCorrupt, or the manifest's InputError
      ++caught;
    }
    ASSERT_EQ(::pwrite(fd, &bytes[at], 1, static_cast<off_t>(at)), 1);
  }
  ::close(fd);
  EXPECT_EQ(silent, 0u) << what << ": " << silent << " of " << bytes.size() << " flips read back wrong values";
  EXPECT_EQ(caught, bytes.size()) << what;  // the whole-image checksum sees every one
  EXPECT_TRUE(same(read())) << what;       // and the restored file reads again
}

TEST(Storage, EverySingleBitFlipInEveryKindOfFileIsDetected) {
  const std::string dir = temp_dir("bits");
  const RegionData region = sample_region(6);
  write_region(region_path(dir, 2), region, 42, 2);
  every_bit_flip_is_caught(
      region_path(dir, 2), [&] { return read_region(region_path(dir, 2), 42, 2); },
      [&](const RegionData& r) {
        return r.positions == region.positions && r.ids == region.ids && r.roles == region.roles &&
               r.triangles == region.triangles && r.halo == region.halo;
      },
      "region file");

  RegionCurve curve;
  curve.removed = {3, 4};
  curve.kept = {1, 2};
  curve.positions = {0.5, 1, 2, 3, 4, 5};
  curve.costs = {0.25, 0.75};
  curve.free_vertices = 4;
  curve.stats = {{"collapses", 2}};
  write_curve(result_path(dir, 2), curve, 42, 2);
  every_bit_flip_is_caught(
      result_path(dir, 2), [&] { return read_curve(result_path(dir, 2), 42, 2); },
      [&](const RegionCurve& c) {
        return c.removed == curve.removed && c.kept == curve.kept && c.positions == curve.positions &&
               c.costs == curve.costs && c.free_vertices == curve.free_vertices && c.stats == curve.stats;
      },
      "result file");

  MeshPiece piece;
  piece.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  piece.ids = {5, 9, 11};
  piece.frozen = {1, 0, 1};
  piece.triangles = {0, 1, 2};
  ::mkdir(stitched_dir(dir).c_str(), 0777);
  write_piece(stitched_path(dir, 3), piece, 42, 3);
  EXPECT_THROW(read_piece(stitched_path(dir, 3), 42, 4), StoreCorrupt) << "another region's piece";
  every_bit_flip_is_caught(
      stitched_path(dir, 3), [&] { return read_piece(stitched_path(dir, 3), 42, 3); },
      [&](const MeshPiece& p) {
        return p.positions == piece.positions && p.ids == piece.ids && p.frozen == piece.frozen &&
               p.triangles == piece.triangles;
      },
      "stitched file");

  Manifest m;
  m.meshsimp_version = "test";
  m.input = {"in.ply", 1234, 0xfeedfacecafebeefull};
  m.options.ratio = 0.2;
  m.state = "partitioned";
  m.region_count = 6;
  m.input_vertices = 1889;
  m.input_faces = 3851;
  m.bbox_diagonal = 0.2;
  m.mean_edge = 0.004;
  write_manifest(dir, m);
  every_bit_flip_is_caught(
      manifest_path(dir), [&] { return read_manifest(dir); },
      [&](const Manifest& b) {
        return b.format_version == m.format_version && b.input.path == m.input.path && b.input.size == m.input.size &&
               b.input.hash == m.input.hash && b.options == m.options && b.state == m.state &&
               b.region_count == m.region_count && b.input_vertices == m.input_vertices &&
               b.input_faces == m.input_faces && b.bbox_diagonal == m.bbox_diagonal && b.mean_edge == m.mean_edge;
      },
      "manifest");
}

// Version 3 and older had no checksum trailer: refused by version, not as damaged.
TEST(Storage, ManifestOfTheOldLayoutIsRefusedByVersion) {
  const std::string dir = temp_dir("v3");
  Manifest m;
  m.format_version = 3;
  m.state = "partitioned";
  write_manifest(dir, m);
  const std::string bytes = slurp(manifest_path(dir));
  spit(manifest_path(dir), bytes.substr(0, bytes.size() - 16));  // the HDF5 image alone: the old layout
  try {
    read_manifest(dir);
    FAIL() << "an old manifest was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("job directory has format version 3, this meshsimp reads version 6"),
              std::string::npos)
        << e.what();
  }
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
