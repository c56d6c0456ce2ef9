// The certificate of a LIN's midpoint (docs/TRACKING.md "The midpoint certificate"): where the
// interpolation check replays a LIN in two samples (s = 1/2 and the end), bounds from the tracked end
// posture prove that the closed-form arm at the midpoint passes every test the sample would run, so the
// arm need not be solved there. Every bound is on the safe side: where one does not hold, the sample is
// solved as before, so the check's results are the same either way.
#pragma once

#include <array>

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"
#include "millcell/motion/collision.hpp"

namespace millcell {

/// A LIN from q0 to the tracked end q1, at its midpoint sample.
struct MidpointCase {
  const JointVector& q0;
  const JointVector& q1;
  const KinematicsData& end;  ///< tcp_jacobian of q1 (the tracker's frames and Jacobian)
  double s_min;               ///< singular values of the end's homogenised arm Jacobian (the tracker's kernel)
  double s_max;
  const Pose& X_end;  ///< the spin-free TCP pose of q1 (physical_tcp_pose)
  const Pose& X_mid;  ///< the sample's TCP pose at s = 1/2
  double table;       ///< E2 and E1 at s = 1/2 (DH units)
  double track;
  const BranchGeometry& geometry;  ///< branch_geometry of q1 (its frames, X_end); q0 on its branch (the caller's check)
};

/// Proves a LIN's midpoint sample from its end (see the file comment). Keeps a reference to the workcell.
class MidpointCertificate {
 public:
  /// singular_threshold: the tracker's; max_joint_step: the check's flip step [rad].
  MidpointCertificate(const Workcell& wc, double singular_threshold, double max_joint_step);
  MidpointCertificate(const Workcell&& wc, double singular_threshold, double max_joint_step) = delete;

  /// Whether the workcell has the geometry the bounds assume (A1..A6 and the spin turning, the TCP on the
  /// spin axis); false: passes() never proves anything.
  bool enabled() const { return enabled_; }
  /// True: the closed form at the midpoint pose (E2, E1 as given, the spin of q0) reaches it on the
  /// branch of `c.geometry`, within the A1..A6 limits, within max_joint_step of q0 and of q1, above the
  /// singular threshold, and (with `collision`) CollisionChecker::clearance_bound of its frames is positive; and
  /// the end sample after it decides as it would after the solved one. False: not proven. `end_bound`
  /// (if given): set to collision->clearance_bound(c.end) where that was computed on the way, else NaN.
  bool passes(const MidpointCase& c, const CollisionChecker* collision, double* end_bound = nullptr) const;

 private:
  // The arm's joints' moves from q1 (a[k] for A1 + k), and how far they can turn each frame's axes and
  // move its origin (indices: frames, 0 .. kNumJoints).
  using ArmMoves = std::array<double, kNumArmJoints>;
  struct FrameMoves {
    std::array<double, kNumJoints + 1> turn{};
    std::array<double, kNumJoints + 1> move{};
  };
  FrameMoves frame_moves(const ArmMoves& a) const;
  static bool branch_holds(const FrameMoves& f, const BranchGeometry& g);
  CollisionChecker::FrameMotion frame_motion(const MidpointCase& c, const FrameMoves& f) const;

  const Workcell& wc_;
  double threshold_;
  double max_step_;
  bool enabled_ = false;
  Branch home_branch_{};  // the closed form's branch
  // reach_[j][g]: a bound on the distance from the origin of X_BF[j] to that of X_BF[g] (g > j >= kA1),
  // the sum of the link lengths |(a, d)| between them
  std::array<double, kNumJoints> length_{};  // length_[m]: |(a, d)| of link m (m >= kA1), a bound on its move
  std::array<std::array<double, kNumJoints + 1>, kNumJoints + 1> reach_{};
  std::array<double, kNumArmJoints> jacobian_rate_{};  // bounds on |dJ_h / dq_k|_F, A1 + k
  double jacobian_lipschitz_ = 0.0;                    // |b|_2 of those: |J_h(q) - J_h(q')|_F <= it |q - q'|_2
};

}  // namespace millcell
