// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/quadric.h"

#include <Eigen/Dense>

namespace meshsimp {

Vec3 quadric_minimizer(const Quadric& q, const Vec3& fallback) {
  Eigen::Matrix3d a;
  a << q.a00, q.a01, q.a02, q.a01, q.a11, q.a12, q.a02, q.a12, q.a22;
  const Eigen::Vector3d b(q.b0, q.b1, q.b2);
  const Eigen::Vector3d x0(fallback[0], fallback[1], fallback[2]);
  // A is symmetric positive semi-definite: its eigen-decomposition is its SVD.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  const Eigen::Vector3d s = eig.eigenvalues();
  const Eigen::Matrix3d v = eig.eigenvectors();
  const double largest = s.cwiseAbs().maxCoeff();
  if (!(largest > 0)) return fallback;
  const Eigen::Vector3d r = v.transpose() * (-b - a * x0);
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    if (std::abs(s[i]) > 1e-3 * largest) y[i] = r[i] / s[i];
  const Eigen::Vector3d x = x0 + v * y;
  return Vec3(x[0], x[1], x[2]);
}

}  // namespace meshsimp
