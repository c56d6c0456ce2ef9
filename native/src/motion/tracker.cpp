// The path tracker: Algorithm 1 (tracker.hpp states the metric, the task and the criteria), with
// Algorithm 2 as the step (rrs_step.hpp) and the conditioning kernel (conditioning.hpp). All scratch lives
// in the PathTracker object: no heap allocation per target.
#include "millcell/motion/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "millcell/core/checked_count.hpp"
#include "millcell/core/error.hpp"

namespace millcell {

const char* to_string(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return "ok";
    case TrackStatus::kNotConverged: return "not converged";
    case TrackStatus::kJointLimit: return "joint limit";
    case TrackStatus::kSingular: return "singular";
    case TrackStatus::kUnreachable: return "unreachable";
  }
  return "?";
}

const char* to_string(ConditioningCriterion criterion) {
  switch (criterion) {
    case ConditioningCriterion::kOff: return "off";
    case ConditioningCriterion::kPosture: return "posture";
    case ConditioningCriterion::kGradient: return "gradient";
  }
  return "?";
}

PathTracker::PathTracker(const Workcell& wc, TrackerOptions options) : wc_(wc), opt_(std::move(options)) {
  if (const auto e = validate(opt_, &wc_)) throw InputError("tracker option " + e->key + ": " + e->why);
  L_ = wc_.characteristic_length();
  cos_max_angular_step_ = std::cos(opt_.max_angular_step);
  s_q_ = opt_.joint_weights;
  s_q_[kTrack] /= L_;
  inv_s_q_ = s_q_.cwiseInverse();
  inv_L_ = 1.0 / L_;
  q_ref_ = std::isnan(opt_.q_ref[0]) ? wc_.home() : opt_.q_ref;
  free_mask_.setOnes();
  if (opt_.lock_external) {
    free_mask_[kTable] = 0.0;
    free_mask_[kTrack] = 0.0;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const double range = wc_.upper()[j] - wc_.lower()[j];
    zone_[j] = std::isfinite(range) ? opt_.limit_zone * range : 0.0;
    // An endless revolute joint (the table): its posture reference repeats every turn.
    wrap_[j] = !std::isfinite(range) && wc_.link(j).joint == JointKind::kRevolute;
  }
  v_max_.setConstant(std::numeric_limits<double>::infinity());
  if (const auto& v = wc_.controller().max_velocity) {
    for (int j = 0; j < kSpin; ++j) {
      v_max_[j] = wc_.link(j).joint == JointKind::kRevolute ? (*v)[j] * kPi / 180.0 : (*v)[j];
    }
  }
  reset(wc_.home());
}

void PathTracker::reset(const JointVector& q0) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!std::isfinite(q0[j])) throw InputError("tracker reset: joint " + wc_.link(j).axis + " is not finite");
    if (q0[j] < wc_.lower()[j] || q0[j] > wc_.upper()[j]) {
      throw InputError("tracker reset: joint " + wc_.link(j).axis + " is outside its limits");
    }
  }
  q_ = q0;
  update_state();
  ff_.setZero();
  branch_ = branch_of(data_);
  cond_active_ = false;
  q_good_ = q_;
  q_c_ = q_;
  result_ = TrackResult{};
  result_.q = q_;
  result_.inv_cond = w_;
}

const JointVector& PathTracker::q() const { return q_; }
const Workcell& PathTracker::workcell() const { return wc_; }
const TrackerOptions& PathTracker::options() const { return opt_; }

void PathTracker::update_state() {
  tcp_jacobian(wc_, data_, q_);
  w_ = cond_(arm_jacobian(data_), L_);
}

PathTracker::Saved PathTracker::save() const { return Saved{q_, q_c_, q_good_, cond_active_}; }

void PathTracker::restore(const Saved& s) {
  q_ = s.q;
  update_state();
  cond_active_ = s.cond_active;
  q_c_ = s.q_c;
  q_good_ = s.q_good;
}

void PathTracker::task_error(const Target& target, Twist& dt, double& e_p, double& e_a) const {
  const Pose& X_BT = data_.X_BF[kNumJoints];
  const Eigen::Vector3d dp = target.p_BT - X_BT.translation();
  const Eigen::Vector3d z = X_BT.linear().col(2);
  const Eigen::Vector3d axis = z.cross(target.z_BT);
  const double s = axis.norm();
  const double c = z.dot(target.z_BT);
  e_p = dp.norm();
  // The angle between the axes: atan2(s, c), or for small angles its series asin(s) = s + s^3 / 6 + ...,
  // exact to round-off below s = 1e-4 (the next term, 3 s^5 / 40, is < 1e-20).
  e_a = c > 0.0 && s < 1e-4 ? s * (1.0 + s * s / 6.0) : std::atan2(s, c);
  dt.head<3>() = dp;
  if (s > 1e-300) {
    dt.tail<3>() = axis * (e_a / s);
  } else if (c < 0.0) {
    dt.tail<3>() = X_BT.linear().col(0) * kPi;  // opposite axes: turn about any perpendicular
  } else {
    dt.tail<3>().setZero();
  }
}

void PathTracker::criteria(JointVector& h, double pull) {
  h.setZero();
  // p_lim: posture near q_ref, and the limit barrier.
  for (int j = 0; j < kNumJoints; ++j) {
    const double d = q_[j] - q_ref_[j];
    const double gain = j <= kTrack ? pull * opt_.H_lim[j] : opt_.H_lim[j];  // table, track: per path length
    h[j] = -gain * (wrap_[j] ? remainder_2pi(d) : d);
    const double zone = zone_[j];
    if (zone > 0.0) {
      const double d_lo = q_[j] - wc_.lower()[j];
      const double d_hi = wc_.upper()[j] - q_[j];
      if (d_lo < zone) h[j] += opt_.limit_gain * (zone - d_lo) * (zone - d_lo) / zone;
      if (d_hi < zone) h[j] -= opt_.limit_gain * (zone - d_hi) * (zone - d_hi) / zone;
    }
  }
  // p_cond: away from ill-conditioning of the 6R arm, below the threshold.
  if (opt_.conditioning == ConditioningCriterion::kOff || !(w_ < opt_.cond_threshold)) {
    cond_active_ = false;
    return;
  }
  if (!cond_active_) {
    cond_active_ = true;
    q_c_ = q_good_;
  }
  if (opt_.conditioning == ConditioningCriterion::kPosture) {
    const double kappa = (opt_.cond_threshold - w_) / opt_.cond_threshold;
    h -= kappa * opt_.H_cond.cwiseProduct(q_ - q_c_);
  } else {
    // Steepest ascent of w (its analytic gradient at q_, from the singular vectors of the last call).
    h += opt_.cond_gain * opt_.H_cond.cwiseProduct(detail::arm_inv_cond_gradient(data_, L_, cond_));
  }
}

void PathTracker::homogenised_jacobian(const JointVector& active, Jacobian& J_h) const {
  // J_h = S_t J S_q^-1, frozen joints' columns removed.
  for (int j = 0; j < kNumJoints; ++j) {
    const double f = active[j] * inv_s_q_[j];
    J_h.col(j).head<3>() = data_.J.col(j).head<3>() * (f * inv_L_);
    J_h.col(j).tail<3>() = data_.J.col(j).tail<3>() * f;
  }
}

int PathTracker::limited_step(const Twist& dt_h, bool first, Step& s) {
  int hit = -1;
  for (int pass = 0; pass <= kNumJoints; ++pass) {
    if (s.factored) {
      qr_.solve(first ? Twist(dt_h - s.J_h * s.h_h) : dt_h, s.dq_h);
      s.dq_h += s.h_h;
    }
    if (!s.factored || s.dq_h.cwiseAbs().maxCoeff() > opt_.max_joint_step) {
      // Rank-deficient or a long step: measure the smallest singular value and damp if it is small.
      JointVector dq_dls;
      const double s_min = rrs_step_dls(s.J_h, dt_h, s.h_h, opt_.singular_epsilon, opt_.lambda_max, dq_dls);
      if (!s.factored || s_min < opt_.singular_epsilon) {
        s.dq_h = dq_dls;
        result_.fallback = true;
        ff_.setZero();
      }
    }
    const double longest = s.dq_h.cwiseAbs().maxCoeff();
    if (longest > opt_.max_joint_step) s.dq_h *= opt_.max_joint_step / longest;
    s.dq = s.dq_h.cwiseProduct(inv_s_q_).cwiseProduct(s.active);
    // Hard limits: freeze a joint that this step would carry past a limit, and solve again without it.
    int over = -1;
    for (int j = 0; j < kNumJoints && over < 0; ++j) {
      const double v = q_[j] + s.dq[j];
      if (s.active[j] != 0.0 && (v < wc_.lower()[j] || v > wc_.upper()[j])) over = j;
    }
    if (over < 0) break;
    hit = over;
    ff_.setZero();
    s.active[over] = 0.0;
    s.J_h.col(over).setZero();
    s.h_h[over] = 0.0;
    s.factored = qr_.factor(s.J_h);
    s.dq.setZero();
  }
  return hit;
}

bool PathTracker::solve(const Target& target, double pull, bool feed_forward, double seconds) {
  if (seconds > 0.0 && opt_.speed_fraction > 0.0) {
    const JointVector window = v_max_ * (opt_.speed_fraction * seconds);
    const Twist ff = ff_;
    const TrackResult before = result_;
    saturated_ = false;
    if (solve_within(target, pull, feed_forward, &window)) return true;
    if (!saturated_) return false;  // not the windows' doing: the failure as it is
    // No posture within the windows meets the target: the one without them (the controller slows there).
    const int iterations = result_.iterations;
    ff_ = ff;
    result_ = before;
    result_.iterations = iterations;
  }
  return solve_within(target, pull, feed_forward, nullptr);
}

bool PathTracker::saturate(const JointVector& q_start, const JointVector& window, Step& s) {
  if (s.active.sum() <= 6.0) return false;
  int worst = -1;
  double ratio = 1.0;
  for (int j = 0; j < kSpin; ++j) {
    const double r = std::abs(q_[j] - q_start[j]) / window[j];
    if (s.active[j] != 0.0 && r > ratio) {
      worst = j;
      ratio = r;
    }
  }
  if (worst < 0) return false;
  q_[worst] = q_start[worst] + std::copysign(window[worst], q_[worst] - q_start[worst]);
  s.active[worst] = 0.0;
  saturated_ = true;
  return true;
}

bool PathTracker::solve_within(const Target& target, double pull, bool feed_forward, const JointVector* window) {
  JointVector h;
  criteria(h, pull);
  const JointVector q_start = q_;
  branch_flip_ = false;
  Step s;
  s.active = free_mask_;
  Twist dt;
  double e_p = 0.0;
  double e_a = 0.0;
  int hit = -1;
  bool converged = false;
  bool need_factor = true;  // factor J_h at the current posture (else: chord step on the last factor)
  double e_prev = std::numeric_limits<double>::infinity();
  int it = 0;
  for (;; ++it) {
    task_error(target, dt, e_p, e_a);
    if (it == 1 && feed_forward) {
      // Residual after the first step: the linearisation error (and the null-space motion's), nearly the
      // same from one target to the next on a smooth path; the next first step asks for it in advance,
      // so that it lands within tolerance more often. The tolerance check below is unchanged.
      ff_.head<3>() += dt.head<3>() * inv_L_;
      ff_.tail<3>() += dt.tail<3>();
    }
    if (e_p <= opt_.position_tolerance && e_a <= opt_.axis_tolerance && (it > 0 || h.isZero(0.0))) {
      converged = true;
      break;
    }
    if (it == opt_.max_iterations) break;
    // A chord step that did not shrink the error tenfold: back to Newton with the current Jacobian.
    const double e_now = std::max(e_p * inv_L_, e_a);
    if (e_now > 0.1 * e_prev) need_factor = true;
    e_prev = e_now;
    // Homogenised system: dt_h = S_t dt, h_h = S_q h (first iteration only).
    dt.head<3>() *= inv_L_;
    if (it == 0 && feed_forward) dt += ff_;
    if (need_factor) {
      homogenised_jacobian(s.active, s.J_h);
      s.factored = qr_.factor(s.J_h);
      need_factor = false;
    }
    for (int j = 0; j < kNumJoints; ++j) s.h_h[j] = it == 0 ? s.active[j] * s_q_[j] * h[j] : 0.0;
    const int over = limited_step(dt, it == 0, s);
    if (over >= 0) hit = over;
    q_ += s.dq;
    if (window != nullptr && saturate(q_start, *window, s)) need_factor = true;
    tcp_jacobian(wc_, data_, q_);
  }
  result_.iterations += it;
  result_.position_error = e_p;
  result_.axis_error = e_a;
  if (converged && accept()) return true;
  if (!converged) classify_failure(hit);
  result_.q = q_;
  result_.inv_cond = detail::arm_inv_cond_full(arm_jacobian(data_), L_);
  q_ = q_start;
  update_state();
  return false;
}

bool PathTracker::accept() {
  const Branch b = branch_of(data_);
  branch_flip_ = b != branch_;
  if (!branch_flip_) {
    w_ = cond_(arm_jacobian(data_), L_);
    if (w_ >= opt_.cond_threshold) q_good_ = q_;
    return true;
  }
  // Another branch would reach it: on this one the target is out of reach (an elbow flip means the
  // arm would pass its stretched posture) or beyond a singular posture.
  result_.status =
      b.elbow != branch_.elbow || b.shoulder != branch_.shoulder ? TrackStatus::kUnreachable : TrackStatus::kSingular;
  result_.reason = b.wrist != branch_.wrist         ? "the wrist would flip (A5 through its singular position)"
                   : b.elbow != branch_.elbow       ? "the elbow would flip (arm through its stretched posture)"
                   : b.shoulder != branch_.shoulder ? "the wrist would cross the A1 axis (shoulder flip)"
                                                    : "the wrist would pass below the tool tip";
  return false;
}

void PathTracker::classify_failure(int hit) {
  if (hit >= 0) {
    result_.status = TrackStatus::kJointLimit;
    result_.joint = hit;
    result_.reason = "a joint limit stops the tool short of the target";
  } else if (stretch(wc_, data_) > 0.995) {
    result_.status = TrackStatus::kUnreachable;
    result_.reason = "the arm is stretched out of reach";
  } else if (detail::arm_inv_cond_full(arm_jacobian(data_), L_) < opt_.singular_threshold) {
    result_.status = TrackStatus::kSingular;
    result_.reason = "the arm is at a singular posture";
  } else {
    result_.status = TrackStatus::kNotConverged;
    result_.reason = "no convergence within max_iterations";
  }
}

bool PathTracker::attempt(const Target& goal, const Move& move, int parts) {
  const double seconds = goal.seconds / parts;
  result_.substeps = parts;
  // The table's and track's h_lim pull per (sub-)target: one per posture_step of path (at least one).
  const double pull = opt_.posture_step > 0.0 ? std::max(1.0, move.dist / parts / opt_.posture_step) : 1.0;
  bool good = true;
  for (int k = 1; k <= parts && good; ++k) {
    if (k == parts) {
      good = solve(goal, pull, parts == 1, seconds);
    } else {
      const double t = static_cast<double>(k) / parts;
      const Target sub{move.p0 + t * (goal.p_BT - move.p0), Eigen::AngleAxisd(t * move.angle, move.axis) * move.z0};
      good = solve(sub, pull, false, seconds);
    }
  }
  return good;
}

void PathTracker::Move::turn(const Pose& X0, const Eigen::Vector3d& z_goal) {
  // The axis and angle of the tool-axis turn, for sub-targets.
  axis = z0.cross(z_goal);
  angle = std::atan2(axis.norm(), c0);
  if (axis.norm() > 1e-12) {
    axis.normalize();
  } else {
    axis = X0.linear().col(0);
  }
}

const TrackResult& PathTracker::track(const Target& target) {
  if (!target.p_BT.allFinite() || !target.z_BT.allFinite()) throw InputError("track: target is not finite");
  const double z_norm = target.z_BT.norm();
  if (!(z_norm > 1e-9)) throw InputError("track: tool axis is zero");
  const Saved before = save();
  result_ = TrackResult{};
  const Target goal{target.p_BT, target.z_BT / z_norm, target.seconds};

  // Split large moves (rapids, retracts, the first target from HOME): the CLSF gives no points between.
  const Pose& X0 = data_.X_BF[kNumJoints];
  Move move;
  move.p0 = X0.translation();
  move.z0 = X0.linear().col(2);
  move.dist = (goal.p_BT - move.p0).norm();
  const double dist = move.dist;
  // A neighbouring target moves less than max_linear_step and turns less than max_angular_step: one
  // step, and no need for the angle.
  move.c0 = move.z0.dot(goal.z_BT);
  int n = 1;
  if (!(dist <= opt_.max_linear_step && move.c0 > cos_max_angular_step_)) {
    move.turn(X0, goal.z_BT);
    // At most 10^6 steps for one move: more is a target far away, not a path (and no int could hold it).
    const double steps =
        std::max(std::ceil(dist / opt_.max_linear_step), std::ceil(move.angle / opt_.max_angular_step));
    n = checked_ceil(steps, 1, 1000000, "tracker: a move to a target this far away or turned this much");
  }
  bool ok = attempt(goal, move, n);
  if (!ok && (result_.status == TrackStatus::kNotConverged || branch_flip_)) {
    // A Newton iterate may have jumped across a singular posture (near the edge of the reach, say): try
    // once more from the last good posture in eight times smaller moves before giving up.
    restore(before);
    ff_.setZero();
    const int iterations = result_.iterations;
    result_ = TrackResult{};
    result_.iterations = iterations;
    if (n == 1) move.turn(X0, goal.z_BT);
    ok = attempt(goal, move, 8 * n);
  }
  if (n > 1 || !ok) ff_.setZero();  // a split move or a failure: the next step has no like predecessor
  if (!ok) {
    // The errors of the failed attempt against the real target (not a sub-target).
    const Pose& X = forward_kinematics(wc_, scratch_, result_.q);
    const Eigen::Vector3d z = X.linear().col(2);
    result_.position_error = (goal.p_BT - X.translation()).norm();
    result_.axis_error = std::atan2(z.cross(goal.z_BT).norm(), z.dot(goal.z_BT));
    // The posture stays at the last good solution (solve() already left the failed attempt).
    restore(before);
    result_.max_joint_step = (result_.q - before.q).cwiseAbs().maxCoeff();
    return result_;
  }
  result_.status = TrackStatus::kOk;
  result_.q = q_;
  result_.inv_cond = w_;
  result_.max_joint_step = (q_ - before.q).cwiseAbs().maxCoeff();
  // (solve() left the errors of the last (sub-)target, which is the goal itself.)
  return result_;
}

}  // namespace millcell
