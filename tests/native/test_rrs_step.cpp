// Algorithm 2's step (motion/rrs_step): the QR step against the pseudo-inverse formula, the singularity
// fallback.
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

// Algorithm 2 (Householder QR of J^T, forward substitution) equals J^+ dt + (I - J^+ J) h to round-off,
// with J^+ from an SVD, on 2000 seeded random full-rank 6 x 9 Jacobians.
TEST(RrsStep, QrEqualsPseudoInverseFormula) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    Jacobian J;
    Twist dt;
    JointVector h;
    for (int i = 0; i < J.size(); ++i) J.data()[i] = n(rng);
    for (int i = 0; i < 6; ++i) dt[i] = n(rng);
    for (int i = 0; i < kNumJoints; ++i) h[i] = n(rng);
    const Eigen::JacobiSVD<Jacobian> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix<double, kNumJoints, 6> J_pinv =
        svd.matrixV().leftCols<6>() * svd.singularValues().cwiseInverse().asDiagonal() * svd.matrixU().transpose();
    const JointVector expected =
        J_pinv * dt + (Eigen::Matrix<double, kNumJoints, kNumJoints>::Identity() - J_pinv * J) * h;
    JointVector dq;
    ASSERT_TRUE(rrs_step_qr(J, dt, h, dq));
    const double cond = svd.singularValues()[0] / svd.singularValues()[5];
    worst = std::max(worst, (dq - expected).norm() / (expected.norm() * cond));
    // The step solves the task exactly and its range-space part is orthogonal to the null space.
    EXPECT_LT((J * dq - dt).norm(), 1e-12 * cond * (dt.norm() + J.norm() * h.norm()));
  }
  EXPECT_LT(worst, 1e-14);
}

// The factorisation is the textbook column-by-column Householder QR of J^T, bit for bit (written out
// here: each column's sigma, reflector, and its dot product with every later column, then that column's
// update), on 2000 random Jacobians: the row-wise, two-columns-at-a-time order changes no operation.
TEST(RrsStep, FactorIsTheColumnByColumnHouseholderBitForBit) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Jacobian J;
    for (int i = 0; i < J.size(); ++i) J.data()[i] = n(rng);
    detail::JtFactor f;
    ASSERT_TRUE(f.factor(J));
    Eigen::Matrix<double, kNumJoints, 6> A = J.transpose(), V = Eigen::Matrix<double, kNumJoints, 6>::Zero();
    Eigen::Matrix<double, 6, 1> beta;
    for (int k = 0; k < 6; ++k) {
      double sigma = 0.0;
      for (int i = k + 1; i < kNumJoints; ++i) sigma += A(i, k) * A(i, k);
      const double x0 = A(k, k);
      const double norm = std::sqrt(x0 * x0 + sigma);
      const double alpha = x0 > 0.0 ? -norm : norm;
      V(k, k) = x0 - alpha;
      for (int i = k + 1; i < kNumJoints; ++i) V(i, k) = A(i, k);
      const double vtv = V(k, k) * V(k, k) + sigma;
      beta[k] = vtv > 0.0 ? 2.0 / vtv : 0.0;
      A(k, k) = alpha;
      for (int i = k + 1; i < kNumJoints; ++i) A(i, k) = 0.0;
      for (int j = k + 1; j < 6; ++j) {
        double t = 0.0;
        for (int i = k; i < kNumJoints; ++i) t += V(i, k) * A(i, j);
        t *= beta[k];
        for (int i = k; i < kNumJoints; ++i) A(i, j) -= t * V(i, k);
      }
    }
    const Eigen::Matrix<double, 6, 6> U = A.topRows<6>().triangularView<Eigen::Upper>();
    ASSERT_EQ(std::memcmp(f.U.data(), U.data(), sizeof(double) * 36), 0) << trial;
    ASSERT_EQ(std::memcmp(f.V.data(), V.data(), sizeof(double) * kNumJoints * 6), 0) << trial;
    ASSERT_EQ(std::memcmp(f.beta.data(), beta.data(), sizeof(double) * 6), 0) << trial;
  }
}

// At an exact singularity (rank 5) the QR step refuses, while the damped fallback stays bounded:
// |dq - h| <= |dt - J h| / (2 lambda_max) (what plain QR does here: rates of ~1e14).
TEST(RrsStep, FallbackIsBoundedAtAnExactSingularity) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Jacobian J;
    for (int i = 0; i < J.size(); ++i) J.data()[i] = n(rng);
    J.row(5) = 0.3 * J.row(0) - 0.7 * J.row(2);  // rank 5
    Twist dt;
    for (int i = 0; i < 6; ++i) dt[i] = n(rng);
    const JointVector h = JointVector::Zero();
    JointVector dq;
    EXPECT_FALSE(rrs_step_qr(J, dt, h, dq));
    const double lambda_max = 0.05;
    const double s_min = rrs_step_dls(J, dt, h, 0.02, lambda_max, dq);
    EXPECT_LT(s_min, 1e-7);
    EXPECT_TRUE(dq.allFinite());
    EXPECT_LE(dq.norm(), dt.norm() / (2.0 * lambda_max) * (1.0 + 1e-9));
  }
}
