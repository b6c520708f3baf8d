// SPDX-License-Identifier: Apache-2.0
// The sample points of a face at 1:4-subdivision level k (thesis 4.3): the
// (2^k+1)(2^k+2)/2 lattice points of barycentric step 1/2^k (eq. 4.6), each
// with the quadrature weight that makes
//   face term = area * sum_i weight_i * d^2(point_i)
// equal to the thesis's sum over the 4^k sub-triangles of
//   sub-area * mean of the squared distances at its three corners  (eq. 4.13).
// The weights of a level sum to 1.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct FaceLattice {
  int level = 0;
  std::vector<std::array<double, 3>> barycentric;  // weights of corners 0, 1, 2
  std::vector<double> weight;
  std::vector<int> corner;     // 0, 1, 2 for the face's own corners, -1 elsewhere
  std::vector<bool> midpoint;  // the edge midpoints: the level-1 samples
};

FaceLattice make_face_lattice(int level);

class SurfaceIndex;

// The face term of triangle x (area * lattice quadrature of d^2 to `original`),
// given the squared distances d2 of its corners. Lattice points inside are
// queried with the bound |point - corner| + distance(corner) as radius hint.
//
// If `facing` is given, it receives the quadrature weight of the inner samples
// whose closest original triangle faces the same way as x (agree) or the
// other way (disagree): a face mostly facing against the surface it lies on
// is folded over, even if every collapse turned it only a little. The edge
// midpoints also vote on their own: a face straddling a thin fold has its
// finer samples split about evenly between the two sides while its
// midpoints, as at level 1, mostly disagree (beethoven at 10% with amqe at
// level 2: 0.50 agree / 0.44 disagree, midpoints 0.25 / 0.50).
struct Facing {
  double agree = 0, disagree = 0;
  double midpoints_agree = 0, midpoints_disagree = 0;
  bool folded() const { return disagree > agree || midpoints_disagree > midpoints_agree; }
};

// A lattice sample inside a segment (a mesh edge, or a spoke of a
// post-kernel from the new position to a corner) whose distance is already
// known: its squared distance to the original and the closest triangle.
struct EdgeSample {
  double d2;
  std::uint32_t triangle;
};

// The known samples inside one side of a face, as seen from the side's first
// corner: at(s) is the sample s steps (of 1/n) from it, 0 < s < n.
struct SideSamples {
  const EdgeSample* first = nullptr;  // nullptr: the side's samples are queried
  bool reversed = false;              // stored from the side's other end
  const EdgeSample& at(int s, int n) const { return reversed ? first[n - 1 - s] : first[s - 1]; }
};

// The n - 1 inner lattice samples of segment a -> b (a mesh edge, or a spoke
// to a new position), each query bounded by the ends' distances (squared:
// a_d2, b_d2) and the previous sample's closest point.
void sample_segment(const SurfaceIndex& original, const Vec3& a, double a_d2, const Vec3& b, double b_d2, int n,
                    EdgeSample* out);

// `sides`, if given: side k (corner k -> k + 1) takes its inner samples from
// (*sides)[k] where that is set, instead of querying them.
double face_error(const FaceLattice& lattice, const std::array<Vec3, 3>& x, const std::array<double, 3>& d2,
                  const SurfaceIndex& original, Facing* facing = nullptr,
                  const std::array<SideSamples, 3>* sides = nullptr);

// AMQE of a whole mesh against the original surface (thesis eq. 4.1):
// sum of face terms D, total area A, and D / A, at the given subdivision level.
struct ForwardError {
  double integral2 = 0, area = 0, amqe = 0;
};
ForwardError forward_error(const TriMesh& mesh, const SurfaceIndex& original, int level);

}  // namespace meshsimp
