// SPDX-License-Identifier: Apache-2.0
// The axis-aligned bounding box of points, and its diagonal: the scale that
// relative errors (`--max-error 0.1%`, `measure`'s percentages) and the
// degenerate-face threshold are taken against.
#pragma once

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct BoundingBox {
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  bool empty = true;

  void add(const Vec3& p) {
    if (empty) {
      lo = hi = p;
      empty = false;
    } else {
      lo.minimize(p);
      hi.maximize(p);
    }
  }
  double diagonal() const { return empty ? 0.0 : (hi - lo).norm(); }
};

// Of every vertex of `mesh`, isolated ones included.
BoundingBox bounding_box(const TriMesh& mesh);

// A face is degenerate when its area is at most this: 1e-12 of the squared
// bounding-box diagonal (scale-invariant; an exactly flat face always counts).
inline double degenerate_area_limit(double bbox_diagonal) { return 1e-12 * bbox_diagonal * bbox_diagonal; }

}  // namespace meshsimp
