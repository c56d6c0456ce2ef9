// The inverse kinematics of the 6R arm (arm_ik.hpp): the closed form on HOME's branch and the damped
// Newton for any frame on link 8.
#include "millcell/motion/arm_ik.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace millcell {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

bool near_value(double a, double b) { return std::abs(a - b) < 1e-9; }

// v + 2 pi k nearest `to` (a revolute joint's turn). Within 3 rad k is +-0 (the quotient is below 1/2),
// and v + 2 pi (+-0) is v plus a zero of the difference's sign: bit for bit without the round().
double nearest_turn(double v, double to) {
  const double d = to - v;
  if (std::abs(d) < 3.0) return v + std::copysign(0.0, d);
  return v + kTwoPi * std::round(d / kTwoPi);
}

// The turn of revolute joint j nearest `to` within the limits, if any (else the nearest).
double turn_within(const Workcell& wc, int j, double v, double to) {
  const double lo = wc.lower()[j];
  const double hi = wc.upper()[j];
  double best = nearest_turn(v, to);
  if (best >= lo && best <= hi) return best;
  for (const double c : {best - kTwoPi, best + kTwoPi}) {
    if (c >= lo && c <= hi) return c;
  }
  return best;
}

// A unit vector perpendicular to z, the same for the same z (the tool roll's zero).
Eigen::Vector3d roll_zero(const Eigen::Vector3d& z) {
  const Eigen::Vector3d ref = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (ref - ref.dot(z) * z).normalized();
}

Pose dh(const Link& L, double q) {
  const bool prismatic = L.joint == JointKind::kPrismatic;
  // A = Rz(theta) Tz(d) Tx(a) Rx(alpha) (workcell.hpp).
  return Pose(Eigen::AngleAxisd(prismatic ? L.theta : L.theta + q, Eigen::Vector3d::UnitZ())) *
         Eigen::Translation3d(L.a, 0.0, prismatic ? L.d + q : L.d) *
         Eigen::AngleAxisd(L.alpha, Eigen::Vector3d::UnitX());
}

// Axial vector of the rotation R (angle * unit axis), robust near 0 and pi.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const char* to_string(ArmIkStatus status) {
  switch (status) {
    case ArmIkStatus::kOk: return "ok";
    case ArmIkStatus::kOutOfReach: return "out of reach";
    case ArmIkStatus::kUnsupported: return "no closed form for this arm";
    case ArmIkStatus::kNotConverged: return "not converged";
    case ArmIkStatus::kJointLimit: return "joint limit";
    case ArmIkStatus::kWrongBranch: return "other configuration branch";
  }
  return "?";
}

Pose tcp_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& z, double roll) {
  const Eigen::Vector3d x0 = roll_zero(z);
  const Eigen::Vector3d y0 = z.cross(x0);
  Pose X = Pose::Identity();
  X.linear().col(0) = std::cos(roll) * x0 + std::sin(roll) * y0;
  X.linear().col(2) = z;
  X.linear().col(1) = z.cross(X.linear().col(0));
  X.translation() = p;
  return X;
}

double tcp_roll(const Pose& X) {
  const Eigen::Vector3d z = X.linear().col(2);
  const Eigen::Vector3d x0 = roll_zero(z);
  const Eigen::Vector3d x = X.linear().col(0);
  return std::atan2(z.cross(x0).dot(x), x0.dot(x));
}

ClosedFormArmIk::ClosedFormArmIk(const Workcell& wc) : wc_(wc) {
  const double h = kPi / 2.0;
  const Link& A1 = wc_.link(kA1);
  const Link& A2 = wc_.link(kA2);
  const Link& A3 = wc_.link(kA3);
  const Link& A4 = wc_.link(kA4);
  const Link& A5 = wc_.link(kA5);
  const Link& A6 = wc_.link(kA6);
  const bool geometry = near_value(A1.alpha, h) && near_value(A2.alpha, 0.0) && near_value(A2.d, 0.0) &&
                        near_value(A3.alpha, h) && near_value(A3.d, 0.0) && near_value(A4.alpha, h) &&
                        near_value(A4.a, 0.0) && near_value(A5.alpha, h) && near_value(A5.a, 0.0) &&
                        near_value(A5.d, 0.0) && near_value(A6.a, 0.0) && A2.a > 0.0;
  l3_ = std::hypot(A3.a, A4.d);
  beta_ = std::atan2(-A4.d, A3.a);
  A_spin_inv_ = dh(wc_.link(kSpin), 0.0).inverse();
  const double a6 = wc_.link(kA6).alpha;
  z7_in_8_ = Eigen::Vector3d(0.0, std::sin(a6), std::cos(a6));
  Rx_minus_a6_ = Eigen::AngleAxisd(-a6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  if (!geometry) return;
  // The sign choices (shoulder, elbow, wrist) that give back HOME from HOME's own tool pose.
  forward_kinematics(wc_, data_, wc_.home());
  const Pose X_home = data_.X_BF[kNumJoints];
  const Pose X = tcp_frame(X_home.translation(), X_home.linear().col(2), tcp_roll(X_home));
  const JointVector home = wc_.home();
  for (int c = 0; c < 8 && !supported_; ++c) {
    shoulder_ = c & 1 ? -1 : 1;
    elbow_ = c & 2 ? -1 : 1;
    wrist_ = c & 4 ? -1 : 1;
    ArmIkResult r = solve_on_branch(X, home[kTable], home[kTrack], home);
    if (!r.ok()) continue;
    r.q[kSpin] = home[kSpin];
    supported_ = (r.q - home).cwiseAbs().maxCoeff() < 1e-6;
  }
}

ArmIkResult ClosedFormArmIk::solve(const Pose& X_BT, double q_table, double q_track, const JointVector& near) {
  if (!supported_) {
    ArmIkResult r;
    r.status = ArmIkStatus::kUnsupported;
    r.q = near;
    return r;
  }
  return solve_on_branch(X_BT, q_table, q_track, near);
}

ArmIkResult ClosedFormArmIk::solve_on_branch(const Pose& X_BT, double q_table, double q_track,
                                             const JointVector& near) {
  ArmIkResult res;
  JointVector& q = res.q;
  q = near;
  q[kTable] = q_table;
  q[kTrack] = q_track;
  q[kSpin] = 0.0;
  forward_kinematics_to(wc_, data_, q, kA1);  // only the table and track move the A1 axis
  const Pose X_B2 = data_.X_BF[kA1];          // the frame before A1: its z is the A1 axis
  const Pose X_B8 = X_BT * A_spin_inv_;
  const Eigen::Vector3d z7 = X_B8.linear() * z7_in_8_;
  const Eigen::Vector3d p_W = X_B8.translation() - wc_.link(kA6).d * z7;  // the wrist centre
  const Eigen::Vector3d w = X_B2.inverse() * p_W;
  // A1: the wrist centre in the plane of the upper arm and forearm.
  const Link& A1 = wc_.link(kA1);
  const double t1 = std::atan2(w.y(), w.x()) + (shoulder_ < 0 ? kPi : 0.0);
  const double u = w.x() * std::cos(t1) + w.y() * std::sin(t1) - A1.a;
  const double v = w.z() - A1.d;
  // A2, A3: the triangle of the upper arm (a2) and the forearm to the wrist centre (l3).
  const double a2 = wc_.link(kA2).a;
  const double r = std::hypot(u, v);
  if (r > a2 + l3_) res.reach_excess = r - (a2 + l3_);
  if (r < std::abs(a2 - l3_)) res.reach_excess = r - std::abs(a2 - l3_);
  if (res.reach_excess != 0.0) {
    res.status = ArmIkStatus::kOutOfReach;
    return res;
  }
  const double cos_g = std::clamp((r * r - a2 * a2 - l3_ * l3_) / (2.0 * a2 * l3_), -1.0, 1.0);
  const double g = elbow_ * std::acos(cos_g);
  const double t2 = std::atan2(v, u) - std::atan2(l3_ * std::sin(g), a2 + l3_ * std::cos(g));
  const double t3 = g - beta_;
  q[kA1] = turn_within(wc_, kA1, t1 - A1.theta, near[kA1]);
  q[kA2] = turn_within(wc_, kA2, t2 - wc_.link(kA2).theta, near[kA2]);
  q[kA3] = turn_within(wc_, kA3, t3 - wc_.link(kA3).theta, near[kA3]);
  q[kA4] = q[kA5] = q[kA6] = 0.0;
  // A4..A6: M = R_5^T R_8 Rx(-alpha_6) = Rz(t4) Rx(90) Rz(t5) Rx(90) Rz(t6), the theta constants included.
  forward_kinematics_from(wc_, data_, q, kA1, kA4);  // the frame of A4 from A1..A3 (E2, E1 unchanged)
  const Eigen::Matrix3d M = data_.X_BF[kA4].linear().transpose() * X_B8.linear() * Rx_minus_a6_;
  const double s5 = wrist_ * std::hypot(M(0, 2), M(1, 2));
  const double t5 = std::atan2(s5, -M(2, 2));
  double t4 = near[kA4] + wc_.link(kA4).theta;
  double t6 = 0.0;
  if (std::abs(s5) > 1e-12) {
    t4 = std::atan2(wrist_ * M(1, 2), wrist_ * M(0, 2));
    t6 = std::atan2(-wrist_ * M(2, 1), wrist_ * M(2, 0));
  } else {
    // Wrist straight: only t4 + t6 (or t4 - t6) is fixed; keep A4 where it was.
    const Eigen::Matrix3d N = Eigen::AngleAxisd(-t4, Eigen::Vector3d::UnitZ()).toRotationMatrix() * M;
    t6 = std::atan2(N(1, 0), N(0, 0));
  }
  q[kA4] = turn_within(wc_, kA4, t4 - wc_.link(kA4).theta, near[kA4]);
  q[kA5] = turn_within(wc_, kA5, t5 - wc_.link(kA5).theta, near[kA5]);
  q[kA6] = turn_within(wc_, kA6, t6 - wc_.link(kA6).theta, near[kA6]);
  return res;
}

NumericArmIk::NumericArmIk(const Workcell& wc, const Pose& X_8S) : wc_(wc), X_8S_(X_8S) {
  forward_kinematics(wc_, data_, wc_.home());
  home_branch_ = branch_of(data_);
}

ArmIkResult NumericArmIk::solve(const Pose& X_BS, double q_table, double q_track, const JointVector& /*near*/) {
  ArmIkResult res;
  JointVector q = wc_.home();
  q[kTable] = q_table;
  q[kTrack] = q_track;
  q[kSpin] = 0.0;
  const double L = wc_.characteristic_length();
  const Eigen::Vector3d p_target = X_BS.translation();
  const Eigen::Matrix3d R_target = X_BS.linear();

  // Start: HOME's arm posture with A1 turned so that the arm faces the target (the same branch).
  {
    forward_kinematics(wc_, data_, q);
    const Eigen::Vector3d z1 = data_.X_BF[2].linear().col(2);
    const Eigen::Vector3d o1 = data_.X_BF[2].translation();
    const Pose X_BS0 = data_.X_BF[8] * X_8S_;
    auto flat = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - z1.dot(v) * z1); };
    const Eigen::Vector3d from = flat(X_BS0.translation() - o1);
    const Eigen::Vector3d to = flat(p_target - o1);
    if (from.norm() > 1.0 && to.norm() > 1.0) {
      q[kA1] += std::atan2(from.cross(to).dot(z1), from.dot(to));
    }
  }

  constexpr int kMaxIterations = 100;
  for (int it = 1; it <= kMaxIterations; ++it) {
    forward_kinematics(wc_, data_, q);
    const Pose X = data_.X_BF[8] * X_8S_;
    const Eigen::Vector3d e_p = p_target - X.translation();
    const Eigen::Vector3d e_w = rotation_vector(R_target * X.linear().transpose());
    res.position_error = e_p.norm();
    res.orientation_error = e_w.norm();
    res.iterations = it - 1;
    if (res.position_error < 1e-8 && res.orientation_error < 1e-11) break;
    // Homogenised Jacobian of frame S w.r.t. A1..A6: rows [v / L; w].
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < kNumArmJoints; ++j) {
      const Pose& F = data_.X_BF[static_cast<std::size_t>(kFirstArmJoint) + static_cast<std::size_t>(j)];
      const Eigen::Vector3d z = F.linear().col(2);
      J.col(j).head<3>() = z.cross(X.translation() - F.translation()) / L;
      J.col(j).tail<3>() = z;
    }
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = e_p / L;
    e.tail<3>() = e_w;
    // Damped least squares; the damping fades as the error does, so the last steps are Newton's.
    const double lambda2 = std::min(1e-2, e.squaredNorm());
    const Eigen::Matrix<double, 6, 6> H = J.transpose() * J + lambda2 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 1> dq = H.ldlt().solve(J.transpose() * e);
    const double max_step = dq.cwiseAbs().maxCoeff();
    if (max_step > 0.3) dq *= 0.3 / max_step;
    q.segment<kNumArmJoints>(kFirstArmJoint) += dq;
    res.iterations = it;
  }
  res.q = q;
  if (!(res.position_error < 1e-6 && res.orientation_error < 1e-9)) {
    res.status = ArmIkStatus::kNotConverged;
    return res;
  }
  for (int j = kFirstArmJoint; j < kFirstArmJoint + kNumArmJoints; ++j) {
    if (q[j] < wc_.lower()[j] || q[j] > wc_.upper()[j]) {
      res.status = ArmIkStatus::kJointLimit;
      res.joint = j;
      return res;
    }
  }
  forward_kinematics(wc_, data_, q);
  if (!branch_of(data_).same_arm(home_branch_)) res.status = ArmIkStatus::kWrongBranch;
  return res;
}

}  // namespace millcell
