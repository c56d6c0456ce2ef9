// Algorithm 2's step (rrs_step.hpp): Householder QR of J^T, forward substitution and the reflectors,
// and the damped least-squares fallback.
#include "millcell/motion/rrs_step.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace millcell {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

namespace detail {

namespace {

using JtMatrix = Eigen::Matrix<double, kNumJoints, 6>;

// Reflector H_k = I - beta v v^T that maps A(k:9, k) onto alpha e_k, applied to the columns right of k.
// k is a template argument so that the loops, of fixed length, unroll (the same operations, in the same
// order, as loops over a run-time k).
template <int k>
void reflect(JtMatrix& A, JtMatrix& V, Eigen::Matrix<double, 6, 1>& beta) {
  double sigma = 0.0;
  for (int i = k + 1; i < kNumJoints; ++i) sigma += A(i, k) * A(i, k);
  const double x0 = A(k, k);
  const double norm = std::sqrt(x0 * x0 + sigma);
  const double alpha = x0 > 0.0 ? -norm : norm;
  V.col(k).setZero();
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

// x <- H_k x.
template <int k>
void apply_reflector(const JtMatrix& V, double beta, JointVector& x) {
  double t = 0.0;
  for (int i = k; i < kNumJoints; ++i) t += V(i, k) * x[i];
  t *= beta;
  for (int i = k; i < kNumJoints; ++i) x[i] -= t * V(i, k);
}

}  // namespace

bool JtFactor::factor(const Jacobian& J) {
  JtMatrix A = J.transpose();
  reflect<0>(A, V, beta);
  reflect<1>(A, V, beta);
  reflect<2>(A, V, beta);
  reflect<3>(A, V, beta);
  reflect<4>(A, V, beta);
  reflect<5>(A, V, beta);
  U = A.topRows<6>().triangularView<Eigen::Upper>();
  const Eigen::Matrix<double, 6, 1> d = U.diagonal().cwiseAbs();
  return d.minCoeff() > 1e-12 * d.maxCoeff();
}

void JtFactor::solve(const Twist& r, JointVector& x) const {
  // U^T y = r, U^T lower triangular: forward substitution.
  x.setZero();
  for (int i = 0; i < 6; ++i) {
    double t = r[i];
    for (int j = 0; j < i; ++j) t -= U(j, i) * x[j];
    x[i] = t / U(i, i);
  }
  // x = Q [y; 0] = H_0 H_1 ... H_5 [y; 0].
  apply_reflector<5>(V, beta[5], x);
  apply_reflector<4>(V, beta[4], x);
  apply_reflector<3>(V, beta[3], x);
  apply_reflector<2>(V, beta[2], x);
  apply_reflector<1>(V, beta[1], x);
  apply_reflector<0>(V, beta[0], x);
}

}  // namespace detail

bool rrs_step_qr(const Jacobian& J, const Twist& dt, const JointVector& h, JointVector& dq) {
  detail::JtFactor f;
  if (!f.factor(J)) return false;
  JointVector x;
  f.solve(dt - J * h, x);
  dq = x + h;
  return true;
}

double rrs_step_dls(const Jacobian& J, const Twist& dt, const JointVector& h, double epsilon, double lambda_max,
                    JointVector& dq) {
  Matrix6d JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(JJt, Eigen::EigenvaluesOnly);
  const double s_min = std::sqrt(std::max(es.eigenvalues()[0], 0.0));
  const double ratio = s_min / epsilon;
  const double lambda2 = s_min < epsilon ? (1.0 - ratio * ratio) * lambda_max * lambda_max : 0.0;
  JJt.diagonal().array() += lambda2;
  const Twist r = dt - J * h;
  const Twist y = JJt.ldlt().solve(r);
  dq = J.transpose() * y + h;
  return s_min;
}

}  // namespace millcell
