// SPDX-License-Identifier: Apache-2.0
// mesh/io/ply_decoder: the one PLY decoder of the in-core reader and the
// streaming partitioner. A scan written as triangle strips reads to the same
// mesh as its triangle list, in core and streamed (issue 12); the body is
// decoded the same through either reader (issue 13).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "partition/partition.h"
#include "partition/ply_stream.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

using Tri = std::array<std::uint32_t, 3>;

Tri canonical(Tri t) {  // rotated so the smallest index is first: keeps the orientation
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

// Greedy strips over `faces`: each strip follows the directed edge the strip's
// winding needs (triangle k of a strip is (s[k], s[k+1], s[k+2]), every odd
// one reversed); -1 starts the next strip; every third strip opens with its
// first index twice more (two degenerate triangles that keep the parity),
// as strippers do to turn.
std::vector<std::int32_t> stripify(const std::vector<Tri>& faces) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> by_edge;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) by_edge[{faces[f][k], faces[f][(k + 1) % 3]}] = f;
  std::vector<bool> used(faces.size(), false);
  std::vector<std::int32_t> out;
  std::size_t strips = 0;
  for (std::size_t start = 0; start < faces.size(); ++start) {
    if (used[start]) continue;
    if (!out.empty()) out.push_back(-1);
    used[start] = true;
    const Tri& t = faces[start];
    std::vector<std::uint32_t> s = {t[0], t[1], t[2]};
    for (;;) {
      const std::uint32_t p = s[s.size() - 2], q = s.back();
      const bool odd = (s.size() - 2) % 2 == 1;  // index of the next triangle
      const auto it = by_edge.find(odd ? std::make_pair(q, p) : std::make_pair(p, q));
      if (it == by_edge.end() || used[it->second]) break;
      const Tri& n = faces[it->second];
      std::uint32_t x = 0;
      for (int k = 0; k < 3; ++k)
        if (n[k] != p && n[k] != q) x = n[k];
      used[it->second] = true;
      s.push_back(x);
    }
    if (strips++ % 3 == 2) s.insert(s.begin(), 2, s.front());
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

template <class T>
void put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

// The scan's vertices and either its triangle list or its strips, binary.
void write_twin(const std::string& path, const std::vector<Vec3>& points, const std::vector<Tri>& faces,
                const std::vector<std::int32_t>* strips) {
  std::string body;
  for (const Vec3& p : points)
    for (int c = 0; c < 3; ++c) put(&body, static_cast<float>(p[c]));
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(points.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (strips) {
    header += "element tristrips 1\nproperty list int int vertex_indices\nend_header\n";
    put(&body, static_cast<std::int32_t>(strips->size()));
    for (std::int32_t i : *strips) put(&body, i);
  } else {
    header += "element face " + std::to_string(faces.size()) +
              "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Tri& t : faces) {
      put(&body, static_cast<unsigned char>(3));
      for (std::uint32_t i : t) put(&body, static_cast<std::int32_t>(i));
    }
  }
  std::ofstream(path, std::ios::binary) << header << body;
}

std::vector<Tri> sorted_soup(const TriangleSoup& soup) {
  std::vector<Tri> out;
  for (const auto& t : soup.triangles)
    out.push_back(canonical({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                             static_cast<std::uint32_t>(t[2])}));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Tri> streamed_triangles(const std::string& path, std::size_t* vertices) {
  PlyStream ply(path);
  std::vector<Tri> out;
  *vertices = 0;
  ply.read([&](std::uint64_t, const Vec3&) { ++*vertices; },
           [&](std::uint64_t, const std::uint32_t* c, std::size_t n) {
             for (std::size_t k = 1; k + 1 < n; ++k) out.push_back(canonical({c[0], c[k], c[k + 1]}));
           });
  std::sort(out.begin(), out.end());
  return out;
}

TEST(PlyTristrips, ScanAsStripsReadsLikeItsTriangleList) {
  const TriangleSoup scan = read_triangle_soup(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply");
  std::vector<Tri> faces;
  for (const auto& t : scan.triangles)
    faces.push_back({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                     static_cast<std::uint32_t>(t[2])});
  const std::vector<std::int32_t> strips = stripify(faces);
  // Real strips: fewer indices than three per face, with restarts and turns.
  const std::size_t restarts = std::count(strips.begin(), strips.end(), -1);
  ASSERT_GT(restarts, 10u);
  ASSERT_LT(strips.size(), faces.size() * 3 - restarts);
  // The strips' triangles in strip order, by hand: the triangle-list twin.
  // (Linking a non-manifold scan depends on the face order, so the exact
  // mesh is compared with the list in this order; the file's order gives
  // the same soup.)
  std::vector<Tri> in_strip_order;
  for (std::size_t b = 0; b < strips.size();) {
    std::size_t e = b;
    while (e < strips.size() && strips[e] >= 0) ++e;
    for (std::size_t k = b + 2; k < e; ++k) {
      const std::uint32_t s0 = strips[k - 2], s1 = strips[k - 1], s2 = strips[k];
      if (s0 == s1 || s1 == s2 || s0 == s2) continue;
      in_strip_order.push_back((k - b) % 2 == 0 ? Tri{s0, s1, s2} : Tri{s1, s0, s2});
    }
    b = e + 1;
  }
  ASSERT_EQ(in_strip_order.size(), faces.size());
  const std::string list_path = test::scratch_path("twin_list.ply"), strip_path = test::scratch_path("twin_strips.ply"),
                    file_order_path = test::scratch_path("twin_file_order.ply");
  write_twin(list_path, scan.points, in_strip_order, nullptr);
  write_twin(file_order_path, scan.points, faces, nullptr);
  write_twin(strip_path, scan.points, faces, &strips);

  // In core: the same soup, and the same mesh.
  const TriangleSoup from_list = read_triangle_soup(list_path), from_strips = read_triangle_soup(strip_path);
  EXPECT_EQ(from_strips.points, from_list.points);
  EXPECT_EQ(sorted_soup(from_strips), sorted_soup(from_list));
  EXPECT_EQ(from_strips.triangles, from_list.triangles);
  EXPECT_EQ(sorted_soup(from_strips), sorted_soup(read_triangle_soup(file_order_path)));
  const TriMesh list_mesh = read_mesh(list_path), strip_mesh = read_mesh(strip_path);
  ASSERT_EQ(strip_mesh.n_vertices(), list_mesh.n_vertices());
  ASSERT_EQ(strip_mesh.n_faces(), list_mesh.n_faces());
  for (auto v : list_mesh.vertices()) EXPECT_EQ(strip_mesh.point(v), list_mesh.point(v));
  for (auto f : list_mesh.faces()) {
    std::vector<int> a, b;
    for (auto v : list_mesh.fv_range(f)) a.push_back(v.idx());
    for (auto v : strip_mesh.fv_range(OpenMesh::FaceHandle(f.idx()))) b.push_back(v.idx());
    EXPECT_EQ(a, b) << "face " << f.idx();
  }

  // Streamed: the same triangles, and the partitioner sees the same mesh.
  std::size_t nv_list = 0, nv_strips = 0;
  EXPECT_EQ(streamed_triangles(strip_path, &nv_strips), streamed_triangles(list_path, &nv_list));
  EXPECT_EQ(nv_strips, nv_list);
  PartitionOptions options;
  options.region_faces = 200;
  const std::string dir = test::scratch_path("twin_job");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions' '" + dir + "/results'").c_str());
  const PartitionSummary a = partition_mesh(list_path, dir, options);
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions' '" + dir + "/results'").c_str());
  const PartitionSummary b = partition_mesh(strip_path, dir, options);
  EXPECT_TRUE(b.streamed);
  EXPECT_EQ(b.input_faces, a.input_faces);
  EXPECT_EQ(b.input_vertices, a.input_vertices);
  EXPECT_EQ(b.regions, a.regions);
  EXPECT_EQ(b.degenerate_faces_dropped, 0u);  // the strips' turns are not faces
  std::system(("rm -rf '" + dir + "'").c_str());
  std::remove(list_path.c_str());
  std::remove(strip_path.c_str());
  std::remove(file_order_path.c_str());
}

// Odd and even strip triangles wind alike; -1 restarts; repeated indices
// give no face (hand-checked on a unit square and a lone triangle).
TEST(PlyTristrips, AlternatingWindingRestartsAndTurns) {
  const std::string path = test::scratch_path("square_strip.ply");
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 7\nproperty double x\nproperty double y\n"
                         "property double z\nelement tristrips 1\nproperty list uchar int vertex_indices\n"
                         "end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n5 5 0\n6 5 0\n5 6 0\n"
                         "11 0 1 2 3 3 -1 4 5 6 6 6\n";
  const TriangleSoup soup = read_triangle_soup(path);
  ASSERT_EQ(soup.triangles.size(), 3u);
  // (0, 1, 2) and (2, 1, 3): both counter-clockwise seen from +z; (4, 5, 6) after the restart.
  EXPECT_EQ(soup.triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(soup.triangles[1], (std::array<int, 3>{2, 1, 3}));
  EXPECT_EQ(soup.triangles[2], (std::array<int, 3>{4, 5, 6}));
  std::size_t nv = 0;
  EXPECT_EQ(streamed_triangles(path, &nv).size(), 3u);
  std::remove(path.c_str());
}

// An ASCII file whose last value ends the file (no final newline) reads in
// both readers; the streaming reader used to glue the header into the token
// (issue 13 item 5).
TEST(PlyDecoder, LastTokenEndsTheFile) {
  const std::string path = test::scratch_path("no_newline.ply");
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                         "0 0 0\n1 0 0\n0 1 0\n3 0 1 2";
  EXPECT_EQ(read_mesh(path).n_faces(), 1u);
  std::size_t nv = 0;
  EXPECT_EQ(streamed_triangles(path, &nv).size(), 1u);
  EXPECT_EQ(nv, 3u);
  std::remove(path.c_str());
}

// Old Mac line ends (CR only) in the header and an ASCII body.
TEST(PlyDecoder, CarriageReturnLineEnds) {
  const std::string path = test::scratch_path("cr.ply");
  std::ofstream(path) << "ply\rformat ascii 1.0\relement vertex 3\rproperty float x\rproperty float y\r"
                         "property float z\relement face 1\rproperty list uchar int vertex_indices\rend_header\r"
                         "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r";
  EXPECT_EQ(read_mesh(path).n_faces(), 1u);
  std::size_t nv = 0;
  EXPECT_EQ(streamed_triangles(path, &nv).size(), 1u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace meshsimp
