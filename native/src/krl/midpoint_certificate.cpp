// The midpoint certificate (midpoint_certificate.hpp; the derivation is in docs/TRACKING.md "The
// midpoint certificate"). Homogenised units throughout: linear rows and twists divided by L.
#include "millcell/krl/midpoint_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace millcell {
namespace {

constexpr double kHalfPi = 1.5707963267948966;
// Relative and absolute slack on every bound for the rounding of its own arithmetic (a few ulps of
// quantities below 1e4) and of the frames it starts from.
constexpr double kRel = 1e-9;
constexpr double kAbs = 1e-9;

double sq(double x) { return x * x; }

}  // namespace

MidpointCertificate::MidpointCertificate(const Workcell& wc, double singular_threshold, double max_joint_step)
    : wc_(wc), threshold_(singular_threshold), max_step_(max_joint_step) {
  if (wc.link(kTable).joint != JointKind::kRevolute || wc.link(kTrack).joint != JointKind::kPrismatic) return;
  for (int m = kA1; m <= kSpin; ++m) {
    if (wc.link(m).joint == JointKind::kPrismatic) return;  // A1..A6 revolute, the spin revolute or virtual
  }
  // The TCP on the spin axis: the arm's Jacobian and the spin-free TCP do not depend on the spin.
  if (wc.link(kSpin).a != 0.0) return;
  const double L = wc.characteristic_length();
  if (!(L > 0.0)) return;
  // A revolute link moves its frame's origin by (a cos, a sin, d): |(a, d)| whatever the joint.
  for (int m = kA1; m <= kSpin; ++m) {
    length_[static_cast<std::size_t>(m)] = std::hypot(wc.link(m).a, wc.link(m).d) * (1.0 + kRel) + kAbs;
  }
  for (int j = kA1; j <= kSpin; ++j) {
    double sum = 0.0;
    for (int g = j + 1; g <= kNumJoints; ++g) {
      sum += length_[static_cast<std::size_t>(g - 1)];
      reach_[static_cast<std::size_t>(j)][static_cast<std::size_t>(g)] = sum;
    }
  }
  // Column j of J_h = [z_j x (p_T - o_j) / L; z_j]. Its rate in joint k: for k < j, z_k x z_j (<= 1)
  // and z_k x (p_T - o_j) (<= reach(j, T)), so <= hypot(2 reach(j, T) / L, 1); for k >= j, z_j x
  // z_k x (p_T - o_k) / L (<= reach(k, T) / L).
  double lipschitz2 = 0.0;
  for (int k = kA1; k <= kA6; ++k) {
    double b2 = 0.0;
    for (int j = kA1; j <= kA6; ++j) {
      b2 += j > k ? sq(2.0 * reach_[static_cast<std::size_t>(j)][kNumJoints] / L) + 1.0
                  : sq(reach_[static_cast<std::size_t>(k)][kNumJoints] / L);
    }
    jacobian_rate_[static_cast<std::size_t>(k - kA1)] = std::sqrt(b2) * (1.0 + kRel);
    lipschitz2 += b2;
  }
  jacobian_lipschitz_ = std::sqrt(lipschitz2) * (1.0 + kRel);
  KinematicsData data;
  forward_kinematics(wc, data, wc.home());
  home_branch_ = branch_of(data);
  enabled_ = true;
}

// Frame g's axes turn by at most the sum of the arm joints' moves before it, and its origin moves by at
// most sum over those joints k of |dq_k| reach(k, g) = sum over the links m before g of length(m) times
// the turn of frame m + 1 (the same sum, by links).
MidpointCertificate::FrameMoves MidpointCertificate::frame_moves(const ArmMoves& a) const {
  FrameMoves f;
  for (int g = kA1; g < kNumJoints; ++g) {
    const auto i = static_cast<std::size_t>(g);
    f.turn[i + 1] = f.turn[i] + (g <= kA6 ? a[i - kA1] : 0.0);
    f.move[i + 1] = f.move[i] + length_[i] * f.turn[i + 1];
  }
  return f;
}

// Every value whose sign makes the branch keeps it while the arm joints move by at most a: for a
// product of vectors of lengths |u_i| moving by at most du_i, the value moves by at most
// prod(|u_i| + du_i) - prod |u_i|. The table and the track move the arm rigidly and change none of them.
bool MidpointCertificate::branch_holds(const FrameMoves& f, const BranchGeometry& g) {
  const auto keeps = [](double value, double bound, double scale) {
    return std::abs(value) > bound * (1.0 + kRel) + kAbs * (1.0 + scale);
  };
  const double move_S = f.move[kA2];
  const double move_E = f.move[kA3];
  const double move_W = f.move[kA5];
  const double move_T = f.move[kNumJoints];
  // The A1 axis and its origin do not move with the arm; a radial offset moves at most as its point.
  const double uS = g.u_S.norm(), wS = g.w_S.norm();
  if (!keeps(g.shoulder(), (uS + move_S) * (wS + move_W) - uS * wS, uS * wS)) return false;
  const double uE = g.u_E.norm(), wE = g.w_E.norm();
  const double elbow = (uE + move_E + move_S) * (wE + move_W + move_S) * (1.0 + f.turn[kA2]) - uE * wE;
  if (!keeps(g.elbow(), elbow, uE * wE)) return false;
  const double wrist = (1.0 + f.turn[kA4]) * (1.0 + f.turn[kA5]) * (1.0 + f.turn[kA6]) - 1.0;
  if (!keeps(g.wrist(), wrist, 1.0)) return false;
  const double uT = g.u_T.norm();
  return keeps(g.spindle(), (uT + move_W + move_T) * (1.0 + f.turn[kNumJoints]) - uT, uT);
}

// How far the midpoint's frames can be from the end's: along the straight joint-space segment from q1
// to the midpoint posture, a point P of frame g moves at |dP/du| <= |dE2| |P| + |dE1| + sum over the
// arm joints k before g of |dq_k| (reach(k, g) + |p|) (+ the spin's for the TCP frame), with |P| <=
// |P(q1)| + the move itself: the move is at most (|dE2| |P(q1)| + the rest) / (1 - |dE2|). |P(q1)| is
// at most |p| + the distance of frame g's origin from B's: that of frame 1 (the table's link), or of
// the A1 frame plus reach(A1, g).
CollisionChecker::FrameMotion MidpointCertificate::frame_motion(const MidpointCase& c, const FrameMoves& f) const {
  const double dE2 = std::abs(c.table - c.q1[kTable]);
  const double dE1 = std::abs(c.track - c.q1[kTrack]);
  const double dspin = std::abs(c.q0[kSpin] - c.q1[kSpin]);
  const double scale = (1.0 + kRel) / (1.0 - dE2);
  const double o_A1 = c.end.X_BF[kA1].translation().norm();
  CollisionChecker::FrameMotion m;
  m.t[1] = dE2 * c.end.X_BF[1].translation().norm() * scale + kAbs;
  m.r[1] = dE2 * scale;
  for (int g = kA1; g <= kNumJoints; ++g) {
    const auto i = static_cast<std::size_t>(g);
    double t = dE2 * (o_A1 + reach_[kA1][i]) + dE1 + f.move[i];
    double r = dE2 + f.turn[i];
    if (g > kSpin) {
      t += dspin * length_[kSpin];
      r += dspin;
    }
    m.t[i] = t * scale + kAbs;
    m.r[i] = r * scale;
  }
  return m;
}

bool MidpointCertificate::passes(const MidpointCase& c, const CollisionChecker* collision, double* end_bound) const {
  if (end_bound != nullptr) *end_bound = std::numeric_limits<double>::quiet_NaN();
  if (!enabled_ || !(c.s_min > 0.0) || !(c.s_max >= c.s_min)) return false;
  if (branch_of(c.geometry) != home_branch_) return false;  // the closed form solves on HOME's branch alone
  const double L = wc_.characteristic_length();
  const double s_lo1 = c.s_min * (1.0 - 1e-8);  // the kernel's eigenvalues are within 1e-10 of J_h's
  const double s_hi1 = c.s_max * (1.0 + 1e-8);
  // The target path from the end back to the midpoint: the TCP on the straight line, the orientation
  // about the fixed axis of R_mid R_end^T (angle phi < pi / 2), E2 and E1 linearly.
  const Eigen::Vector3d dp = c.X_mid.translation() - c.X_end.translation();
  const Eigen::Matrix3d M = c.X_mid.linear() * c.X_end.linear().transpose();
  if (!(M.trace() > 1.0 + 1e-6)) return false;
  const Eigen::Vector3d w = 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
  const double phi = kHalfPi * (w.norm() * (1.0 + kRel) + 1e-15);  // |w| = sin(phi) >= phi / (pi / 2)
  const double dE2 = c.table - c.q1[kTable];
  const double dE1 = c.track - c.q1[kTrack];
  if (!(std::abs(dE2) < 0.5) || !std::isfinite(dE1)) return false;
  // W: the twist the arm's joints must make, J_h dA/ds = W(s); W(0) below, |W(s) - W(0)| <= eps_W.
  Twist col_E2 = c.end.J.col(kTable);
  Twist col_E1 = c.end.J.col(kTrack);
  col_E2.head<3>() /= L;
  col_E1.head<3>() /= L;
  Twist W;
  W.head<3>() = dp / L;
  W.tail<3>() = w;
  W -= col_E2 * dE2 + col_E1 * dE1;
  const double norm_W = W.norm();
  if (!std::isfinite(norm_W)) return false;
  const double eps_W =
      (dp.norm() * std::abs(dE2) + std::abs(dE2) * std::abs(dE1)) / L + phi * phi * phi / 6.0 + 1e-12 * (1.0 + norm_W);
  // The joint-space midpoint predicts J_h^-1 W(0) to second order; r bounds how far it is.
  const Eigen::Matrix<double, kNumArmJoints, 1> delta = 0.5 * (c.q0 - c.q1).segment<kNumArmJoints>(kFirstArmJoint);
  Twist Jdelta = c.end.J.middleCols<kNumArmJoints>(kFirstArmJoint) * delta;
  Jdelta.head<3>() /= L;
  const double norm_delta = delta.norm();
  const double r = (Jdelta - W).norm() * (1.0 + kRel) + 1e-13 * (s_hi1 * norm_delta + norm_W) + 1e-300;
  // Continuation: while |A(s) - A1| <= rho, s_min(J_h) >= s_lo (Weyl) and
  // |dA/ds - J1^-1 W(0)| <= e; rho is consistent when eta + e < rho.
  const double eta = norm_delta + r / s_lo1;
  const double rho = 2.0 * eta + 2.0 * eps_W / s_lo1 + 1e-12;
  const double s_lo = s_lo1 - jacobian_lipschitz_ * rho;
  if (!(s_lo > 0.5 * s_lo1)) return false;
  const double s_hi = s_hi1 + jacobian_lipschitz_ * rho;
  const double e = (eps_W + (jacobian_lipschitz_ * rho + std::abs(dE2) * s_hi) * eta) / s_lo * (1.0 + kRel);
  if (!(eta + e < rho)) return false;
  // The midpoint's arm joints are within R of A1 + delta (1e-9: the closed form's and nearest_turns'
  // rounding), and every joint of the path within a[k] of A1.
  const double R = r / s_lo1 + e + 1e-9;
  ArmMoves a{};
  double dJ = 0.0;
  for (int k = 0; k < kNumArmJoints; ++k) {
    const int j = kFirstArmJoint + k;
    const auto i = static_cast<std::size_t>(k);
    a[i] = std::abs(delta[k]) + R;
    const double mid = c.q1[j] + delta[k];
    if (!(mid - R >= wc_.lower()[j] && mid + R <= wc_.upper()[j])) return false;
    if (!(c.q1[j] - kAbs >= wc_.lower()[j] && c.q1[j] + kAbs <= wc_.upper()[j])) return false;
    // |A_mid - q0| and |q1 - A_mid| are both within |delta| + R
    if (!(a[i] + kAbs < max_step_)) return false;
    dJ += a[i] * jacobian_rate_[i];
  }
  // Not singular, with a factor 2 to spare: the closed form is well conditioned there.
  const double lo = s_lo1 - dJ * (1.0 + kRel);
  const double hi = s_hi1 + dJ * (1.0 + kRel);
  if (!(lo > 0.0) || !(lo >= 2.0 * threshold_ * hi)) return false;
  const FrameMoves f = frame_moves(a);
  if (!branch_holds(f, c.geometry)) return false;
  return collision == nullptr || collision->clearance_bound(c.end, frame_motion(c, f), end_bound) > 1e-6;
}

}  // namespace millcell
