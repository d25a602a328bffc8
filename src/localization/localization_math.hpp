#pragma once
// Eigen at the boundary of the localization library's public types (private header: the public
// headers stay free of Eigen, so users need not have it).

#include <Eigen/Dense>

#include "fieldline/geometry/camera.hpp"

namespace fieldline::detail {

using Matrix3d = Eigen::Matrix3d;
using Vector3d = Eigen::Vector3d;

inline Matrix3d to_eigen(const Matrix3& m) {
  Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}

inline Matrix3 from_eigen(const Matrix3d& m) {
  Matrix3 out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[r][c] = m(r, c);
  return out;
}

/// The inverse of a symmetric positive semi-definite 3x3 matrix through its eigen-decomposition,
/// with eigenvalues floored so that an uninformative direction gets a huge (finite) value rather
/// than infinity or a negative variance from round-off.
inline Matrix3d inverse_covariance(const Matrix3d& m) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> solver(0.5 * (m + m.transpose()));
  const Vector3d values = solver.eigenvalues().cwiseMax(1e-12);
  return solver.eigenvectors() * values.cwiseInverse().asDiagonal() * solver.eigenvectors().transpose();
}

}  // namespace fieldline::detail
