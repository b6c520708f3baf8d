// SPDX-License-Identifier: Apache-2.0
// local_simplify/fit_attributes: a colour with detail finer than the output
// (a vertex-level checkerboard on a plane, a coarse grid over it) is fitted
// to its mean over each vertex's area, and the measured error falls; a
// smooth field keeps its values; the fit stays within the original's range.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "distance/surface_index.h"
#include "distance/transfer_attributes.h"
#include "local_simplify/fit_attributes.h"
#include "mesh/attributes.h"

namespace meshsimp {
namespace {

TriMesh grid(int n, double size) {
  TriMesh mesh;
  std::vector<TriMesh::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Vec3(size * i / n, size * j / n, 0)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.add_face(v[a], v[a + 1], v[a + n + 2]);
      mesh.add_face(v[a], v[a + n + 2], v[a + n + 1]);
    }
  return mesh;
}

MeshAttributes red(const TriMesh& mesh, double (*field)(const Vec3&)) {
  MeshAttributes a;
  a.vertex.push_back({"red", "uchar", AttributeRole::red, {}});
  for (const auto v : mesh.vertices()) a.vertex[0].values.push_back(field(mesh.point(v)));
  return a;
}

// The closest-point values (the transfer's) of `coarse` on `fine`.
MeshAttributes closest_values(const SurfaceIndex& index, const MeshAttributes& fine, const TriMesh& coarse) {
  MeshAttributes out = fine;
  out.vertex[0].values.clear();
  for (const auto v : coarse.vertices()) {
    const SurfacePoint hit = index.closest(coarse.point(v));
    std::vector<double> values;
    interpolate_attributes(index, fine, hit.triangle, hit.point, &values);
    out.vertex[0].values.push_back(clamp_to_type("uchar", values[0]));
  }
  return out;
}

// Mean squared difference over the fine mesh's vertices: own value against
// the coarse mesh's interpolated value at the same point (one way of the
// measured colour error).
double error(const TriMesh& fine, const MeshAttributes& a, const TriMesh& coarse, const MeshAttributes& b) {
  const SurfaceIndex index(coarse);
  double sum = 0;
  for (const auto v : fine.vertices()) {
    const SurfacePoint hit = index.closest(fine.point(v));
    std::vector<double> values;
    interpolate_attributes(index, b, hit.triangle, hit.point, &values);
    const double d = a.vertex[0].values[v.idx()] - values[0];
    sum += d * d;
  }
  return sum / static_cast<double>(fine.n_vertices());
}

TEST(FitAttributes, DetailFinerThanTheOutputIsFittedToItsMean) {
  const TriMesh fine = grid(40, 1), coarse = grid(4, 1);
  const MeshAttributes a =
      red(fine, [](const Vec3& p) { return (std::lround(p[0] * 40) + std::lround(p[1] * 40)) % 2 ? 255.0 : 0.0; });
  const SurfaceIndex index(fine);
  const MeshAttributes closest = closest_values(index, a, coarse);
  MeshAttributes fitted = closest;
  fit_attributes(fine, a, index, coarse, &fitted);
  for (const double x : fitted.vertex[0].values) {
    EXPECT_GE(x, 90);  // the mean is 127.5; a corner vertex sees a quarter of a cell
    EXPECT_LE(x, 165);
  }
  const double e_closest = error(fine, a, coarse, closest), e_fitted = error(fine, a, coarse, fitted);
  EXPECT_LT(e_fitted, 0.6 * e_closest) << "closest " << e_closest << " fitted " << e_fitted;
}

TEST(FitAttributes, ASmoothFieldKeepsItsValuesAndTheRangeHolds) {
  const TriMesh fine = grid(40, 1), coarse = grid(4, 1);
  const MeshAttributes a = red(fine, [](const Vec3& p) { return 40 + 150 * p[0]; });  // linear: exact on the grid
  const SurfaceIndex index(fine);
  const MeshAttributes closest = closest_values(index, a, coarse);
  MeshAttributes fitted = closest;
  fit_attributes(fine, a, index, coarse, &fitted);
  for (std::size_t v = 0; v < coarse.n_vertices(); ++v)
    EXPECT_NEAR(fitted.vertex[0].values[v], closest.vertex[0].values[v], 1.0);
  // A step: a least-squares fit overshoots at it, the original's range bounds it.
  // A float scalar, which no type clamp bounds.
  MeshAttributes step = red(fine, [](const Vec3& p) { return p[0] < 0.51 ? 0.0 : 255.0; });
  step.vertex[0] = {"quality", "float", AttributeRole::scalar, step.vertex[0].values};
  MeshAttributes s = closest_values(index, step, coarse);
  fit_attributes(fine, step, index, coarse, &s);
  for (const double x : s.vertex[0].values) {
    EXPECT_GE(x, 0);
    EXPECT_LE(x, 255);
  }
}

// The grid cut along x = 0.5 into two charts (a texture seam): each column
// there has a copy in each chart; `position` names the grid point.
TriMesh cut_grid(int n, MeshAttributes* a) {
  TriMesh mesh;
  std::vector<int> index[2];
  a->position.clear();
  for (int chart = 0; chart < 2; ++chart) {
    index[chart].assign((n + 1) * (n + 1), -1);
    for (int j = 0; j <= n; ++j)
      for (int i = chart == 0 ? 0 : n / 2; i <= (chart == 0 ? n / 2 : n); ++i) {
        index[chart][j * (n + 1) + i] = mesh.add_vertex(Vec3(double(i) / n, double(j) / n, 0)).idx();
        a->position.push_back(static_cast<std::uint32_t>(j * (n + 1) + i));
      }
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::vector<int>& c = index[i < n / 2 ? 0 : 1];
      const int k = j * (n + 1) + i;
      const auto v = [&](int x) { return TriMesh::VertexHandle(c[x]); };
      mesh.add_face(v(k), v(k + 1), v(k + n + 2));
      mesh.add_face(v(k), v(k + n + 2), v(k + n + 1));
    }
  return mesh;
}

TEST(FitAttributes, ACutMeshIsFittedPerPositionOnTheJoinedSurface) {
  MeshAttributes a;
  const TriMesh fine = cut_grid(40, &a);
  MeshAttributes coarse_cut;
  const TriMesh coarse = cut_grid(4, &coarse_cut);
  a.vertex.push_back({"red", "uchar", AttributeRole::red, {}});
  for (const auto v : fine.vertices()) {
    const Vec3 p = fine.point(v);
    a.vertex[0].values.push_back((std::lround(p[0] * 40) + std::lround(p[1] * 40)) % 2 ? 255.0 : 0.0);
  }
  const SurfaceIndex index(fine);
  MeshAttributes closest = closest_values(index, a, coarse);
  closest.position = coarse_cut.position;
  MeshAttributes fitted = closest;
  fit_attributes(fine, a, index, coarse, &fitted);
  const double e_closest = error(fine, a, coarse, closest), e_fitted = error(fine, a, coarse, fitted);
  EXPECT_LT(e_fitted, 0.6 * e_closest) << "closest " << e_closest << " fitted " << e_fitted;
  // The copies of a seam position hold one value (the writers join them).
  std::map<std::uint32_t, double> value;
  for (std::size_t v = 0; v < coarse.n_vertices(); ++v) {
    const auto [it, added] = value.try_emplace(fitted.position[v], fitted.vertex[0].values[v]);
    if (!added) EXPECT_EQ(it->second, fitted.vertex[0].values[v]) << "position " << fitted.position[v];
  }
  EXPECT_LT(value.size(), coarse.n_vertices());  // the seam's copies were there
}

}  // namespace
}  // namespace meshsimp
