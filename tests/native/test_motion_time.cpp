// The controller's time of a cutting LIN (motion_time.hpp): the swing-twist split and the lower bound.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "millcell/core/conventions.hpp"
#include "millcell/core/rotation.hpp"
#include "millcell/motion/motion_time.hpp"

using namespace millcell;

namespace {
Eigen::Matrix3d about(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(rad_from_deg(deg), axis.normalized()).toRotationMatrix();
}
}  // namespace

TEST(MotionTime, SwivelAndRotationSplitAboutTheDirection) {
  const Eigen::Matrix3d R0 = about(Eigen::Vector3d(1, 2, 3), 40.0);
  // A turn about the frame's own x axis is all rotation about x; one about its y axis all swivel of x.
  OrientationChange c = orientation_change(R0, R0 * about(Eigen::Vector3d::UnitX(), 7.0), 0);
  EXPECT_NEAR(c.rotation, 7.0, 1e-9);
  EXPECT_NEAR(c.swivel, 0.0, 1e-9);
  c = orientation_change(R0, R0 * about(Eigen::Vector3d::UnitY(), 7.0), 0);
  EXPECT_NEAR(c.swivel, 7.0, 1e-9);
  EXPECT_NEAR(c.rotation, 0.0, 1e-9);
  // Both: cos(phi/2) = cos(swivel/2) cos(rotation/2) for the whole turn phi.
  const Eigen::Matrix3d R1 = R0 * about(Eigen::Vector3d::UnitY(), 5.0) * about(Eigen::Vector3d::UnitX(), 3.0);
  c = orientation_change(R0, R1, 0);
  EXPECT_NEAR(c.swivel, 5.0, 1e-9);
  EXPECT_NEAR(c.rotation, 3.0, 1e-9);
}

// The bound holds for every direction and every rotation about the tool axis added: it never exceeds
// max(swivel, rotation) / velocity of the frames' real turn.
TEST(MotionTime, BoundNeverExceedsTheControllersTime) {
  const Eigen::Vector3d z0 = Eigen::Vector3d(0.0680, -0.9834, -0.1683).normalized();
  const Eigen::Vector3d z1 = Eigen::Vector3d(0.0537, -0.9960, -0.0715).normalized();
  const double bound = orientation_seconds_bound(z0, z1, 150.0);
  EXPECT_GT(bound, 0.0);
  const Eigen::Matrix3d tilt = Eigen::Quaterniond::FromTwoVectors(z0, z1).toRotationMatrix();
  const Eigen::Matrix3d R0 = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z0).toRotationMatrix();
  for (double spin = -30.0; spin <= 30.0; spin += 2.5) {
    const Eigen::Matrix3d R1 = tilt * R0 * about(Eigen::Vector3d::UnitZ(), spin);
    for (int direction = 0; direction < 3; ++direction) {
      const OrientationChange c = orientation_change(R0, R1, direction);
      EXPECT_LE(bound, std::max(c.swivel, c.rotation) / 150.0 + 1e-12) << spin << " " << direction;
    }
  }
  // The feed leads a long motion, the turn a short one.
  EXPECT_DOUBLE_EQ(cutting_seconds(100.0, 4.0, z0, z1, 150.0), 25.0);
  EXPECT_DOUBLE_EQ(cutting_seconds(0.05, 4.0, z0, z1, 150.0), bound);
  EXPECT_EQ(cutting_seconds(0.0, 4.0, z0, z1, 150.0), 0.0);  // a turn at one point: no criterion
}

// The feed's time wins without the bound where a cheap overestimate of the bound is shorter: the result
// is the longer of the two bit for bit, on turns from 0 to 120 deg and times on both sides of the bound,
// nearly equal ones included.
TEST(MotionTime, CuttingSecondsIsTheLongerBitForBit) {
  std::srand(7);
  const auto uniform = [] { return std::rand() / (RAND_MAX + 1.0); };
  int feed_led = 0;
  int turn_led = 0;
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3d z0 = Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalized();
    const Eigen::Vector3d n = z0.cross(Eigen::Vector3d(uniform(), uniform(), uniform())).normalized();
    const double deg = i % 4 == 0 ? 120.0 * uniform() : std::pow(10.0, -9.0 + 9.0 * uniform());
    const Eigen::Vector3d z1 = about(n, deg) * z0;
    const double bound = orientation_seconds_bound(z0, z1, 150.0);
    const double path = std::pow(10.0, -5.9 + 6.0 * uniform());
    const double feed = i % 3 == 0 && bound > 0.0 ? path / (bound * (1.0 + (uniform() - 0.5) * 1e-6)) : 100.0;
    const double want = path >= 1e-6 ? std::max(path / feed, bound) : 0.0;
    ASSERT_EQ(cutting_seconds(path, feed, z0, z1, 150.0), want) << deg << " deg, " << path << " mm";
    (want == path / feed ? feed_led : turn_led) += 1;
  }
  EXPECT_GT(feed_led, 10000);
  EXPECT_GT(turn_led, 10000);
}

// The angle-sum bound is at least the angle between the two orientations, and so at least both angles of
// the split about every direction: A, B, C changes from 1e-9 deg to across the +-180 deg seam, of random
// poses, B near +-90 deg (gimbal lock) too.
TEST(MotionTime, TurnBoundIsAtLeastBothAngles) {
  std::srand(11);
  const auto uniform = [] { return std::rand() / (RAND_MAX + 1.0); };
  const auto angle = [&] { return 360.0 * uniform() - 180.0; };
  int across = 0;
  for (int i = 0; i < 100000; ++i) {
    std::array<double, 6> p0{0, 0, 0, angle(), i % 10 == 0 ? 90.0 - 1e-3 * uniform() : 0.5 * angle(), angle()};
    std::array<double, 6> p1 = p0;
    for (int k = 3; k < 6; ++k) {
      const double step = i % 3 == 0 ? 40.0 * (uniform() - 0.5) : std::pow(10.0, -9.0 + 9.0 * uniform());
      p1[static_cast<std::size_t>(k)] = std::remainder(p0[static_cast<std::size_t>(k)] + step, 360.0);
    }
    if (std::abs(p1[3] - p0[3]) > 180.0) ++across;
    const double bound = turn_bound_deg(p0, p1);
    const Eigen::Matrix3d R0 = pose_from_xyzabc_deg(p0).linear(), R1 = pose_from_xyzabc_deg(p1).linear();
    const double whole = deg_from_rad(Eigen::AngleAxisd(R0.transpose() * R1).angle());
    ASSERT_GE(bound, whole) << i;
    for (int direction = 0; direction < 3; ++direction) {
      const OrientationChange c = orientation_change(R0, R1, direction);
      ASSERT_GE(bound, std::max(c.swivel, c.rotation)) << i << " " << direction;
    }
  }
  EXPECT_GT(across, 100);
  // One angle alone: the bound is that angle's change (and the margin).
  EXPECT_NEAR(turn_bound_deg({0, 0, 0, 179.0, 10.0, 5.0}, {0, 0, 0, -179.0, 10.0, 5.0}), 2.0, 1e-8);
}
