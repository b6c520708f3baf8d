// The sample points of a face at 1:4-subdivision level k (thesis 4.3): the
// (2^k+1)(2^k+2)/2 lattice points of barycentric step 1/2^k (eq. 4.6), each
// with the quadrature weight that makes
//   face term = area * sum_i weight_i * d^2(point_i)
// equal to the thesis's sum over the 4^k sub-triangles of
//   sub-area * mean of the squared distances at its three corners  (eq. 4.13).
// The weights of a level sum to 1.
#pragma once

#include <array>
#include <vector>

namespace meshsimp {

struct FaceLattice {
  int level = 0;
  std::vector<std::array<double, 3>> barycentric;  // weights of corners 0, 1, 2
  std::vector<double> weight;
  std::vector<int> corner;  // 0, 1, 2 for the face's own corners, -1 elsewhere
};

FaceLattice make_face_lattice(int level);

}  // namespace meshsimp
