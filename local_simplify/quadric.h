// SPDX-License-Identifier: Apache-2.0
// Garland-Heckbert quadric: the sum of squared distances to a set of planes,
// Q(x) = x^T A x + 2 b^T x + c, stored as its 10 distinct coefficients.
#pragma once

#include "mesh/triangle_mesh.h"

namespace meshsimp {

struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;  // A (symmetric)
  double b0 = 0, b1 = 0, b2 = 0;                                // b
  double c = 0;

  // weight * (n . x + d)^2 for the plane through `point` with unit normal `n`.
  static Quadric plane(const Vec3& n, const Vec3& point, double weight) {
    const double d = -OpenMesh::dot(n, point);
    Quadric q;
    q.a00 = weight * n[0] * n[0];
    q.a01 = weight * n[0] * n[1];
    q.a02 = weight * n[0] * n[2];
    q.a11 = weight * n[1] * n[1];
    q.a12 = weight * n[1] * n[2];
    q.a22 = weight * n[2] * n[2];
    q.b0 = weight * n[0] * d;
    q.b1 = weight * n[1] * d;
    q.b2 = weight * n[2] * d;
    q.c = weight * d * d;
    return q;
  }

  Quadric& operator+=(const Quadric& o) {
    a00 += o.a00;
    a01 += o.a01;
    a02 += o.a02;
    a11 += o.a11;
    a12 += o.a12;
    a22 += o.a22;
    b0 += o.b0;
    b1 += o.b1;
    b2 += o.b2;
    c += o.c;
    return *this;
  }
  friend Quadric operator+(Quadric q, const Quadric& o) { return q += o; }

  double operator()(const Vec3& x) const {
    const double ax0 = a00 * x[0] + a01 * x[1] + a02 * x[2];
    const double ax1 = a01 * x[0] + a11 * x[1] + a12 * x[2];
    const double ax2 = a02 * x[0] + a12 * x[1] + a22 * x[2];
    const double value = x[0] * ax0 + x[1] * ax1 + x[2] * ax2 + 2 * (b0 * x[0] + b1 * x[1] + b2 * x[2]) + c;
    return value > 0 ? value : 0;  // rounding can make an exact zero slightly negative
  }
};

// The minimiser of q closest to `fallback` (Lindstrom 2000, thesis eq. 4.28):
// x = x0 + V S^+ U^T (-b - A x0), with singular values below 1e-3 of the largest
// treated as zero, so flat and crease neighbourhoods give a stable point on
// the minimising plane or line instead of a far-away one.
Vec3 quadric_minimizer(const Quadric& q, const Vec3& fallback);

}  // namespace meshsimp
