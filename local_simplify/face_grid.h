// SPDX-License-Identifier: Apache-2.0
// The current faces in a uniform grid, for SimplifyOptions::no_self_intersections:
// which faces may a moved face cross. A face is listed in every cell its
// bounding box touches; the engine rebuilds the grid with a larger cell when
// the face count halves (faces grow as they go).
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

class FaceGrid {
 public:
  // Over the mesh's live faces, `faces` of them; the cell is twice the mean
  // edge length of the mesh as it is now.
  void build(const TriMesh& mesh, std::size_t faces);
  void insert(const TriMesh& mesh, TriMesh::FaceHandle f);
  void erase(TriMesh::FaceHandle f);
  // The faces listed in the cells the box [lo, hi] touches, sorted, each once
  // (a superset of those whose boxes overlap it).
  void faces_near(const Vec3& lo, const Vec3& hi, std::vector<std::uint32_t>& out) const;
  // Whether the mesh, now with `faces` faces, has lost half of those it was built with.
  bool stale(std::size_t faces) const { return 2 * faces < built_faces_; }

 private:
  template <class Visit>
  void visit_cells(const Vec3& lo, const Vec3& hi, Visit visit) const;

  double cell_ = 0;
  std::size_t built_faces_ = 0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;  // cell key -> faces
  std::vector<std::vector<std::uint64_t>> cells_of_face_;
};

}  // namespace meshsimp
