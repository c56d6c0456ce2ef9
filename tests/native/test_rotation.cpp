// KUKA A, B, C <-> rotation matrices (KRL.md), gimbal lock included.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "millcell/core/rotation.hpp"

using millcell::abc_from_rotation;
using millcell::kPi;
using millcell::remainder_2pi;
using millcell::rotation_from_abc;

namespace {

// R = Rz(A) Ry(B) Rx(C): the KUKA convention, checked element by element on one hand-computed case.
TEST(Rotation, MatchesKukaZyxConvention) {
  const Eigen::Matrix3d R = rotation_from_abc(kPi / 2, 0.0, 0.0);
  EXPECT_NEAR(R(1, 0), 1.0, 1e-15);  // x goes to y under A = +90 deg
  const Eigen::Matrix3d Ry = rotation_from_abc(0.0, kPi / 2, 0.0);
  EXPECT_NEAR(Ry(0, 2), 1.0, 1e-15);  // z goes to x under B = +90 deg
  const Eigen::Matrix3d Rx = rotation_from_abc(0.0, 0.0, kPi / 2);
  EXPECT_NEAR(Rx(2, 1), 1.0, 1e-15);  // y goes to z under C = +90 deg
}

// Random angles away from gimbal lock come back exactly (angles in (-pi, pi], |B| < pi/2).
TEST(Rotation, RoundTripAwayFromGimbalLock) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int n = 0; n < 10000; ++n) {
    const Eigen::Vector3d abc(angle(rng), pitch(rng), angle(rng));
    const Eigen::Vector3d back = abc_from_rotation(rotation_from_abc(abc[0], abc[1], abc[2]));
    ASSERT_LT((back - abc).cwiseAbs().maxCoeff(), 1e-9) << abc.transpose();
  }
}

// At B = +-90 deg only A -+ C is defined: C comes back 0 and the rotation is reproduced.
TEST(Rotation, GimbalLockKeepsTheRotation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (const double b : {kPi / 2, -kPi / 2}) {
    for (int n = 0; n < 1000; ++n) {
      const Eigen::Matrix3d R = rotation_from_abc(angle(rng), b, angle(rng));
      const Eigen::Vector3d abc = abc_from_rotation(R);
      EXPECT_EQ(abc[2], 0.0);
      EXPECT_NEAR(abc[1], b, 1e-12);
      ASSERT_LT((rotation_from_abc(abc[0], abc[1], abc[2]) - R).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// Near (not at) gimbal lock the general branch still reproduces the rotation.
TEST(Rotation, NearGimbalLockReproducesTheRotation) {
  for (const double eps : {1e-6, 1e-9, 1e-11}) {
    const Eigen::Matrix3d R = rotation_from_abc(0.3, kPi / 2 - eps, -1.2);
    const Eigen::Vector3d abc = abc_from_rotation(R);
    EXPECT_LT((rotation_from_abc(abc[0], abc[1], abc[2]) - R).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Angles are emitted in (-pi, pi]: +180 deg stays +180, never -180.
TEST(Rotation, AnglesInHalfOpenRange) {
  const Eigen::Vector3d abc = abc_from_rotation(rotation_from_abc(kPi, 0.0, kPi));
  EXPECT_GT(abc[0], 0.0);
  EXPECT_GT(abc[2], 0.0);
  const auto v = millcell::xyzabc_deg_from_pose(millcell::pose_from_xyzabc_deg({1, 2, 3, 180, 0, 0}));
  EXPECT_NEAR(v[3], 180.0, 1e-12);
}

}  // namespace

// remainder_2pi is std::remainder(x, 2 pi) bit for bit: at and beside +-pi, +-2 pi, 0 and -0, and on
// random angles of a few turns.
TEST(Rotation, Remainder2PiIsStdRemainder) {
  std::vector<double> xs = {0.0, -0.0, 1e-300, kPi, -kPi, 2.0 * kPi, -2.0 * kPi, 3.0 * kPi, 1e9};
  for (const double x : {kPi, -kPi, 2.0 * kPi, -2.0 * kPi}) {
    xs.push_back(std::nextafter(x, 0.0));
    xs.push_back(std::nextafter(x, 2.0 * x));
  }
  std::srand(3);
  for (int i = 0; i < 100000; ++i) xs.push_back((std::rand() / (RAND_MAX + 1.0) - 0.5) * 8.0 * kPi);
  for (const double x : xs) {
    const double want = std::remainder(x, 2.0 * kPi);
    const double got = remainder_2pi(x);
    ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << x;
  }
}
