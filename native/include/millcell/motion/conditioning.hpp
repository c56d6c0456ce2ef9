// The conditioning kernel: the 6R arm's inverse condition number (homogenised with the characteristic
// length L, kinematics.hpp), warm-started along a path, and its analytic gradient, for the tracker's
// conditioning criterion (tracker.hpp, METHOD.md section 3).
#pragma once

#include <Eigen/Core>

#include "millcell/core/kinematics.hpp"

namespace millcell::detail {

/// The inverse condition number sqrt(l_min / l_max) of M = J_h^T J_h for the homogenised arm Jacobian,
/// warm-started: with V the eigenvectors of the previous posture, B = V^T M V is nearly diagonal on a
/// smooth path, and cyclic Jacobi sweeps (quadratically convergent) diagonalise it, updating V. The
/// eigenvalues of B are those of M (V orthogonal), so the number is exact to the sweep tolerance; a full
/// symmetric eigen-decomposition seeds V at the first call, every `reseed` calls (against round-off drift
/// of V) and when the sweeps do not converge.
struct ArmConditioning {
  Eigen::Matrix<double, 6, 6> V = Eigen::Matrix<double, 6, 6>::Zero();
  long calls = 0;
  long reseed = 4096;
  int i_min = 0;  ///< after a call: column of V of the smallest eigenvalue l_min = s_min^2
  int i_max = 5;  ///< ... and of the largest
  double l_min = 0.0;
  double l_max = 0.0;
  double operator()(const ArmJacobian& J_arm, double L);
};

/// Gradient of the arm's inverse condition number w = s_min / s_max (homogenised with L) with respect to
/// q, at the posture of `data` (after tcp_jacobian) whose singular vectors `c` holds (after c(J_arm, L)):
/// ds/dq_k = u^T (dJ_h/dq_k) v for a simple singular value s with vectors u, v, and the geometric
/// Jacobian's derivatives dJ_j/dq_k = [z_k x Jv_j; z_k x z_j] (k <= j), [z_j x Jv_k; 0] (k > j).
/// Non-zero only for A2..A6: w is invariant to the table, the track, A1 and the spin.
JointVector arm_inv_cond_gradient(const KinematicsData& data, double L, const ArmConditioning& c);

/// M^T M, bit for bit what Eigen's `M.transpose() * M` gives (each entry's 6-term dot product summed as
/// Eigen's product sums it: over pairs of rows, p0 + (p1 + p2), then the pair's halves), each entry once
/// for both halves (the result is exactly symmetric).
Eigen::Matrix<double, 6, 6> gram(const Eigen::Matrix<double, 6, 6>& M);

/// The same number by a full eigen-decomposition (no warm start).
double arm_inv_cond_full(const ArmJacobian& J_arm, double L);

}  // namespace millcell::detail
