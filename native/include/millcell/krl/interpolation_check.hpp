// The controller's interpolation of a written motion (docs/TRACKING.md "The interpolation check").
// Between two written points of a LIN the controller does not know the tracker's postures: it moves the
// TCP on a straight line in the base (the table frame {B}, coupled to E2), turns the orientation about
// one axis (the rotation R0^T R1 scaled: slerp), and moves E1 and E2 linearly in axis space, all with the
// same normalised parameter s in [0, 1] (one time law). The arm's axes are what its inverse kinematics
// gives at each s for that TCP pose and those E1/E2.
//
// InterpolationCheck replays one LIN that way: at samples of s (finer than sample_length of TCP or track
// travel and sample_angle of orientation, table or arm-axis turn; at least s = 1/2 and s = 1), the
// closed-form arm (ClosedFormArmIk, arm_ik.hpp: the tracker's branch) must exist, lie within the A1..A6 limits,
// stay on the branch of the start posture without a jump (a flip: an arm axis changing by more than
// max_joint_step between neighbouring samples), stay above the tracker's singular threshold, end on the
// written end posture (the same turn of every axis), and its tool axis must stay within axis_tolerance
// of the tracker's path (the tool axis turning on the great circle from the start to the end axis, the
// way the tracker's sub-targets turn it; the tip is on the same straight line in both).
// With a collision checker (set_collision), every sample but the last (the written end, checked as a
// point) must also be free of collisions.
// PTP motions need no such check: the controller interpolates them linearly in axis space, which stays
// within the limits when both ends do (their sweep is collision-checked: CollisionChecker::check_ptp).
#pragma once

#include <limits>

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"
#include "millcell/krl/midpoint_certificate.hpp"
#include "millcell/motion/arm_ik.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/tracker.hpp"

namespace millcell {

struct InterpolationOptions {
  /// [rad] the controller's tool axis vs the tracker's path: a point of the tool 10 mm from the tip (a
  /// ball end mill's centre, a flat one's edge) moves by no more than the tracking tolerance, 1e-3 mm.
  double axis_tolerance = 1e-4;
  double sample_length = 5.0;   ///< [mm] of TCP or track travel between samples
  double sample_angle = 0.02;   ///< [rad] of orientation, table or arm-axis turn between samples
  int max_samples = 4096;       ///< per motion
  double max_joint_step = 0.2;  ///< [rad] an arm axis changing more between neighbouring samples: a flip
  /// Skips a sample's collision check where no collision is possible: the checker's last exactly checked
  /// posture (the LIN's start, checked as a point, or an earlier sample) is clear by more than any capsule
  /// point has moved since (CollisionChecker::clearance_bound). Same results; false: every sample.
  bool skip_clear_samples = true;
  /// Proves a two-sample LIN's midpoint from its tracked end where bounds allow, instead of solving the
  /// arm there (MidpointCertificate, docs/TRACKING.md "The midpoint certificate"). Same results; false:
  /// every sample solved.
  bool certify_midpoint = true;
};

enum class InterpolationFault { kNone, kUnreachable, kJointLimit, kFlip, kSingular, kOffPath, kCollision };

/// "ok", "unreachable", "joint limit", "flip", "singular", "off the tracker's path", "collision".
const char* to_string(InterpolationFault fault);

struct InterpolationResult {
  InterpolationFault fault = InterpolationFault::kNone;
  double s = 0.0;               ///< the first failing sample
  int joint = -1;               ///< kJointLimit / kFlip: the arm joint (kA1 .. kA6)
  int capsule = -1;             ///< kCollision: the deepest capsule (index into the collision model)
  double axis_deviation = 0.0;  ///< largest tool-axis deviation over the samples [rad]
  int samples = 0;              ///< samples evaluated
  /// The collision checker's clearance_bound() of the end posture's frames where a proven midpoint
  /// computed it (the checker's anchor has not moved since), else NaN: the end's own check can use it.
  double end_clearance_bound = std::numeric_limits<double>::quiet_NaN();
  bool ok() const { return fault == InterpolationFault::kNone; }
};

/// A LIN's end posture as the tracker left it (PathTracker::frames, PathTracker::conditioning): the end
/// sample's tests run on its frames and Jacobian instead of solving the arm again at the end pose, and
/// the singular values of its homogenised arm Jacobian (s_min, s_max, from the conditioning kernel's
/// eigenvalues) prove a sample regular without its own bound where Weyl's inequality allows:
/// s_i(J_sample) is within ||J_sample - J_end||_F of s_i(J_end) (docs/TRACKING.md "The interpolation check").
struct TrackedEnd {
  const KinematicsData* frames = nullptr;  ///< tcp_jacobian of q1 (frames and Jacobian)
  double s_min = 0.0;
  double s_max = 0.0;
};

/// Replays LIN motions as the controller interpolates them. Keeps a reference to the workcell.
class InterpolationCheck {
 public:
  InterpolationCheck(const Workcell& wc, const TrackerOptions& tracker, InterpolationOptions options = {});
  InterpolationCheck(const Workcell&& wc, const TrackerOptions& tracker, InterpolationOptions options = {}) = delete;

  /// The LIN from posture q0 to posture q1 (DH units, both tracked). Without the closed-form arm
  /// (ClosedFormArmIk::supported() false) nothing can be checked and the result is ok with 0 samples.
  /// end: q1 as the tracker left it, where the caller has it (nullptr: only q1 is known).
  InterpolationResult lin(const JointVector& q0, const JointVector& q1, const TrackedEnd* end = nullptr);
  /// The CIRC from q0 through the auxiliary posture's TCP to q1: the TCP on the circle through the three
  /// positions (the same parameter as the angle along it), orientation and E1/E2 as in lin().
  InterpolationResult circ(const JointVector& q0, const JointVector& q_aux, const JointVector& q1);

  const InterpolationOptions& options() const { return opt_; }
  /// Checks every sample against `checker` too (nullptr: no collision check; the caller's, which must
  /// outlive this).
  void set_collision(CollisionChecker* checker) { collision_ = checker; }
  /// Midpoint samples proven by MidpointCertificate instead of solved, since construction.
  long certified_midpoints() const { return certified_; }

 private:
  // The TCP position at s: the straight line (aux == nullptr) or the circle through aux.
  struct Path;
  // end: lin()'s, for the samples' tests (nullptr: a CIRC, or q1 alone).
  InterpolationResult replay(const JointVector& q0, const JointVector& q1, const Path& path, const TrackedEnd* end);
  Pose spin_free_frames(const JointVector& solved, const JointVector& q);
  InterpolationFault sample(const Pose& X, const JointVector& q_near, const Branch& branch, const TrackedEnd* end,
                            JointVector& q, int& joint);
  InterpolationFault end_sample(const Pose& X, const JointVector& q_near, const Branch& branch, const JointVector& q1,
                                const TrackedEnd& end, JointVector& q, int& joint);
  // at_end: J_arm is the end's own Jacobian (the end sample).
  InterpolationFault arm_tests(const JointVector& q, const JointVector& q_near, const ArmJacobian& J_arm,
                               const TrackedEnd* end, int& joint, bool at_end = false) const;
  // J_arm is provably above the singular threshold by the end's singular values (Weyl).
  bool regular_by_end(const ArmJacobian& J_arm, const TrackedEnd* end, bool at_end) const;
  // X0_, branch0_ and end_X_ of a motion from q0 to q1; q0's are the last motion's end's when it ended there.
  void ends(const JointVector& q0, const JointVector& q1, const KinematicsData* frames1);
  // The sample whose frames data_ holds collides (capsule: the deepest); checked only where it may.
  bool collides(int& capsule);
  // The midpoint sample X of a two-sample LIN to the tracked end passes, proven without solving it.
  // end_bound: as MidpointCertificate::passes.
  bool midpoint_proven(const Pose& X, const JointVector& near, const JointVector& q0, const JointVector& q1,
                       const TrackedEnd& end, double& end_bound) const;

  const Workcell& wc_;
  TrackerOptions tracker_;
  InterpolationOptions opt_;
  ClosedFormArmIk ik_;
  MidpointCertificate certificate_;
  long certified_ = 0;
  KinematicsData data_;
  CollisionChecker* collision_ = nullptr;
  double cos_clear_ = 2.0;      // a sample's tool-axis cosine c >= cos_clear_ is within axis_tolerance
  Pose X0_ = Pose::Identity();  // the motion's start and end TCP poses, the start's branch
  Branch branch0_{};
  bool has_end_ = false;  // the last motion's end: posture, TCP pose, branch
  JointVector end_q_ = JointVector::Zero();
  Pose end_X_ = Pose::Identity();
  Branch end_branch_{};
  BranchGeometry end_geometry_{};  // of the tracked end (lin() with its frames)
};

}  // namespace millcell
