// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/face_grid.h"

#include <algorithm>
#include <cmath>

namespace meshsimp {

// Cells of about two edges: a face touches a few cells, a cell holds a few faces.
constexpr double kCellPerMeanEdge = 2;
// Cell coordinates in 21 bits each (three in a 64-bit key): a coordinate that
// wraps only lists more faces in a cell, never fewer.
constexpr int kKeyBits = 21;
constexpr std::uint64_t kKeyMask = (std::uint64_t(1) << kKeyBits) - 1;

void FaceGrid::build(const TriMesh& mesh, std::size_t faces) {
  double length = 0;
  std::size_t edges = 0;
  for (TriMesh::EdgeHandle e : mesh.edges())
    if (!mesh.status(e).deleted()) length += mesh.calc_edge_length(e), ++edges;
  cell_ = edges > 0 && length > 0 ? kCellPerMeanEdge * length / static_cast<double>(edges) : 1;
  cells_.clear();
  cells_of_face_.assign(mesh.n_faces(), {});
  for (TriMesh::FaceHandle f : mesh.faces())
    if (!mesh.status(f).deleted()) insert(mesh, f);
  built_faces_ = faces;
}

template <class Visit>
void FaceGrid::visit_cells(const Vec3& lo, const Vec3& hi, Visit visit) const {
  std::int64_t a[3], b[3];
  for (int k = 0; k < 3; ++k)
    a[k] = static_cast<std::int64_t>(std::floor(lo[k] / cell_)),
    b[k] = static_cast<std::int64_t>(std::floor(hi[k] / cell_));
  for (std::int64_t x = a[0]; x <= b[0]; ++x)
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t z = a[2]; z <= b[2]; ++z)
        visit((static_cast<std::uint64_t>(x) & kKeyMask) << (2 * kKeyBits) |
              (static_cast<std::uint64_t>(y) & kKeyMask) << kKeyBits | (static_cast<std::uint64_t>(z) & kKeyMask));
}

void FaceGrid::insert(const TriMesh& mesh, TriMesh::FaceHandle f) {
  Vec3 lo, hi;
  int k = 0;
  for (TriMesh::VertexHandle v : mesh.fv_range(f)) {
    const Vec3& x = mesh.point(v);
    if (k++ == 0) lo = hi = x;
    lo.minimize(x), hi.maximize(x);
  }
  auto& cells = cells_of_face_[f.idx()];
  cells.clear();
  visit_cells(lo, hi, [&](std::uint64_t key) {
    cells_[key].push_back(static_cast<std::uint32_t>(f.idx()));
    cells.push_back(key);
  });
}

void FaceGrid::erase(TriMesh::FaceHandle f) {
  for (std::uint64_t key : cells_of_face_[f.idx()]) {
    auto it = cells_.find(key);
    if (it == cells_.end()) continue;
    auto& list = it->second;
    const auto at = std::find(list.begin(), list.end(), static_cast<std::uint32_t>(f.idx()));
    if (at != list.end()) *at = list.back(), list.pop_back();
  }
  cells_of_face_[f.idx()].clear();
}

void FaceGrid::faces_near(const Vec3& lo, const Vec3& hi, std::vector<std::uint32_t>& out) const {
  out.clear();
  visit_cells(lo, hi, [&](std::uint64_t key) {
    const auto it = cells_.find(key);
    if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace meshsimp
