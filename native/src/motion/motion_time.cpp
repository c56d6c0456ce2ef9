// The controller's time of a cutting LIN (motion_time.hpp).
#include "millcell/motion/motion_time.hpp"

#include <algorithm>
#include <cmath>

#include "millcell/core/conventions.hpp"

namespace millcell {
namespace {
constexpr double kMinTipMove = 1e-6;  // [mm]: the cycle time's LIN that does not move the TCP
}  // namespace

OrientationChange orientation_change(const Eigen::Matrix3d& R0, const Eigen::Matrix3d& R1, int direction) {
  const Eigen::Matrix3d R = R0.transpose() * R1;
  const Eigen::Vector3d d = Eigen::Vector3d::Unit(direction);
  const Eigen::Quaterniond q(R);
  OrientationChange c;
  // The swing (axis normal to d) takes d to R d; the twist about d is what is left.
  c.swivel = deg_from_rad(std::atan2(d.cross(R * d).norm(), d.dot(R * d)));
  c.rotation = deg_from_rad(2.0 * std::atan2(std::abs(q.vec().dot(d)), std::abs(q.w())));
  return c;
}

double orientation_seconds_bound(const Eigen::Vector3d& z0, const Eigen::Vector3d& z1, double ori_deg_s) {
  const double phi = std::atan2(z0.cross(z1).norm(), z0.dot(z1));  // [rad]
  const double larger = 2.0 * std::acos(std::sqrt(std::max(0.0, std::cos(0.5 * phi))));
  return deg_from_rad(larger) / ori_deg_s;
}

double cutting_seconds(double path_mm, double feed_mm_s, const Eigen::Vector3d& z0, const Eigen::Vector3d& z1,
                       double ori_deg_s) {
  if (!(path_mm >= kMinTipMove)) return 0.0;  // the tip at rest: no feed to keep, no speed criterion
  const double feed_s = path_mm / feed_mm_s;
  // The bound is at most phi / ori_deg_s (2 acos(sqrt(cos(phi / 2))) <= phi), and phi <= tan(phi) =
  // |z0 x z1| / (z0 . z1) below 90 deg: where that, with margins for the bound's rounding (near 0 its
  // acos may add 5e-8 rad), is shorter than the feed's time, the feed's time is the longer one.
  const double dot = z0.dot(z1);
  if (dot > 0.0 && ori_deg_s > 0.0) {
    const double phi_max = z0.cross(z1).norm() / dot * (1.0 + 1e-9) + 1e-7;
    if (deg_from_rad(phi_max) / ori_deg_s * (1.0 + 1e-9) < feed_s) return feed_s;
  }
  return std::max(feed_s, orientation_seconds_bound(z0, z1, ori_deg_s));
}

}  // namespace millcell
