// Forward kinematics and Jacobians of the workcell chain. Free functions algo(model, data, q) on an
// immutable Workcell and a preallocated KinematicsData; no heap allocation per call.
// Frames, units, joint order and twist layout: conventions.hpp.
#pragma once

#include <array>

#include "millcell/core/workcell.hpp"

namespace millcell {

/// Scratch and results of the kinematics functions (one per thread).
struct KinematicsData {
  /// X_BF[i]: pose of DH frame i in B; X_BF[0] = identity (B), X_BF[8] = link 8 (tool holder),
  /// X_BF[9] = the TCP frame T.
  std::array<Pose, kNumJoints + 1> X_BF;
  /// Geometric Jacobian of the TCP in B (valid after tcp_jacobian).
  Jacobian J = Jacobian::Zero();
};

/// Fills data.X_BF for joint values q (DH units). Returns X_BT, the TCP pose in B.
const Pose& forward_kinematics(const Workcell& wc, KinematicsData& data, const JointVector& q);

/// Only the frames X_BF[1 .. last] of forward_kinematics (bit for bit), for last = kA1 (the frame of the
/// A1 axis: the table and track alone) or kA4 (through A3); any other value computes them all.
void forward_kinematics_to(const Workcell& wc, KinematicsData& data, const JointVector& q, int last);

/// The frames X_BF[first + 1 .. last] of posture q from X_BF[first] as `data` holds it (the frames up to
/// it of a posture with the same joints before `first`), for first = kA4 or kSpin with last the TCP
/// frame, or from kA1 to kA4: bit for bit what forward_kinematics of q computes. Returns X_BF[last].
const Pose& forward_kinematics_from(const Workcell& wc, KinematicsData& data, const JointVector& q, int first,
                                    int last = kNumJoints);

/// The TCP pose in B of the posture in `data` (after forward_kinematics) with the spin joint at 0: the
/// physical tool frame, bit for bit what forward_kinematics of that posture with q[kSpin] = 0 returns,
/// without running the chain again (the frames before the spin joint do not depend on it).
Pose spin_free_tcp_pose(const Workcell& wc, const KinematicsData& data);

/// Forward kinematics plus the 6 x 9 geometric Jacobian of the TCP in B (rows [v; w], reference point
/// the TCP): column j = [z x (p_T - o); z] for a revolute or virtual joint, [z; 0] for a prismatic one,
/// z and o the axis and origin of DH frame j (the frame before link j+1). Returns data.J.
const Jacobian& tcp_jacobian(const Workcell& wc, KinematicsData& data, const JointVector& q);

/// tcp_jacobian of the posture whose frames `data` holds (after forward_kinematics), without computing
/// them again. Returns data.J.
const Jacobian& jacobian_of_frames(const Workcell& wc, KinematicsData& data);

/// Jacobian of the 6R arm alone: columns A1..A6 of data.J (call tcp_jacobian first).
inline ArmJacobian arm_jacobian(const KinematicsData& data) {
  return data.J.template middleCols<kNumArmJoints>(kFirstArmJoint);
}

/// Inverse condition number sigma_min / sigma_max in [0, 1] of the 6R arm Jacobian homogenised with
/// the characteristic length L [mm]: the linear rows are divided by L, J_h = diag(I/L, I) J.
double inverse_condition_number(const ArmJacobian& J_arm, double L);

/// Whether inverse_condition_number(J_arm, L) >= threshold, without a singular value decomposition where
/// a bound decides it: with A = J_h^T J_h and F = |J_h|_F >= sigma_max, a Cholesky factorisation of
/// A - (threshold F)^2 I that succeeds shows sigma_min > threshold F >= threshold sigma_max (a 6 x 6
/// product and one Cholesky instead of a Jacobi SVD). Only where it fails (inverse condition numbers
/// below about sqrt(6) x threshold), or for a threshold below 1e-6, is the exact value computed. Same
/// answer as the comparison.
bool inverse_condition_at_least(const ArmJacobian& J_arm, double L, double threshold);

/// The same for the full 6 x 9 Jacobian; the prismatic track column is also multiplied by L so that
/// its joint rate is measured in units of L.
double inverse_condition_number(const Workcell& wc, const Jacobian& J);

/// The posture branch of the arm (METHOD.md section 1): which of the 6R arm's solutions it is. One
/// definition for the tracker and the calibration's arm IK.
struct Branch {
  int shoulder = 0;  ///< +1: wrist centre on the same side of the A1 axis as the A2 shoulder, -1 behind
  int elbow = 0;     ///< +1 / -1: side of the elbow relative to the shoulder-wrist line (about the A2 axis)
  int wrist = 0;     ///< +1 / -1: sign of the A5 bend, (z_A4 x z_A6) . z_A5 (= the sign of sin(A5 + theta_5)
                     ///< up to the DH twists' constant sign)
  int spindle = 0;   ///< +1: wrist centre on the spindle side of the TCP (above it along the tool axis)
  /// The arm's configuration alone (KUKA's status in geometric terms), the tool side ignored.
  bool same_arm(const Branch& o) const { return shoulder == o.shoulder && elbow == o.elbow && wrist == o.wrist; }
  bool operator==(const Branch& o) const { return same_arm(o) && spindle == o.spindle; }
  bool operator!=(const Branch& o) const { return !(*this == o); }
};

/// The vectors whose signs make the branch (branch_of): shoulder = sign(u_S . w_S), elbow =
/// sign((u_E x w_E) . z_E), wrist = sign((z4 x z6) . z5), spindle = sign(u_T . z_T). A bound on how far
/// they move bounds how far the values are from changing sign (MidpointCertificate).
struct BranchGeometry {
  Eigen::Vector3d u_S, w_S;       ///< the A2 shoulder's and the wrist centre's offsets from the A1 axis
  Eigen::Vector3d u_E, w_E, z_E;  ///< shoulder to elbow, shoulder to wrist centre, the A2 axis
  Eigen::Vector3d z4, z5, z6;     ///< the A4, A5, A6 axes
  Eigen::Vector3d u_T, z_T;       ///< TCP to wrist centre, the tool axis
  double shoulder() const { return u_S.dot(w_S); }
  double elbow() const { return u_E.cross(w_E).dot(z_E); }
  double wrist() const { return z4.cross(z6).dot(z5); }
  double spindle() const { return u_T.dot(z_T); }
};
/// BranchGeometry of the posture in `data` (after forward_kinematics) with X_BT as its TCP frame.
BranchGeometry branch_geometry(const KinematicsData& data, const Pose& X_BT);

/// The branch of the posture in `data` (after forward_kinematics).
Branch branch_of(const KinematicsData& data);
/// The same with X_BT as the TCP frame in place of data.X_BF[kNumJoints] (e.g. spin_free_tcp_pose).
Branch branch_of(const KinematicsData& data, const Pose& X_BT);
/// The branch whose signs `g` holds.
Branch branch_of(const BranchGeometry& g);

/// Distance from the A2 shoulder to the wrist centre over its largest value |a_A2| + |(a_A3, d_A4)|, for
/// the posture in `data`: 1 when the arm is stretched.
double stretch(const Workcell& wc, const KinematicsData& data);

}  // namespace millcell
