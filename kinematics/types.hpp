// symdock — common numeric types. double only; fixed sizes where the plane fixes them.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace symdock {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using RowVecX = Eigen::RowVectorXd;
/// 2 x N planar Jacobian (rows: X, Y).
using PlanarJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic>;
/// 3 x N Jacobian (rows: X, Y, phi_1).
using PoseJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic>;
/// 2 x K matrix of planar points, one per column.
using Points2 = Eigen::Matrix<double, 2, Eigen::Dynamic>;

using RefVecConst = Eigen::Ref<const VecX>;
using RefVec = Eigen::Ref<VecX>;
using RefMat = Eigen::Ref<MatX>;

enum class Parity { Even, Odd };

inline const char* toString(Parity p) { return p == Parity::Even ? "even" : "odd"; }

/// Throws std::invalid_argument naming the argument, the expected and the actual size.
inline void checkSize(const char* what, Eigen::Index actual, Eigen::Index expected) {
  if (actual != expected) {
    throw std::invalid_argument(std::string(what) + ": expected size " + std::to_string(expected) +
                                ", got " + std::to_string(actual));
  }
}

/// Degrees per radian and radians per degree: the one conversion (file fields ending in _deg,
/// printed angles).
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// `angle` wrapped to (-pi, pi] (std::remainder is exact; -pi maps to +pi).
inline double wrapAngle(double angle) {
  double r = std::remainder(angle, 2.0 * std::numbers::pi);
  if (r <= -std::numbers::pi) r += 2.0 * std::numbers::pi;
  return r;
}

/// Perpendicular of a planar vector (rotation by +90 degrees).
inline Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }

inline Mat2 rotation(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat2 r;
  r << c, -s, s, c;
  return r;
}

}  // namespace symdock
