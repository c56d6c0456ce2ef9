// The controller's interpolation of a LIN (interpolation_check.hpp): straight TCP, slerp orientation,
// linear E1/E2 on one parameter, the closed-form arm at every sample.
#include "millcell/krl/interpolation_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "millcell/core/checked_count.hpp"
#include "millcell/krl/krl_pose.hpp"

namespace millcell {
namespace {

// The tool axis turned from z0 toward z1 by the fraction s of the angle between them (great circle);
// the axis and angle once per motion.
struct GreatCircle {
  Eigen::Vector3d z0, n;
  double angle;
  bool turns;
  Eigen::Vector3d axis;  // n normalised, once
  GreatCircle(const Eigen::Vector3d& from, const Eigen::Vector3d& to)
      : z0(from),
        n(from.cross(to)),
        angle(std::atan2(n.norm(), from.dot(to))),
        turns(!(n.norm() < 1e-12)),
        axis(turns ? n.normalized() : n) {}
  Eigen::Vector3d at(double s) const {
    if (!turns) return z0;
    return Eigen::AngleAxisd(s * angle, axis) * z0;
  }
};

// The controller turns each arm axis continuously: q's A1..A6 on the turn nearest q_near's, limits or not.
void nearest_turns(JointVector& q, const JointVector& q_near) {
  for (int j = kA1; j <= kA6; ++j) q[j] = q_near[j] + remainder_2pi(q[j] - q_near[j]);
}

// The arm's TCP pose X_q is the sample's X: else the closed form found no solution on the branch.
bool reaches(const Pose& X_q, const Pose& X) {
  return (X_q.translation() - X.translation()).norm() <= 1e-6 && X_q.linear().isApprox(X.linear(), 1e-9);
}

}  // namespace

const char* to_string(InterpolationFault fault) {
  switch (fault) {
    case InterpolationFault::kNone: return "ok";
    case InterpolationFault::kUnreachable: return "unreachable";
    case InterpolationFault::kJointLimit: return "joint limit";
    case InterpolationFault::kFlip: return "flip";
    case InterpolationFault::kSingular: return "singular";
    case InterpolationFault::kOffPath: return "off the tracker's path";
    case InterpolationFault::kCollision: return "collision";
  }
  return "?";
}

InterpolationCheck::InterpolationCheck(const Workcell& wc, const TrackerOptions& tracker, InterpolationOptions options)
    : wc_(wc),
      tracker_(tracker),
      opt_(options),
      ik_(wc),
      certificate_(wc, tracker.singular_threshold, options.max_joint_step) {
  // For c >= cos(tol) + 1e-12, acos(c) is below tol by at least 1e-12 / sin(tol), far more than the
  // rounding of cos and acos, for tol in (1e-6, pi / 2); outside that range every sample's acos is taken.
  const double tol = opt_.axis_tolerance;
  cos_clear_ = tol > 1e-6 && tol < kPi / 2.0 ? std::cos(tol) + 1e-12 : 2.0;
}

// The arm at TCP frame X with E2/E1 from q_near (already interpolated), continuous from q_near.
InterpolationFault InterpolationCheck::sample(const Pose& X, const JointVector& q_near, const Branch& branch,
                                              const TrackedEnd* end, JointVector& q, int& joint) {
  const ArmIkResult arm = ik_.solve(X, q_near[kTable], q_near[kTrack], q_near);
  q = arm.q;
  if (!arm.ok()) return InterpolationFault::kUnreachable;
  q[kSpin] = q_near[kSpin];
  nearest_turns(q, q_near);
  if (!reaches(spin_free_frames(arm.q, q), X)) return InterpolationFault::kUnreachable;
  if (branch_of(data_) != branch) return InterpolationFault::kFlip;
  // data_ holds q's frames with the spin at 0: only the TCP frame differs with q's spin.
  forward_kinematics_from(wc_, data_, q, kSpin);
  jacobian_of_frames(wc_, data_);
  return arm_tests(q, q_near, arm_jacobian(data_), end, joint);
}

// The last sample (s = 1) of a LIN to the tracked posture q1: the closed form at the end pose is q1 on
// its turn nearest the previous sample (the tracker met that pose, on that branch), so the same tests
// run on q1's own frames and Jacobian instead of solving the arm again (docs/TRACKING.md "The
// interpolation check"). X is the sample's pose (the slerp at s = 1, q1's TCP pose up to rounding).
InterpolationFault InterpolationCheck::end_sample(const Pose& X, const JointVector& q_near, const Branch& branch,
                                                  const JointVector& q1, const TrackedEnd& end, JointVector& q,
                                                  int& joint) {
  if (!reaches(end_X_, X)) return InterpolationFault::kUnreachable;
  if (end_branch_ != branch) return InterpolationFault::kFlip;
  q = q1;
  nearest_turns(q, q_near);
  return arm_tests(q, q_near, arm_jacobian(*end.frames), &end, joint, true);
}

bool InterpolationCheck::regular_by_end(const ArmJacobian& J_arm, const TrackedEnd* end, bool at_end) const {
  if (end == nullptr || !(end->s_max > 0.0)) return false;
  // |s_i(J) - s_i(J_end)| <= ||J - J_end||_2 <= ||D||_F; the margins cover the kernel's 1e-9 and rounding.
  // J_arm the end's own and finite: D = 0, and delta is what D.norm() gives for it.
  double delta = 1e-300;
  if (!at_end || !J_arm.allFinite()) {
    ArmJacobian D = J_arm - arm_jacobian(*end->frames);
    D.topRows<3>() *= 1.0 / wc_.characteristic_length();  // a bound: the product's rounding is in the margin
    delta = D.norm() * (1.0 + 1e-9) + 1e-300;
  }
  const double s_min = end->s_min * (1.0 - 1e-8) - delta;
  const double s_max = end->s_max * (1.0 + 1e-8) + delta;
  return s_min >= tracker_.singular_threshold * s_max;
}

// The tests of an arm posture q at a sample after q_near: A1..A6 limits, no jump, not singular (J_arm:
// proven by the end's singular values, else by the bound or the exact value).
InterpolationFault InterpolationCheck::arm_tests(const JointVector& q, const JointVector& q_near,
                                                 const ArmJacobian& J_arm, const TrackedEnd* end, int& joint,
                                                 bool at_end) const {
  double worst = 0.0;
  for (int j = kA1; j <= kA6; ++j) {
    const double over = std::max(wc_.lower()[j] - q[j], q[j] - wc_.upper()[j]);
    if (over > 0.0 && over > worst) {
      worst = over;
      joint = j;
    }
  }
  if (joint >= 0) return InterpolationFault::kJointLimit;
  const double step = (q - q_near).segment<kNumArmJoints>(kFirstArmJoint).cwiseAbs().maxCoeff(&joint);
  if (step > opt_.max_joint_step) {
    joint += kFirstArmJoint;
    return InterpolationFault::kFlip;
  }
  joint = -1;
  if (!regular_by_end(J_arm, end, at_end) &&
      !inverse_condition_at_least(J_arm, wc_.characteristic_length(), tracker_.singular_threshold)) {
    return InterpolationFault::kSingular;
  }
  return InterpolationFault::kNone;
}

// physical_tcp_pose(q) into data_; the frames up to A4 from the closed form's solution `solved` when q
// has its table, track and A1..A3 bit for bit.
Pose InterpolationCheck::spin_free_frames(const JointVector& solved, const JointVector& q) {
  if (std::memcmp(solved.data(), q.data(), sizeof(double) * kA4) != 0) return physical_tcp_pose(wc_, data_, q);
  std::copy_n(ik_.frames().X_BF.begin(), kA4 + 1, data_.X_BF.begin());
  JointVector q0 = q;
  q0[kSpin] = 0.0;
  return forward_kinematics_from(wc_, data_, q0, kA4);
}

// The TCP's path in B: p0 + s (p1 - p0), or the circle from p0 through an auxiliary point to p1 at the
// angle s * sweep.
struct InterpolationCheck::Path {
  Eigen::Vector3d p0, p1;
  bool circle = false;
  Eigen::Vector3d centre, e_u, e_w;
  double radius = 0.0, sweep = 0.0;

  Path(const Eigen::Vector3d& a, const Eigen::Vector3d& b) : p0(a), p1(b) {}
  // False when the three points are on one line (no circle).
  bool through(const Eigen::Vector3d& aux) {
    const Eigen::Vector3d a = aux - p0, b = p1 - p0;
    Eigen::Vector3d n = a.cross(b);
    const double nn = n.squaredNorm();
    if (nn < 1e-12) return false;
    centre = p0 + (a.squaredNorm() * b.cross(n) + b.squaredNorm() * n.cross(a)) / (2.0 * nn);
    n.normalize();
    e_u = p0 - centre;
    radius = e_u.norm();
    e_u /= radius;
    e_w = n.cross(e_u);
    sweep = phase(p1);  // counter-clockwise about n = a x b: the auxiliary point comes first
    circle = true;
    return true;
  }
  double phase(const Eigen::Vector3d& p) const {
    const double t = std::atan2((p - centre).dot(e_w), (p - centre).dot(e_u));
    return t < 0.0 ? t + 2.0 * kPi : t;
  }
  double length() const { return circle ? sweep * radius : (p1 - p0).norm(); }
  Eigen::Vector3d at(double s) const {
    if (!circle) return p0 + s * (p1 - p0);
    return centre + radius * (std::cos(s * sweep) * e_u + std::sin(s * sweep) * e_w);
  }
};

void InterpolationCheck::ends(const JointVector& q0, const JointVector& q1, const KinematicsData* frames1) {
  if (has_end_ && q0 == end_q_) {
    X0_ = end_X_;
    branch0_ = end_branch_;
  } else {
    X0_ = physical_tcp_pose(wc_, data_, q0);
    branch0_ = branch_of(data_);
  }
  if (frames1 != nullptr) {
    end_X_ = spin_free_tcp_pose(wc_, *frames1);  // what physical_tcp_pose(q1) computes, bit for bit
    end_geometry_ = branch_geometry(*frames1, end_X_);
    end_branch_ = branch_of(end_geometry_);
  } else {
    end_X_ = physical_tcp_pose(wc_, data_, q1);
    end_branch_ = branch_of(data_);
  }
  end_q_ = q1;
  has_end_ = true;
}

bool InterpolationCheck::midpoint_proven(const Pose& X, const JointVector& near, const JointVector& q0,
                                         const JointVector& q1, const TrackedEnd& end, double& end_bound) const {
  // The closed form's sample would also leave the collision checker as it is only where its
  // clearance_bound proves the sample clear; the end sample must see the same branch.
  if (!opt_.certify_midpoint || !ik_.supported() || end_branch_ != branch0_) return false;
  if (collision_ != nullptr && !opt_.skip_clear_samples) return false;
  const MidpointCase c{q0, q1, *end.frames, end.s_min, end.s_max, end_X_, X, near[kTable], near[kTrack], end_geometry_};
  return certificate_.passes(c, collision_, &end_bound);
}

bool InterpolationCheck::collides(int& capsule) {
  // data_ holds the sample's frames (sample() left them there)
  if (opt_.skip_clear_samples && collision_->clearance_bound(data_) > 0.0) return false;
  const Clearance c = collision_->check_frames(data_);
  if (c.distance >= 0.0) return false;
  capsule = c.capsule;
  return true;
}

InterpolationResult InterpolationCheck::lin(const JointVector& q0, const JointVector& q1, const TrackedEnd* end) {
  if (!ik_.supported()) return {};
  if (end != nullptr && end->frames == nullptr) end = nullptr;
  ends(q0, q1, end != nullptr ? end->frames : nullptr);
  return replay(q0, q1, Path(X0_.translation(), end_X_.translation()), end);
}

InterpolationResult InterpolationCheck::circ(const JointVector& q0, const JointVector& q_aux, const JointVector& q1) {
  if (!ik_.supported()) return {};
  ends(q0, q1, nullptr);
  const Eigen::Vector3d aux = physical_tcp_pose(wc_, data_, q_aux).translation();
  Path path(X0_.translation(), end_X_.translation());
  InterpolationResult out;
  if (!path.through(aux)) {
    out.fault = InterpolationFault::kOffPath;  // no circle: the controller refuses such a CIRC
    return out;
  }
  return replay(q0, q1, path, nullptr);
}

InterpolationResult InterpolationCheck::replay(const JointVector& q0, const JointVector& q1, const Path& path,
                                               const TrackedEnd* end) {
  InterpolationResult out;
  const Pose& X0 = X0_;
  const Branch branch = branch0_;
  const Pose& X1 = end_X_;
  const Eigen::AngleAxisd turn(X0.linear().transpose() * X1.linear());
  const GreatCircle axis_path(X0.linear().col(2), X1.linear().col(2));
  // Samples: finer than sample_length of TCP and track travel and sample_angle of any turn.
  const double arm_turn = (q1 - q0).segment<kNumArmJoints>(kFirstArmJoint).cwiseAbs().maxCoeff();
  const double need =
      std::max({path.length() / opt_.sample_length, std::abs(q1[kTrack] - q0[kTrack]) / opt_.sample_length,
                std::abs(turn.angle()) / opt_.sample_angle, std::abs(q1[kTable] - q0[kTable]) / opt_.sample_angle,
                arm_turn / opt_.sample_angle, 2.0});
  const int n = clamped_ceil(need - 1e-9, 1, opt_.max_samples);
  // The tool axis' deviation acos(c) from the cosines c of the samples that get that far: the largest
  // is acos of the smallest c (acos decreases), and a sample needs its own acos only below cos_clear_.
  double c_min = 2.0;
  const auto deviation = [&c_min] { return c_min <= 1.0 ? std::acos(c_min) : 0.0; };
  JointVector prev = q0;
  JointVector q = q0;
  for (int i = 1; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    Pose X = Pose::Identity();
    X.linear() = X0.linear() * Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix();
    X.translation() = path.at(s);
    JointVector near = prev;
    near[kTable] = q0[kTable] + s * (q1[kTable] - q0[kTable]);
    near[kTrack] = q0[kTrack] + s * (q1[kTrack] - q0[kTrack]);
    ++out.samples;
    // A proven midpoint: the end sample then starts from q1's turns, which the solved midpoint's
    // nearest turns give up to rounding the certificate's margins cover.
    double end_bound = std::numeric_limits<double>::quiet_NaN();
    const bool proven = i == 1 && n == 2 && end != nullptr && midpoint_proven(X, near, q0, q1, *end, end_bound);
    if (proven) {
      ++certified_;
      out.end_clearance_bound = end_bound;  // the end sample (i = n) does not move the checker's anchor
      out.fault = InterpolationFault::kNone;
      q = q1;
    } else {
      out.fault = i == n && end != nullptr ? end_sample(X, near, branch, q1, *end, q, out.joint)
                                           : sample(X, near, branch, end, q, out.joint);
    }
    if (out.fault == InterpolationFault::kNone) {
      const double c = std::clamp(X.linear().col(2).dot(axis_path.at(s)), -1.0, 1.0);
      c_min = std::min(c_min, c);
      if (c < cos_clear_ && std::acos(c) > opt_.axis_tolerance) out.fault = InterpolationFault::kOffPath;
    }
    if (out.fault == InterpolationFault::kNone && collision_ != nullptr && i < n && !proven && collides(out.capsule)) {
      out.fault = InterpolationFault::kCollision;
    }
    if (out.fault != InterpolationFault::kNone) {
      out.s = s;
      out.axis_deviation = deviation();
      return out;
    }
    prev = q;
  }
  out.axis_deviation = deviation();
  // The controller ends where the tracker does: every arm axis on the same turn.
  const double off_end = (q - q1).segment<kNumArmJoints>(kFirstArmJoint).cwiseAbs().maxCoeff(&out.joint);
  if (off_end > 1e-4) {
    out.joint += kFirstArmJoint;
    out.fault = InterpolationFault::kFlip;
    out.s = 1.0;
    return out;
  }
  out.joint = -1;
  return out;
}

}  // namespace millcell
