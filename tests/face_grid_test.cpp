// SPDX-License-Identifier: Apache-2.0
// The no_self_intersections grid (local_simplify/face_grid.h): faces_near
// lists every face whose bounding box meets the query box (checked against
// a brute-force scan), each once and sorted; erased faces leave it.
#include "local_simplify/face_grid.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

using FH = TriMesh::FaceHandle;

void box_of(const TriMesh& mesh, FH f, Vec3& lo, Vec3& hi) {
  int k = 0;
  for (TriMesh::VertexHandle v : mesh.fv_range(f)) {
    const Vec3& x = mesh.point(v);
    if (k++ == 0) lo = hi = x;
    lo.minimize(x), hi.maximize(x);
  }
}

bool overlaps(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi) {
  for (int k = 0; k < 3; ++k)
    if (ahi[k] < blo[k] || bhi[k] < alo[k]) return false;
  return true;
}

TEST(FaceGrid, ListsEveryFaceWhoseBoxMeetsTheQuery) {
  TriMesh mesh = test::icosphere(3);
  FaceGrid grid;
  grid.build(mesh, mesh.n_faces());
  std::vector<std::uint32_t> near;
  for (FH q : mesh.faces()) {
    if (q.idx() % 7 != 0) continue;
    Vec3 lo, hi;
    box_of(mesh, q, lo, hi);
    grid.faces_near(lo, hi, near);
    EXPECT_TRUE(std::is_sorted(near.begin(), near.end()));
    EXPECT_EQ(std::adjacent_find(near.begin(), near.end()), near.end());
    for (FH f : mesh.faces()) {
      Vec3 flo, fhi;
      box_of(mesh, f, flo, fhi);
      if (!overlaps(lo, hi, flo, fhi)) continue;
      EXPECT_TRUE(std::binary_search(near.begin(), near.end(), static_cast<std::uint32_t>(f.idx())))
          << "face " << f.idx() << " near " << q.idx();
    }
  }
}

TEST(FaceGrid, ErasedFacesLeaveAndInsertedReturn) {
  TriMesh mesh = test::grid(8);
  FaceGrid grid;
  grid.build(mesh, mesh.n_faces());
  const FH f(10);
  Vec3 lo, hi;
  box_of(mesh, f, lo, hi);
  std::vector<std::uint32_t> near;
  grid.faces_near(lo, hi, near);
  EXPECT_TRUE(std::binary_search(near.begin(), near.end(), 10u));
  grid.erase(f);
  grid.faces_near(lo, hi, near);
  EXPECT_FALSE(std::binary_search(near.begin(), near.end(), 10u));
  EXPECT_FALSE(near.empty());  // its neighbours are still listed
  grid.insert(mesh, f);
  grid.faces_near(lo, hi, near);
  EXPECT_TRUE(std::binary_search(near.begin(), near.end(), 10u));
  EXPECT_FALSE(grid.stale(mesh.n_faces() / 2));
  EXPECT_TRUE(grid.stale(mesh.n_faces() / 2 - 1));
}

}  // namespace
}  // namespace meshsimp
