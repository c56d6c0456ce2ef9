#include "millcell/core/rotation.hpp"

#include <cmath>

namespace millcell {
namespace {

// Maps an angle into (-pi, pi].
double wrap_pi(double angle) {
  double wrapped = remainder_2pi(angle);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped + 0.0;  // + 0.0 turns -0 into 0
}

}  // namespace

Eigen::Matrix3d rotation_from_abc(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d abc_from_rotation(const Eigen::Matrix3d& R, double lock_tol) {
  // C from the last row; then A from R * Rx(C)^T = Rz(A) Ry(B), whose y column is (-sin A, cos A, 0):
  // A stays consistent with C even where both are poorly determined near gimbal lock, so the
  // angles always reproduce R. At lock (cos B = 0) only A -+ C is defined and C = 0 by convention.
  const double cos_b = std::hypot(R(0, 0), R(1, 0));
  const double b = std::atan2(-R(2, 0), cos_b);
  const double c = cos_b < lock_tol ? 0.0 : std::atan2(R(2, 1), R(2, 2));
  const double sc = std::sin(c);
  const double cc = std::cos(c);
  const double a = std::atan2(R(0, 2) * sc - R(0, 1) * cc, R(1, 1) * cc - R(1, 2) * sc);
  return {wrap_pi(a), wrap_pi(b), wrap_pi(c)};
}

Pose pose_from_xyzabc_deg(const std::array<double, 6>& v) {
  Pose X = Pose::Identity();
  X.linear() = rotation_from_abc(rad_from_deg(v[3]), rad_from_deg(v[4]), rad_from_deg(v[5]));
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

std::array<double, 6> xyzabc_deg_from_pose(const Pose& X) {
  const Eigen::Vector3d abc = abc_from_rotation(X.linear());
  const Eigen::Vector3d p = X.translation();
  return {p.x(), p.y(), p.z(), deg_from_rad(abc[0]), deg_from_rad(abc[1]), deg_from_rad(abc[2])};
}

double turn_bound_deg(const std::array<double, 6>& xyzabc0, const std::array<double, 6>& xyzabc1) {
  // Rz(a1) Ry(b1) Rx(c1) is Rz(a0) Ry(b0) Rx(c0) turned three times, by |da|, |db| and |dc| (the angle
  // metric is invariant under multiplication from either side); the margin covers the matrices' rounding.
  double sum = 0.0;
  for (int i = 3; i < 6; ++i) {
    const double d = std::abs(xyzabc1[i] - xyzabc0[i]);
    sum += d <= 180.0 ? d : std::abs(std::remainder(d, 360.0));  // remainder is exact
  }
  return sum * (1.0 + 1e-9) + 1e-9;
}

}  // namespace millcell
