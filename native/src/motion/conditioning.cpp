// The conditioning kernel (conditioning.hpp): the arm's inverse condition number, warm-started by
// Jacobi sweeps, in full, and its analytic gradient.
#include "millcell/motion/conditioning.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace millcell::detail {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

Matrix6d gram(const Matrix6d& M) {
#if defined(__SSE2__)
  Matrix6d G;
  for (int j = 0; j < 6; ++j) {
    const double* mj = M.col(j).data();
    const __m128d b0 = _mm_loadu_pd(mj);
    const __m128d b1 = _mm_loadu_pd(mj + 2);
    const __m128d b2 = _mm_loadu_pd(mj + 4);
    for (int i = 0; i <= j; ++i) {
      const double* mi = M.col(i).data();
      const __m128d p12 = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(mi + 2), b1), _mm_mul_pd(_mm_loadu_pd(mi + 4), b2));
      const __m128d p = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(mi), b0), p12);
      G(i, j) = G(j, i) = _mm_cvtsd_f64(_mm_add_sd(p, _mm_unpackhi_pd(p, p)));
    }
  }
  return G;
#else
  return M.transpose() * M;
#endif
}

double arm_inv_cond_full(const ArmJacobian& J_arm, double L) {
  ArmJacobian A = J_arm;
  A.topRows<3>() /= L;
  const Matrix6d M = A.transpose() * A;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(M, Eigen::EigenvaluesOnly);
  const double l_max = es.eigenvalues()[5];
  return l_max > 0.0 ? std::sqrt(std::max(es.eigenvalues()[0], 0.0) / l_max) : 0.0;
}

namespace {

// A rotation is skipped when the shift it would make in the eigenvalues, at most min(|b|, b^2 / gap)
// for b = B_pq and gap = |B_pp - B_qq| (the 2 x 2 bound), is below kTol times the smaller of the two;
// so every eigenvalue comes out within about kTol of it, relative. On a smooth path one sweep does.
constexpr double kTol = 1e-10;
constexpr int kMaxSweeps = 6;

struct Rotation {
  double c = 1.0;  ///< cos(theta)
  double s = 0.0;  ///< sin(theta)
};

// The rotation that zeroes B(p, q) = b_pq, d = B(q, q) - B(p, p) (Golub & Van Loan, Algorithm 8.5.1):
// t = tan(theta) from tau = d / (2 b). For a small coupling (|x| = |b / d| < 1e-3, the usual case on a
// smooth path) the series t = x (1 - x^2), c = 1 - t^2 / 2 + 3 t^4 / 8 avoid two square roots and
// divisions; c and s stay orthonormal to round-off either way, and B is transformed exactly (G^T B G,
// rotate), so an approximate t only leaves a negligible B(p, q).
inline Rotation jacobi_rotation(double b_pq, double d) {
  double t = 0.0;
  double c = 1.0;
  if (std::abs(d) > 1e3 * std::abs(b_pq)) {
    const double x = b_pq / d;
    t = x * (1.0 - x * x);
    const double t2 = t * t;
    c = 1.0 - t2 * (0.5 - 0.375 * t2);
  } else {
    const double tau = d / (2.0 * b_pq);
    t = (tau >= 0.0 ? 1.0 : -1.0) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
    c = 1.0 / std::sqrt(1.0 + t * t);
  }
  return {c, t * c};
}

// a <- c a - s b and b <- s a + c b, entry by entry, for two columns a, b of a 6 x 6 matrix: with SSE2
// two entries at a time, the same products and differences as the scalar loop (no reordering, no fused
// multiply-add), so the results are bit for bit the same.
inline void rotate_columns(double* a, double* b, double c, double s) {
#if defined(__SSE2__)
  const __m128d vc = _mm_set1_pd(c);
  const __m128d vs = _mm_set1_pd(s);
  for (int k = 0; k < 6; k += 2) {
    const __m128d x = _mm_loadu_pd(a + k);
    const __m128d y = _mm_loadu_pd(b + k);
    _mm_storeu_pd(a + k, _mm_sub_pd(_mm_mul_pd(vc, x), _mm_mul_pd(vs, y)));
    _mm_storeu_pd(b + k, _mm_add_pd(_mm_mul_pd(vs, x), _mm_mul_pd(vc, y)));
  }
#else
  for (int k = 0; k < 6; ++k) {
    const double x = a[k];
    const double y = b[k];
    a[k] = c * x - s * y;
    b[k] = s * x + c * y;
  }
#endif
}

// B <- G^T B G and V <- V G, G the rotation g in the (p, q) plane. B's columns p and q are rotated (rows
// p and q of them are then wrong), copied into its rows p and q (B stays symmetric), and the 2 x 2 block
// set in closed form. p and q are template arguments so that the loops unroll without a test.
template <int p, int q>
inline void rotate(Matrix6d& B, Matrix6d& V, Rotation g) {
  const double c = g.c;
  const double s = g.s;
  const double b_pq = B(p, q);
  const double b_pp = B(p, p);
  const double b_qq = B(q, q);
  rotate_columns(B.col(p).data(), B.col(q).data(), c, s);
  for (int k = 0; k < 6; ++k) {
    B(p, k) = B(k, p);
    B(q, k) = B(k, q);
  }
  const double cc = c * c;
  const double ss = s * s;
  const double cs2 = 2.0 * c * s;
  B(p, p) = cc * b_pp - cs2 * b_pq + ss * b_qq;
  B(q, q) = ss * b_pp + cs2 * b_pq + cc * b_qq;
  B(p, q) = B(q, p) = c * s * (b_pp - b_qq) + (cc - ss) * b_pq;
  rotate_columns(V.col(p).data(), V.col(q).data(), c, s);
}

// The pair (p, q) of a cyclic sweep: rotated if the rotation is needed (kTol); true if it was.
template <int p, int q>
inline bool sweep_pair(Matrix6d& B, Matrix6d& V) {
  const double b_pq = B(p, q);
  const double d = B(q, q) - B(p, p);
  // shift = min(|b|, b^2 / |d|) > m, without the division.
  const double m = kTol * std::min(std::abs(B(p, p)), std::abs(B(q, q)));
  if (!(std::abs(b_pq) > m) || !(b_pq * b_pq > m * std::abs(d))) return false;
  rotate<p, q>(B, V, jacobi_rotation(b_pq, d));
  return true;
}

// One cyclic Jacobi sweep over every pair (p, q) of B in row order, the rotations accumulated in V; true
// if any rotation was needed (kTol).
bool jacobi_sweep(Matrix6d& B, Matrix6d& V) {
  bool rotated = sweep_pair<0, 1>(B, V);
  rotated |= sweep_pair<0, 2>(B, V);
  rotated |= sweep_pair<0, 3>(B, V);
  rotated |= sweep_pair<0, 4>(B, V);
  rotated |= sweep_pair<0, 5>(B, V);
  rotated |= sweep_pair<1, 2>(B, V);
  rotated |= sweep_pair<1, 3>(B, V);
  rotated |= sweep_pair<1, 4>(B, V);
  rotated |= sweep_pair<1, 5>(B, V);
  rotated |= sweep_pair<2, 3>(B, V);
  rotated |= sweep_pair<2, 4>(B, V);
  rotated |= sweep_pair<2, 5>(B, V);
  rotated |= sweep_pair<3, 4>(B, V);
  rotated |= sweep_pair<3, 5>(B, V);
  rotated |= sweep_pair<4, 5>(B, V);
  return rotated;
}

double ratio(double lo, double hi) { return hi > 0.0 ? std::sqrt(std::max(lo, 0.0) / hi) : 0.0; }

}  // namespace

double ArmConditioning::operator()(const ArmJacobian& J_arm, double L) {
  ArmJacobian A = J_arm;
  A.topRows<3>() /= L;
  auto full = [&] {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(A.transpose() * A);
    V = es.eigenvectors();
    i_min = 0;
    i_max = 5;
    l_min = std::max(es.eigenvalues()[0], 0.0);
    l_max = es.eigenvalues()[5];
    return ratio(l_min, l_max);
  };
  if (calls++ % reseed == 0) return full();
  // Warm start: B = (A V)^T (A V) is nearly diagonal in the last call's eigenvectors V.
  Matrix6d B = gram(A * V);
  bool rotated = true;
  for (int sweep = 0; sweep < kMaxSweeps && rotated; ++sweep) rotated = jacobi_sweep(B, V);
  if (rotated) return full();
  const Eigen::Matrix<double, 6, 1> l = B.diagonal();
  l_min = std::max(l.minCoeff(&i_min), 0.0);
  l_max = l.maxCoeff(&i_max);
  return ratio(l_min, l_max);
}

JointVector arm_inv_cond_gradient(const KinematicsData& data, double L, const ArmConditioning& c) {
  JointVector g = JointVector::Zero();
  const double s_min = std::sqrt(c.l_min);
  const double s_max = std::sqrt(c.l_max);
  if (!(s_min > 0.0) || !(s_max > 0.0)) return g;
  ArmJacobian J_h = arm_jacobian(data);
  J_h.topRows<3>() /= L;
  const Eigen::Matrix<double, 6, 1> v_min = c.V.col(c.i_min);
  const Eigen::Matrix<double, 6, 1> v_max = c.V.col(c.i_max);
  const Twist u_min = J_h * v_min / s_min;
  const Twist u_max = J_h * v_max / s_max;
  for (int k = kA2; k <= kA6; ++k) {
    const Eigen::Vector3d z_k = data.X_BF[static_cast<std::size_t>(k)].linear().col(2);
    const Eigen::Vector3d Jv_k = data.J.col(k).head<3>();
    double ds_min = 0.0;
    double ds_max = 0.0;
    for (int a = 0; a < kNumArmJoints; ++a) {
      const int j = kFirstArmJoint + a;
      const Eigen::Vector3d z_j = data.X_BF[static_cast<std::size_t>(j)].linear().col(2);
      Twist dJ;
      if (k <= j) {
        dJ.head<3>() = z_k.cross(data.J.col(j).head<3>()) / L;
        dJ.tail<3>() = z_k.cross(z_j);
      } else {
        dJ.head<3>() = z_j.cross(Jv_k) / L;
        dJ.tail<3>().setZero();
      }
      ds_min += v_min[a] * u_min.dot(dJ);
      ds_max += v_max[a] * u_max.dot(dJ);
    }
    g[k] = (ds_min * s_max - s_min * ds_max) / (s_max * s_max);
  }
  return g;
}

}  // namespace millcell::detail
