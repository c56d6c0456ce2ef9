// Path tracking with redundancy resolution: the paper's Algorithm 1 (per target, warm-started from the
// previous solution) with Algorithm 2 (Householder QR of J^T) as the step, METHOD.md sections 3-4.
// Frames, units, joint order: conventions.hpp.
//
// The metric. The Jacobian mixes mm and rad, so every step is computed on the homogenised system
//   J_h = S_t J S_q^-1,  S_t = diag(I/L, I),  S_q = diag(w_E2, w_E1/L, w_A1 .. w_A6, w_spin),
// L the workcell's characteristic length [mm] and w_j the dimensionless joint weights. The step is the
// minimum-norm solution in the joint metric |dq|^2 = sum_j (S_q dq)_j^2 (a track move of L mm costs as much
// as 1 rad of a revolute joint of weight 1); the task scaling S_t does not change an exact step, it makes
// the condition numbers and the damping of the singularity fallback dimensionless (position error in
// units of L). The arm's inverse condition number is that of diag(I/L, I) J_arm (kinematics.hpp).
//
// The task. A target fixes the tip position and the tool axis; the rotation about the tool axis is free.
// The task twist is dt = [p_d - p ; theta (z x z_d)/|z x z_d|] (theta the angle between the axes): the
// paper's [Q vect(Q^T Q_d); dp] for the desired frame Q_d = the current frame turned by the smallest
// rotation that aligns its axis, so the 6 x 9 Jacobian (with the virtual spin column) and the 9 x 6 QR of
// Algorithm 2 are used unchanged, and the spin takes whatever rotation about the axis the arm makes.
//
// The criteria (eq. 13, secondary task h in the null space, applied once per target at its first
// iteration, then pure Newton corrections until the tolerances are met, so the loop terminates):
//   h_lim  = -H_lim (q - q_ref)  (for an endless table: q - q_ref taken modulo one turn, in (-pi, pi],
//            so that one-way laps are not pulled back turn by turn; for the table and the track, H_lim
//            per posture_step of path, so that their drift does not depend on the point spacing)
//            + limit barrier: within `limit_zone` of a limit, a push away from it
//            growing quadratically to limit_gain * zone at the limit ("nearing one raises the avoidance");
//   h_cond = switched on while the arm's inverse condition number w < cond_threshold:
//            kPosture:  -H_cond kappa (q - q_c), kappa = (w_th - w) / w_th, q_c the last posture with
//                       w >= w_th, recorded when w crossed the threshold: the arm is drawn back toward the
//                       last well-conditioned posture (away from the ill-conditioning it is entering;
//                       the track and table move so that the target is still met);
//            kGradient: +H_cond cond_gain grad w(q) (steepest ascent of w; the analytic gradient from the
//                       singular vectors and the Jacobian's derivatives, arm_inv_cond_gradient).
// Speed: one Householder QR per target; the corrections reuse it (chord steps) while they shrink the
// error tenfold. The first step of a target also asks for the residual the previous target's first step
// left (its second-order error, nearly the same on a smooth path), so most targets meet the tolerances
// after one step; every result is still checked against the tolerances by forward kinematics.
// Joint limits are hard: a joint that a step would carry past a limit is frozen (its column removed) for
// the rest of that target; if the target cannot then be met, the result is kJointLimit naming the joint.
// Branches: a solution on another branch than the start posture's (Branch) is refused; such a target,
// or one that did not converge, is tried once more in eight times smaller moves before it is reported.
// Axis speeds (not in the paper; docs/TRACKING.md "Axis speeds"): a target with a known time T from the
// last one (Target::seconds, the path length over the programmed feed) keeps each joint within the window
// |q_j - q_j,start| <= speed_fraction v_max,j T (v_max the workcell's velocity limits): a Newton iterate
// that leaves the window holds the joint furthest beyond it (by ratio) at the window's edge and freezes it
// for the rest of the target, as a joint limit is, so the other joints (track, table, spin: the
// redundancy) take over its share of the motion; at most three are held (six stay free for the task).
// If the target cannot be met so, it is solved once more without the windows (the controller then slows
// the TCP there: the post's speed check says where and to what).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"
#include "millcell/motion/conditioning.hpp"
#include "millcell/motion/rrs_step.hpp"

namespace millcell {

/// A CAM target in B: tool-tip position [mm] and unit tool axis (from the tip up the tool toward the
/// spindle, the CLSF (i, j, k) convention). The rotation about the tool axis is free (virtual spin).
struct Target {
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();   ///< [mm]
  Eigen::Vector3d z_BT = Eigen::Vector3d::UnitZ();  ///< unit
  /// Time the controller takes from the previous target to this one at the programmed feed [s] (path
  /// length / feed): with it each axis' move is kept within speed_fraction of its velocity limit times
  /// this time (the speed criterion, header comment). 0: not known (a rapid, a PTP): no speed criterion.
  double seconds = 0.0;
};

enum class TrackStatus { kOk, kNotConverged, kJointLimit, kSingular, kUnreachable };

/// "ok", "not converged", "joint limit", "singular", "unreachable".
const char* to_string(TrackStatus status);

/// The outcome for one target.
struct TrackResult {
  TrackStatus status = TrackStatus::kOk;
  JointVector q = JointVector::Zero();  ///< joint values [DH units]
  double position_error = 0.0;          ///< |p_BT(q) - target| [mm]
  double axis_error = 0.0;              ///< angle between z_BT(q) and the target axis [rad]
  double inv_cond = 0.0;                ///< inverse condition number of the homogenised 6R arm Jacobian
  int iterations = 0;                   ///< Algorithm-1 iterations spent on this target
  double max_joint_step = 0.0;          ///< largest |q_i - q_prev_i| in DH units (rad; mm for the track)
  int joint = -1;                       ///< for kJointLimit: the joint index at its limit, else -1
  /// Why a target failed, one static sentence ("" when ok): e.g. "the arm is stretched out of reach".
  const char* reason = "";
  int substeps = 1;       ///< sub-targets the move was split into (large jumps)
  bool fallback = false;  ///< the singularity fallback (damped least squares) was used
};

/// Which conditioning criterion h_cond is (see the header comment).
enum class ConditioningCriterion { kOff, kPosture, kGradient };

/// "off", "posture", "gradient".
const char* to_string(ConditioningCriterion criterion);

/// Options; defaults documented at each member. See parse_tracker_options (io/workcell_file.hpp) for the workcell
/// file's [tracker] table.
struct TrackerOptions {
  double position_tolerance = 1e-3;  ///< [mm]
  double axis_tolerance = 1e-6;      ///< [rad]
  bool lock_external = false;        ///< fix E1/E2 (track and table) at the start posture: "without RRS"

  /// Dimensionless joint weights w_j of the minimum-norm metric, chain order; the track's is per
  /// characteristic length (S_q above). The spin's small weight makes rotation about the tool axis cheap,
  /// so the arm turns about it freely and the virtual spin follows.
  JointVector joint_weights = (JointVector() << 1, 1, 1, 1, 1, 1, 1, 1, 0.1).finished();
  /// H_lim of eq. 13 per joint [1 per target of at most posture_step]; 0 for the spin (it has no limits).
  JointVector H_lim = (JointVector() << 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0).finished();
  /// H_cond of eq. 13 per joint; 0 for the spin (the arm's conditioning does not depend on it).
  JointVector H_cond = (JointVector() << 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0).finished();
  /// Reference posture of h_lim [DH units]; NaN in element 0 (the default) means the workcell's HOME.
  JointVector q_ref = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  ConditioningCriterion conditioning = ConditioningCriterion::kPosture;
  /// Inverse condition number of the homogenised arm Jacobian below which h_cond acts (the paper's
  /// "e.g. 0.5" would keep it always on with L = 750 mm; METHOD.md section 3).
  double cond_threshold = 0.15;
  /// Gain of the gradient criterion (multiplies H_cond grad w) [rad^2].
  double cond_gain = 1.0;
  /// Fraction of each joint's range near a limit where the limit barrier acts.
  double limit_zone = 0.1;
  /// Barrier push at the limit, as a fraction of the zone, per target.
  double limit_gain = 1.0;
  /// Newton iterations per (sub-)target before giving up.
  int max_iterations = 30;
  /// Path length per application of the table's and track's h_lim [mm]: a (sub-)target farther than this
  /// from the last gets their H_lim x (distance / posture_step), so the pull of the self-motion per mm of
  /// path does not depend on how densely NX wrote the points (one-way laps settle in one lap; README
  /// "Repeatable laps"). 5 mm is NX's usual spacing on a finishing path (the bundled job's median 5.1 mm),
  /// where the paper's once-per-target pull is kept; the arm's joints are pulled once per target.
  /// 0 = once per target for all, as in the paper.
  double posture_step = 5.0;
  /// Largest move of one (sub-)target [mm]; larger jumps (rapids, retracts) are split.
  double max_linear_step = 20.0;
  /// Largest tool-axis turn of one (sub-)target [rad].
  double max_angular_step = 0.1;
  /// Largest homogenised joint step of one Newton iteration (|S_q dq|_inf) [rad]; longer steps are scaled.
  double max_joint_step = 0.2;
  /// Singularity fallback: below this smallest singular value of J_h, damped least squares with
  /// lambda^2 = (1 - (s_min / eps)^2) lambda_max^2 replaces the QR step (Nakamura-Hanafusa variable damping).
  double singular_epsilon = 0.02;
  double lambda_max = 0.05;
  /// An arm inverse condition number below this at a failed target is reported singular/unreachable.
  double singular_threshold = 2e-3;
  /// The speed criterion: the fraction of each axis' velocity limit (the workcell's [axis_limits]
  /// velocity) a target with a known time (Target::seconds) may use; 0 = off (the paper's Algorithm 1).
  double speed_fraction = 0.98;
};

/// A bad option: its key as in the [tracker] table ("position_tolerance", "joint_weights.A3") and why.
struct OptionError {
  std::string key;
  std::string why;
};
/// The one range check of the options, used by the PathTracker constructor ("tracker option KEY: WHY")
/// and by the [tracker] parser ("FILE:LINE: tracker.KEY: WHY"): the first bad option, or none. q_ref is
/// checked against the limits of `wc` when given.
std::optional<OptionError> validate(const TrackerOptions& options, const Workcell* wc = nullptr);

/// Tracks a sequence of targets. Owns all scratch: no heap allocation per target.
class PathTracker {
 public:
  /// Starts at wc.home(); keeps a reference to wc, which must outlive the tracker (so a temporary
  /// workcell is refused at compile time). InputError "tracker option KEY: WHY" for a bad option.
  PathTracker(const Workcell& wc, TrackerOptions options);
  PathTracker(const Workcell&& wc, TrackerOptions options) = delete;

  /// Restart from posture q0 (DH units), e.g. at the start of a program.
  void reset(const JointVector& q0);
  /// Solve one target, warm-started from the last solution. On failure the internal posture stays at the
  /// last good solution, and the result says why (and which joint, for a limit).
  [[nodiscard]] const TrackResult& track(const Target& target);

  const JointVector& q() const;
  /// The frames and Jacobian of q() (tcp_jacobian of it, bit for bit), for callers that need them too.
  const KinematicsData& frames() const { return data_; }
  const Workcell& workcell() const;
  const TrackerOptions& options() const;
  /// Branch recorded at the last reset; every solution stays on it.
  const Branch& branch() const { return branch_; }
  /// Inverse condition number of the arm at the current posture.
  double inv_cond() const { return w_; }
  /// The conditioning kernel's state at the current posture: its eigenvalues l_min, l_max of J_h^T J_h
  /// (the homogenised arm Jacobian), within about 1e-9 relative.
  const detail::ArmConditioning& conditioning() const { return cond_; }

 private:
  // The state a failed target returns to.
  struct Saved {
    JointVector q;
    JointVector q_c;
    JointVector q_good;
    bool cond_active;
  };
  // One Newton iteration's system: the homogenised Jacobian, its free joints, the step.
  struct Step {
    Jacobian J_h;
    JointVector active;
    JointVector h_h;   // S_q h (the criteria), first iteration only
    JointVector dq_h;  // homogenised step
    JointVector dq;    // step in DH units
    bool factored = false;
  };
  // A large move, split into sub-targets along the straight line and the tool-axis turn.
  struct Move {
    Eigen::Vector3d p0;
    Eigen::Vector3d z0;
    double dist = 0.0;  // length of the move [mm]
    double c0 = 1.0;    // cos of the turn
    double angle = 0.0;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    void turn(const Pose& X0, const Eigen::Vector3d& z_goal);
  };

  // One (sub-)target from the current state; fills result_ (except max_joint_step / substeps).
  bool solve(const Target& target, double pull, bool feed_forward, double seconds);
  // solve() within a speed window (|q - q_start| <= window per joint; nullptr: none).
  bool solve_within(const Target& target, double pull, bool feed_forward, const JointVector* window);
  // The joint furthest beyond its window held at the window's edge and frozen (true), while more than
  // six joints are free.
  bool saturate(const JointVector& q_start, const JointVector& window, Step& s);
  // The move in `parts` sub-targets; false at the first that fails.
  bool attempt(const Target& goal, const Move& move, int parts);
  // J_h at the current posture.
  void homogenised_jacobian(const JointVector& active, Jacobian& J_h) const;
  // Algorithm 2's step (or the fallback) within the step bound and the limits; the joint frozen at a
  // limit on the way, or -1.
  int limited_step(const Twist& dt_h, bool first, Step& s);
  // A converged solve: accepted on the start branch (true), else the flip is the result.
  bool accept();
  // Why a solve did not converge.
  void classify_failure(int hit);
  void criteria(JointVector& h, double pull);
  void update_state();  // FK + Jacobian + w at q_
  Saved save() const;
  void restore(const Saved& s);
  void task_error(const Target& target, Twist& dt, double& e_p, double& e_a) const;

  const Workcell& wc_;
  TrackerOptions opt_;
  KinematicsData data_;
  KinematicsData scratch_;
  JointVector q_;
  JointVector q_ref_;
  JointVector s_q_;                      // S_q diagonal
  JointVector inv_s_q_;                  // its inverse
  JointVector free_mask_;                // 1 = joint moves, 0 = locked
  JointVector zone_;                     // limit zone per joint [DH units]
  std::array<bool, kNumJoints> wrap_{};  // endless revolute joint: h_lim acts modulo one turn
  double L_;
  double inv_L_;
  double cos_max_angular_step_;
  double w_ = 0.0;  // arm inverse condition number at q_
  bool cond_active_ = false;
  JointVector q_c_;
  JointVector q_good_;  // last posture with w >= threshold
  Branch branch_;
  TrackResult result_;
  detail::JtFactor qr_;
  Twist ff_ = Twist::Zero();  // second-order residual of the last first step, fed forward (homogenised)
  bool branch_flip_ = false;  // the last solve() converged on another branch
  JointVector v_max_;         // velocity limits [DH units per s]; +inf where none (the spin)
  bool saturated_ = false;    // the last solve_within() held a joint at its speed window
  detail::ArmConditioning cond_;
};

}  // namespace millcell
