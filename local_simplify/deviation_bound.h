// SPDX-License-Identifier: Apache-2.0
// A guaranteed two-sided deviation bound for the collapse loop
// (SimplifyOptions::max_deviation): a change of the simplified surface S is
// allowed only when, afterwards, every point of S is provably within E of the
// original O and every point of O provably within E of S.
//
// The proof is a certificate per triangle, from two facts:
//  * the distance to one triangle is a convex function, so a triangle whose
//    three corners are within E of one triangle T lies within E of T;
//  * the distance to a surface is 1-Lipschitz, so a triangle lies within
//    (largest corner distance) + 2/3 x (longest edge) of it (every point of a
//    triangle is within 2/3 of its longest edge of some corner).
// A triangle that neither proves is split 1:4 and each part is tried, down to
// a fixed depth; a corner farther than E ends the search (a point is out).
//
//   forward  (S -> O) each face a change creates, against the whole original
//            (Embree closest points, SurfaceIndex);
//   reverse  (O -> S) each original triangle whose certificate used a face
//            the change replaces, against the new faces and the faces around
//            them (a local set: conservative, it never sees far faces).
//
// Conservative: a change the certificates cannot prove is refused even when
// the true distance is within E; a run then stops early, never late. Exact
// in double precision up to rounding, which the caller's margin covers.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

class SurfaceIndex;

class DeviationBound {
 public:
  using Triangle = std::array<Vec3, 3>;
  using Face = std::pair<std::uint32_t, Triangle>;  // face index of S, its corners

  // S starts as O: face i of S is triangle i of `original` (the input mesh's
  // faces in index order). `original` must outlive this object.
  DeviationBound(const SurfaceIndex& original, double bound);

  // Whether replacing the faces `removed` (changed or deleted) by `added`
  // keeps S within the bound both ways; `near` are unchanged current faces
  // around them. Remembers the new reverse certificates for commit().
  bool allows(const std::vector<std::uint32_t>& removed, const std::vector<Face>& added,
              const std::vector<Face>& near);
  // The change the last allows() accepted was made.
  void commit();

 private:
  const SurfaceIndex& original_;
  double bound_;
  // Per original triangle: the faces of S its certificate uses.
  std::vector<std::vector<std::uint32_t>> certified_by_;
  // Per face of S: original triangles whose certificate may use it (stale
  // entries are skipped: the triangle's own list decides).
  std::vector<std::vector<std::uint32_t>> certifies_;
  std::vector<std::uint32_t> pending_removed_;
  std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>> pending_;
};

}  // namespace meshsimp
