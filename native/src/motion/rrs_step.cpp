// Algorithm 2's step (rrs_step.hpp): Householder QR of J^T, forward substitution and the reflectors,
// and the damped least-squares fallback.
#include "millcell/motion/rrs_step.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace millcell {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

namespace detail {

namespace {

using JtMatrix = Eigen::Matrix<double, kNumJoints, 6>;
// The matrix being reduced, row-major: J's own layout (J^T copies as it is), and the columns right of k
// side by side in each row, so that their dot products and updates run row by row over them.
using ReducedMatrix = Eigen::Matrix<double, kNumJoints, 6, Eigen::RowMajor>;

// For the columns j = first .. 5 of a row a: t[j] += v a[j]. With SSE2 two columns at a time, the same
// product and sum per column as the scalar loop (no fused multiply-add): bit for bit the same.
template <int first>
inline void add_row_terms(const double* a, double v, double* t) {
  int j = first;
#if defined(__SSE2__)
  const __m128d vv = _mm_set1_pd(v);
  for (; j + 1 < 6; j += 2) _mm_storeu_pd(t + j, _mm_add_pd(_mm_loadu_pd(t + j), _mm_mul_pd(vv, _mm_loadu_pd(a + j))));
#endif
  for (; j < 6; ++j) t[j] += v * a[j];
}

// The same columns: a[j] -= t[j] v.
template <int first>
inline void subtract_row_terms(double* a, double v, const double* t) {
  int j = first;
#if defined(__SSE2__)
  const __m128d vv = _mm_set1_pd(v);
  for (; j + 1 < 6; j += 2) _mm_storeu_pd(a + j, _mm_sub_pd(_mm_loadu_pd(a + j), _mm_mul_pd(_mm_loadu_pd(t + j), vv)));
#endif
  for (; j < 6; ++j) a[j] -= t[j] * v;
}

// Reflector H_k = I - beta v v^T that maps A(k:9, k) onto alpha e_k, applied to the columns right of k.
// k is a template argument so that the loops, of fixed length, unroll (the same operations, in the same
// order, as loops over a run-time k). Each column j's dot product t_j = sum_i v_i A(i, j) adds its terms
// in the order of i, and A(:, j) -= t_j v changes no other column's, so all the dot products first and
// then all the updates, row by row, is the column-by-column computation bit for bit.
template <int k>
void reflect(ReducedMatrix& A, JtMatrix& V, Eigen::Matrix<double, 6, 1>& beta) {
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
  double t[6] = {};
  for (int i = k; i < kNumJoints; ++i) add_row_terms<k + 1>(A.row(i).data(), V(i, k), t);
  for (int j = k + 1; j < 6; ++j) t[j] *= beta[k];
  for (int i = k; i < kNumJoints; ++i) subtract_row_terms<k + 1>(A.row(i).data(), V(i, k), t);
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
  ReducedMatrix A = J.transpose();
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
