// SPDX-License-Identifier: Apache-2.0
// mesh/openmesh_log: add_face_quietly builds the mesh OpenMesh's add_face
// builds, refuses the same faces, and never writes to OpenMesh's global log
// (issue 13 item 3: parallel region meshes logging "complex edge" crashed
// the region stage; issue 12: the log drowned --quiet runs).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <thread>
#include <vector>

#include "mesh/openmesh_log.h"
#include "mesh/soup_mesh.h"

namespace meshsimp {
namespace {

using VH = OpenMesh::VertexHandle;

// Every face's corners and every halfedge's successor: two meshes with equal
// signatures have the same connectivity, face for face.
std::vector<int> connectivity(const TriMesh& m) {
  std::vector<int> out;
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) out.push_back(v.idx());
  out.push_back(-1);
  for (auto h : m.halfedges()) out.push_back(m.next_halfedge_handle(h).idx());
  return out;
}

TEST(AddFaceQuietly, SameMeshAndSameRefusalsAsOpenMesh) {
  route_openmesh_log();
  std::mt19937 random(13);
  std::size_t refused = 0, relinked = 0, faces = 0;
  std::string openmesh_said;
  for (int soup = 0; soup < 400; ++soup) {
    TriMesh quiet, loud;
    const int nv = 5 + soup % 4;
    for (int i = 0; i < nv; ++i) quiet.add_vertex(Vec3(i, i * i, 0)), loud.add_vertex(Vec3(i, i * i, 0));
    std::uniform_int_distribution<int> corner(0, nv - 1);
    for (int f = 0; f < 14; ++f) {
      int a = corner(random), b = corner(random), c = corner(random);
      if (a == b || b == c || a == c) continue;
      // The relinking case, by OpenMesh's condition (counted for coverage).
      const VH v[3] = {VH(a), VH(b), VH(c)};
      for (int i = 0; i < 3; ++i) {
        const auto in = loud.find_halfedge(v[i], v[(i + 1) % 3]), out = loud.find_halfedge(v[(i + 1) % 3], v[(i + 2) % 3]);
        if (in.is_valid() && out.is_valid() && loud.is_boundary(in) && loud.is_boundary(out) &&
            loud.next_halfedge_handle(in) != out)
          ++relinked;
      }
      const bool quiet_ok = add_face_quietly(quiet, VH(a), VH(b), VH(c)).is_valid();
      bool loud_ok = false;
      {
        std::lock_guard<std::mutex> lock(openmesh_log_mutex());
        CaptureOpenMeshLog capture;
        loud_ok = loud.add_face(VH(a), VH(b), VH(c)).is_valid();
        openmesh_said += capture.text();
      }
      ASSERT_EQ(quiet_ok, loud_ok) << "soup " << soup << " face " << f;
      ++faces;
      if (!quiet_ok) ++refused;
    }
    ASSERT_EQ(connectivity(quiet), connectivity(loud)) << "soup " << soup;
  }
  // The sample covers every path: OpenMesh refused faces for all three reasons.
  EXPECT_GT(faces, 3000u);
  EXPECT_GT(refused, 500u);
  EXPECT_GT(relinked, 50u);
  EXPECT_NE(openmesh_said.find("complex edge"), std::string::npos);
  EXPECT_NE(openmesh_said.find("complex vertex"), std::string::npos);
  EXPECT_NE(openmesh_said.find("patch re-linking failed"), std::string::npos);
}

// Three faces on one edge and two fans on one vertex: the faces OpenMesh
// refuses, built in eight threads at once, print nothing and build the same
// split mesh in every thread.
TEST(BuildSoupMesh, NonManifoldSoupInParallelThreadsPrintsNothing) {
  const std::vector<double> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1,  // fin around edge 0-1
                                         2, 1, 0, 2, -1, 0};                               // second fan on 1
  const std::vector<std::uint32_t> triangles = {0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 5, 6, 5, 1, 6, 0, 2, 4};
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  std::vector<std::size_t> split(8), vertices(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 200; ++round) {
        const SoupMesh soup = build_soup_mesh(positions, triangles);
        split[t] = soup.split_faces;
        vertices[t] = soup.mesh.n_vertices();
      }
    });
  for (auto& t : threads) t.join();
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  for (int t = 0; t < 8; ++t) {
    EXPECT_GT(split[t], 0u);
    EXPECT_EQ(split[t], split[0]);
    EXPECT_EQ(vertices[t], vertices[0]);
  }
}

}  // namespace
}  // namespace meshsimp
