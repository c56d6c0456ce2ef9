// The arm's inverse condition number (motion/conditioning): the warm-started value against the SVD, the
// analytic gradient against finite differences.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "millcell/core/kinematics.hpp"
#include "millcell/io/workcell_file.hpp"
#include "millcell/motion/conditioning.hpp"
#include "millcell/motion/rrs_step.hpp"

using namespace millcell;

namespace {

const Workcell& cell() {
  static const Workcell wc = load_workcell(MILLCELL_SOURCE_DIR "/examples/workcells/idf_upv_kr15_2.toml");
  return wc;
}

}  // namespace

// The warm-started inverse condition number equals the SVD's (kinematics.hpp) along a smooth path.
TEST(ArmConditioning, MatchesSvdAlongAPath) {
  const Workcell& wc = cell();
  KinematicsData data;
  detail::ArmConditioning cond;
  cond.reseed = 1000000;
  JointVector q = wc.home();
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    q[kA2] = wc.home()[kA2] + 0.5 * std::sin(t);
    q[kA3] = wc.home()[kA3] + 0.7 * std::sin(1.3 * t);
    q[kA5] = wc.home()[kA5] - 1.0 * std::sin(0.7 * t);
    q[kA4] = 0.8 * std::sin(0.4 * t);
    tcp_jacobian(wc, data, q);
    const double w_svd = inverse_condition_number(arm_jacobian(data), wc.characteristic_length());
    const double w = cond(arm_jacobian(data), wc.characteristic_length());
    worst = std::max(worst, std::abs(w - w_svd) / w_svd);
  }
  EXPECT_LT(worst, 1e-9);
}

// The analytic gradient of the arm's inverse condition number equals central finite differences of the
// SVD's value (step 1e-6) at 200 seeded random postures within limits; it is zero for E2, E1, A1, spin.
TEST(ArmConditioning, AnalyticGradientMatchesFiniteDifferences) {
  const Workcell& wc = cell();
  std::mt19937 rng(11);
  KinematicsData data;
  const double L = wc.characteristic_length();
  auto w_at = [&](const JointVector& q) {
    tcp_jacobian(wc, data, q);
    return inverse_condition_number(arm_jacobian(data), L);
  };
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    JointVector q = wc.home();
    for (int j = kA1; j <= kA6; ++j) {
      q[j] = std::uniform_real_distribution<double>(wc.lower()[j] + 0.2, wc.upper()[j] - 0.2)(rng);
    }
    q[kTable] = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    if (w_at(q) < 0.02) continue;  // the gradient of a near-double singular value is ill-posed
    detail::ArmConditioning cond;
    tcp_jacobian(wc, data, q);
    (void)cond(arm_jacobian(data), L);
    const JointVector g = detail::arm_inv_cond_gradient(data, L, cond);
    JointVector fd = JointVector::Zero();
    for (int j = 0; j < kNumJoints; ++j) {
      JointVector qp = q;
      JointVector qm = q;
      const double h = j == kTrack ? 1e-3 : 1e-6;
      qp[j] += h;
      qm[j] -= h;
      fd[j] = (w_at(qp) - w_at(qm)) / (2.0 * h);
    }
    EXPECT_LT((g - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "trial " << trial << "\n"
                                                         << g.transpose() << "\n"
                                                         << fd.transpose();
    EXPECT_EQ(g[kTable], 0.0);
    EXPECT_EQ(g[kTrack], 0.0);
    EXPECT_EQ(g[kA1], 0.0);
    EXPECT_EQ(g[kSpin], 0.0);
    EXPECT_LT(std::abs(fd[kA1]) + std::abs(fd[kTable]) + std::abs(fd[kSpin]), 1e-8);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// gram(M) is Eigen's M^T M bit for bit (the kernel's warm start relies on it: the same B, the same
// rotations), and exactly symmetric, on random matrices of scales from 2^-30 to 2^30.
TEST(ArmConditioning, GramIsEigensProductBitForBit) {
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_int_distribution<int> e(-30, 30);
  for (int trial = 0; trial < 100000; ++trial) {
    Eigen::Matrix<double, 6, 6> M;
    for (int i = 0; i < 36; ++i) M.data()[i] = std::ldexp(n(rng), trial % 2 == 0 ? 0 : e(rng));
    const Eigen::Matrix<double, 6, 6> expected = M.transpose() * M;
    const Eigen::Matrix<double, 6, 6> g = detail::gram(M);
    ASSERT_EQ(std::memcmp(g.data(), expected.data(), sizeof(double) * 36), 0) << trial;
    ASSERT_EQ(g, g.transpose()) << trial;
  }
}
