// SPDX-License-Identifier: Apache-2.0
// partition/: streaming PLY reader and the partitioner's invariants: every
// face in exactly one region, frozen set = vertices shared by regions, halos
// present, region size bound, same partition whatever the PLY encoding.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "partition/partition.h"
#include "partition/ply_stream.h"
#include "storage/job_store.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

std::string temp_dir(const std::string& name) {
  const std::string dir = test::scratch_path("partition_" + name);
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions' '" + dir + "/results'").c_str());
  return dir;
}

using Tri = std::array<std::uint64_t, 3>;
Tri canonical(Tri t) {  // rotate so the smallest id is first (keeps orientation)
  const auto m = std::min_element(t.begin(), t.end()) - t.begin();
  std::rotate(t.begin(), t.begin() + m, t.end());
  return t;
}

struct Loaded {
  std::vector<RegionData> regions;
};
Loaded load_regions(const std::string& dir, std::size_t count) {
  Loaded l;
  for (std::size_t r = 0; r < count; ++r) l.regions.push_back(read_region(region_path(dir, r), 0, r));
  return l;
}

// Face list of a PLY file by streaming it.
struct Streamed {
  std::vector<Vec3> vertices;
  std::vector<Tri> faces;
};
Streamed stream(const std::string& path) {
  Streamed s;
  PlyStream ply(path);
  ply.read([&](std::uint64_t, const Vec3& p) { s.vertices.push_back(p); },
           [&](std::uint64_t, const std::uint32_t* c, std::size_t n) {
             for (std::size_t k = 1; k + 1 < n; ++k) s.faces.push_back({c[0], c[k], c[k + 1]});
           });
  return s;
}

void check_invariants(const std::string& input, const std::string& dir, const PartitionSummary& summary,
                      std::size_t region_faces) {
  const Streamed in = stream(input);
  const Loaded l = load_regions(dir, summary.regions);
  std::map<Tri, int> owner;  // canonical face -> region
  std::map<std::uint64_t, std::set<int>> used_by;
  for (std::size_t r = 0; r < l.regions.size(); ++r) {
    const RegionData& reg = l.regions[r];
    EXPECT_LE(reg.triangles.size() / 3, region_faces) << "region " << r;
    EXPECT_GT(reg.triangles.size(), 0u) << "region " << r;
    for (std::size_t i = 0; i < reg.ids.size(); ++i) {
      const Vec3 p(reg.positions[3 * i], reg.positions[3 * i + 1], reg.positions[3 * i + 2]);
      ASSERT_LT(reg.ids[i], in.vertices.size());
      EXPECT_EQ(p, in.vertices[reg.ids[i]]) << "global id keeps the position";
    }
    for (std::size_t f = 0; f < reg.triangles.size(); f += 3) {
      const Tri t =
          canonical({reg.ids[reg.triangles[f]], reg.ids[reg.triangles[f + 1]], reg.ids[reg.triangles[f + 2]]});
      EXPECT_TRUE(owner.emplace(t, static_cast<int>(r)).second) << "face in two regions";
      for (auto v : t) used_by[v].insert(static_cast<int>(r));
    }
  }
  // Every input face in exactly one region (exact duplicates, the same corner
  // set in either orientation, count once, as in read_mesh).
  auto sorted = [](Tri t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  std::set<Tri> input_faces, kept_faces;
  for (const Tri& t : in.faces)
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) input_faces.insert(sorted(t));
  for (const auto& [t, r] : owner) EXPECT_TRUE(kept_faces.insert(sorted(t)).second) << "duplicate face kept";
  EXPECT_EQ(kept_faces, input_faces);
  // Frozen set = shared vertices; halo faces are other regions' faces.
  std::size_t shared = 0;
  for (const auto& [v, rs] : used_by) shared += rs.size() > 1;
  EXPECT_EQ(summary.boundary_vertices, shared);
  for (std::size_t r = 0; r < l.regions.size(); ++r) {
    const RegionData& reg = l.regions[r];
    std::set<std::uint32_t> own_vertices(reg.triangles.begin(), reg.triangles.end());
    for (std::size_t i = 0; i < reg.ids.size(); ++i) {
      const bool own = own_vertices.count(static_cast<std::uint32_t>(i)) > 0;
      const bool is_shared = used_by[reg.ids[i]].size() > 1;
      const VertexRole expected = !own ? kHaloOnly : is_shared ? kBoundary : kInterior;
      EXPECT_EQ(reg.roles[i], expected) << "region " << r << " vertex " << reg.ids[i];
    }
    if (l.regions.size() > 1) {
      EXPECT_GT(reg.halo.size(), 0u) << "region " << r << " has no halo";
    }
    for (std::size_t f = 0; f < reg.halo.size(); f += 3) {
      const Tri t = canonical({reg.ids[reg.halo[f]], reg.ids[reg.halo[f + 1]], reg.ids[reg.halo[f + 2]]});
      ASSERT_TRUE(owner.count(t)) << "halo face is not an input face";
      EXPECT_NE(owner[t], static_cast<int>(r)) << "halo face is the region's own";
    }
  }
}

TEST(Partition, InvariantsOnStreamedPly) {
  const std::string dir = temp_dir("beethoven");
  PartitionOptions o;
  o.region_faces = 600;
  const std::string input = kData + "/beethoven.ply";
  const PartitionSummary s = partition_mesh(input, dir, o);
  EXPECT_TRUE(s.streamed);
  EXPECT_GE(s.regions, 8u);
  EXPECT_GT(s.boundary_vertices, 0u);
  EXPECT_GT(s.halo_faces, 0u);
  check_invariants(input, dir, s, o.region_faces);
}

TEST(Partition, BoundaryVerticesAreExactlyTheSharedOnesEvenWithoutHalo) {
  const std::string dir = temp_dir("nohalo");
  PartitionOptions o;
  o.region_faces = 300;
  o.halo_width = 0;
  const std::string input = kData + "/bun_zipper_res4.ply";
  const PartitionSummary s = partition_mesh(input, dir, o);
  EXPECT_EQ(s.halo_faces, 0u);
  const Loaded l = load_regions(dir, s.regions);
  std::map<std::uint64_t, std::set<std::size_t>> used_by;
  for (std::size_t r = 0; r < l.regions.size(); ++r)
    for (auto v : l.regions[r].triangles) used_by[l.regions[r].ids[v]].insert(r);
  for (std::size_t r = 0; r < l.regions.size(); ++r)
    for (std::size_t i = 0; i < l.regions[r].ids.size(); ++i)
      EXPECT_EQ(l.regions[r].roles[i] == kBoundary, used_by[l.regions[r].ids[i]].size() > 1);
}

TEST(Partition, OffGoesThroughReadMeshWithTheSameInvariants) {
  const std::string dir = temp_dir("fandisk");
  PartitionOptions o;
  o.region_faces = 1500;
  const PartitionSummary s = partition_mesh(kData + "/fandisk.off", dir, o);
  EXPECT_FALSE(s.streamed);
  EXPECT_GE(s.regions, 8u);
  const TriMesh mesh = read_mesh(kData + "/fandisk.off");
  EXPECT_EQ(s.input_faces, mesh.n_faces());
  EXPECT_EQ(s.input_vertices, mesh.n_vertices());
  const Loaded l = load_regions(dir, s.regions);
  std::size_t faces = 0;
  for (const auto& r : l.regions) {
    faces += r.triangles.size() / 3;
    EXPECT_LE(r.triangles.size() / 3, o.region_faces);
  }
  EXPECT_EQ(faces, mesh.n_faces());
}

// The same mesh as ASCII, binary little-endian, binary big-endian and gzip
// gives the same regions.
void write_ply(const std::string& path, const Streamed& m, const std::string& format) {
  std::string body;
  auto put = [&](const void* p, std::size_t n, bool big) {
    std::string b(static_cast<const char*>(p), n);
    if (big) std::reverse(b.begin(), b.end());
    body += b;
  };
  std::string header =
      "ply\nformat " + format + " 1.0\ncomment test\nelement vertex " + std::to_string(m.vertices.size()) +
      "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar extra\nelement face " +
      std::to_string(m.faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const bool big = format == "binary_big_endian";
  char line[256];
  for (const Vec3& p : m.vertices) {
    if (format == "ascii") {
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g 7\n", p[0], p[1], p[2]);
      body += line;
    } else {
      for (int k = 0; k < 3; ++k) put(&p[k], 8, big);
      const unsigned char extra = 7;
      put(&extra, 1, false);
    }
  }
  for (const Tri& t : m.faces) {
    if (format == "ascii") {
      std::snprintf(line, sizeof line, "3 %llu %llu %llu\n", (unsigned long long)t[0], (unsigned long long)t[1],
                    (unsigned long long)t[2]);
      body += line;
    } else {
      const unsigned char three = 3;
      put(&three, 1, false);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t v = static_cast<std::int32_t>(t[k]);
        put(&v, 4, big);
      }
    }
  }
  std::ofstream(path, std::ios::binary) << header << body;
}

TEST(Partition, SameRegionsForEveryPlyEncoding) {
  const Streamed m = stream(kData + "/beethoven.ply");
  const std::string dir = temp_dir("encodings");
  std::vector<std::vector<RegionData>> all;
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian", "gzip"}) {
    const std::string path = dir + "/in_" + format + (format == "gzip" ? ".ply.gz" : ".ply");
    if (format == "gzip") {
      write_ply(dir + "/plain.ply", m, "binary_big_endian");
      std::system(("gzip -c '" + dir + "/plain.ply' > '" + path + "'").c_str());
    } else {
      write_ply(path, m, format);
    }
    const std::string job = dir + "/job_" + format;
    std::system(("mkdir -p '" + job + "/regions'").c_str());
    PartitionOptions o;
    o.region_faces = 1000;
    const PartitionSummary s = partition_mesh(path, job, o);
    EXPECT_TRUE(s.streamed);
    all.push_back(load_regions(job, s.regions).regions);
  }
  for (std::size_t k = 1; k < all.size(); ++k) {
    ASSERT_EQ(all[k].size(), all[0].size());
    for (std::size_t r = 0; r < all[0].size(); ++r) {
      EXPECT_EQ(all[k][r].ids, all[0][r].ids);
      EXPECT_EQ(all[k][r].positions, all[0][r].positions);
      EXPECT_EQ(all[k][r].triangles, all[0][r].triangles);
      EXPECT_EQ(all[k][r].halo, all[0][r].halo);
    }
  }
}

TEST(Partition, OneRegionWhenItFits) {
  const std::string dir = temp_dir("one");
  PartitionOptions o;
  o.region_faces = 1000000;
  const PartitionSummary s = partition_mesh(kData + "/bun_zipper_res4.ply", dir, o);
  EXPECT_EQ(s.regions, 1u);
  EXPECT_EQ(s.boundary_vertices, 0u);
  const RegionData r = read_region(region_path(dir, 0), 0, 0);
  EXPECT_TRUE(r.halo.empty());
}

TEST(Partition, BadInputsThrowInputError) {
  const std::string dir = temp_dir("bad");
  PartitionOptions o;
  EXPECT_THROW(partition_mesh(kData + "/defects/missing.ply", dir, o), InputError);
  EXPECT_THROW(partition_mesh(kData + "/defects/nan_coordinate_binary.ply", dir, o), InputError);
  EXPECT_THROW(partition_mesh(kData + "/defects/negative_index.ply", dir, o), InputError);
  EXPECT_THROW(partition_mesh(kData + "/defects/truncated_binary.ply", dir, o), InputError);
  EXPECT_THROW(partition_mesh(kData + "/defects/zero_faces.ply", dir, o), InputError);
  o.region_faces = 0;
  EXPECT_THROW(partition_mesh(kData + "/beethoven.ply", dir, o), OptionError);
}

// An unwelded PLY (a triangle soup: every triangle with three vertices of
// its own) is welded out of core, exactly, as in core: out of core it stayed
// at its 2844 vertices, every collapse refused by the link condition, while
// the same soup as OBJ/OFF/STL (read with read_mesh) was welded. Vertices
// the faces do not reference are never welded into.
TEST(Partition, UnweldedPlyIsWeldedAsInCore) {
  const std::string dir = temp_dir("soup"), soup = dir + "/soup.ply", original = kData + "/bun_zipper_res4.ply";
  const Streamed m = stream(original);
  {
    std::ofstream out(soup, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << 1 + 3 * m.faces.size()
        << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.faces.size()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    const Vec3& unused = m.vertices[m.faces[0][0]];  // at a corner, before it: never welded into
    out.write(reinterpret_cast<const char*>(unused.data()), sizeof(Vec3));
    for (const Tri& t : m.faces)
      for (const std::uint64_t v : t) out.write(reinterpret_cast<const char*>(m.vertices[v].data()), sizeof(Vec3));
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const unsigned char three = 3;
      const std::int32_t corners[3] = {static_cast<std::int32_t>(1 + 3 * f), static_cast<std::int32_t>(2 + 3 * f),
                                       static_cast<std::int32_t>(3 + 3 * f)};
      out.write(reinterpret_cast<const char*>(&three), 1);
      out.write(reinterpret_cast<const char*>(corners), sizeof corners);
    }
  }
  PartitionOptions o;
  o.region_faces = 300;
  const std::string original_dir = temp_dir("soup_original");
  const PartitionSummary welded = partition_mesh(original, original_dir, o);
  const PartitionSummary s = partition_mesh(soup, dir, o);
  EXPECT_TRUE(s.streamed);
  EXPECT_EQ(welded.vertices_welded, 0u);
  EXPECT_EQ(s.vertices_welded, 3 * m.faces.size() - welded.input_vertices);
  EXPECT_EQ(s.input_vertices, welded.input_vertices);
  EXPECT_EQ(s.input_faces, welded.input_faces);
  EXPECT_EQ(s.regions, welded.regions);
  // The regions hold the welded surface: no vertex id twice in one region
  // at one position, and the unreferenced vertex 0 is in none.
  std::size_t own_faces = 0, vertices = 0, corners = 0;
  for (std::size_t r = 0; r < s.regions; ++r) {
    const RegionData region = read_region(region_path(dir, r), 0, r);
    own_faces += region.triangles.size() / 3;
    corners += region.triangles.size() + region.halo.size();
    vertices += region.ids.size();
    EXPECT_EQ(std::count(region.ids.begin(), region.ids.end(), 0u), 0) << "the unreferenced vertex took a face";
  }
  EXPECT_EQ(own_faces, welded.input_faces);
  EXPECT_LT(vertices, corners / 3);  // a soup's regions would hold one vertex per corner
  // The region vertex count equals the original's: the same surface.
  std::size_t original_vertices = 0;
  for (std::size_t r = 0; r < welded.regions; ++r)
    original_vertices += read_region(region_path(original_dir, r), 0, r).ids.size();
  EXPECT_EQ(vertices, original_vertices);
}

}  // namespace
}  // namespace meshsimp
