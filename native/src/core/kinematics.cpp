#include "millcell/core/kinematics.hpp"

#include <cmath>

#include <Eigen/SVD>

#include "sincos.hpp"

namespace millcell {
namespace {

// Forced inlining where the compiler has a way to say it (GCC, Clang, MSVC).
#if defined(__GNUC__) || defined(__clang__)
#define MILLCELL_ALWAYS_INLINE [[gnu::always_inline]] inline
#elif defined(_MSC_VER)
#define MILLCELL_ALWAYS_INLINE __forceinline
#else
#define MILLCELL_ALWAYS_INLINE inline
#endif

// One link of the chain: R, p of DH frame i become those of frame i+1 (see forward_kinematics). Always
// inlined: forward kinematics is the hottest function of the tracker and the checks, and a call per link
// costs it a fifth (callgrind, bench_post).
MILLCELL_ALWAYS_INLINE void chain_step(const Workcell& wc, int i, double ct, double st, double d, Eigen::Matrix3d& R,
                                       Eigen::Vector3d& p) {
  const double ca = wc.cos_alpha(i);
  const double sa = wc.sin_alpha(i);
  const Eigen::Vector3d x1 = ct * R.col(0) + st * R.col(1);
  const Eigen::Vector3d y1 = -st * R.col(0) + ct * R.col(1);
  const Eigen::Vector3d z0 = R.col(2);
  p += d * z0 + wc.link(i).a * x1;
  R.col(0) = x1;
  R.col(1) = ca * y1 + sa * z0;
  R.col(2) = -sa * y1 + ca * z0;
}

// Frames X_BF[First + 1 .. Last] of posture q from X_BF[First] (see forward_kinematics): the same
// operations in the same order as the whole chain, so each frame is bit for bit the one it computes.
template <int First, int Last>
void chain(const Workcell& wc, KinematicsData& data, const JointVector& q) {
  // The joint angles' sines and cosines first (independent of each other), then the chain.
  double ct[kNumJoints];
  double st[kNumJoints];
  double d[kNumJoints];
  for (int i = First; i < Last; ++i) {
    const Link& L = wc.link(i);
    if (L.joint == JointKind::kPrismatic) {
      d[i] = L.d + q[i];
      st[i] = wc.sin_theta0(i);  // sincos(L.theta), once per workcell
      ct[i] = wc.cos_theta0(i);
    } else {
      d[i] = L.d;
      detail::sincos(L.theta + q[i], st[i], ct[i]);
    }
  }
  Eigen::Matrix3d R = data.X_BF[First].linear();
  Eigen::Vector3d p = data.X_BF[First].translation();
  for (int i = First; i < Last; ++i) {
    chain_step(wc, i, ct[i], st[i], d[i], R, p);
    Pose& X = data.X_BF[static_cast<std::size_t>(i) + 1];
    X.linear() = R;
    X.translation() = p;
    X.makeAffine();
  }
}

}  // namespace

const Pose& forward_kinematics(const Workcell& wc, KinematicsData& data, const JointVector& q) {
  // X_BF[i+1] = X_BF[i] * Rz(theta) * Tz(d) * Tx(a) * Rx(alpha), multiplied out column by column:
  // with R = R_BF[i] columns (x, y, z), Rz(theta) gives x' = c x + s y, y' = -s x + c y;
  // Rx(alpha) then gives y'' = ca y' + sa z, z'' = -sa y' + ca z; the origin moves by d z + a x'.
  data.X_BF[0].setIdentity();
  chain<0, kNumJoints>(wc, data, q);
  return data.X_BF[kNumJoints];
}

void forward_kinematics_to(const Workcell& wc, KinematicsData& data, const JointVector& q, int last) {
  data.X_BF[0].setIdentity();
  switch (last) {
    case kA1: chain<0, kA1>(wc, data, q); break;
    case kA4: chain<0, kA4>(wc, data, q); break;
    default: chain<0, kNumJoints>(wc, data, q); break;
  }
}

const Pose& forward_kinematics_from(const Workcell& wc, KinematicsData& data, const JointVector& q, int first,
                                    int last) {
  if (first == kA1 && last == kA4) {
    chain<kA1, kA4>(wc, data, q);
  } else if (first == kA4) {
    chain<kA4, kNumJoints>(wc, data, q);
  } else {
    chain<kSpin, kNumJoints>(wc, data, q);
  }
  return data.X_BF[static_cast<std::size_t>(last)];
}

Pose spin_free_tcp_pose(const Workcell& wc, const KinematicsData& data) {
  const Link& L = wc.link(kSpin);
  const bool prismatic = L.joint == JointKind::kPrismatic;
  const double q = 0.0;  // the spin, as physical_tcp_pose sets it
  const Pose& X_spin = data.X_BF[kSpin];
  Eigen::Matrix3d R = X_spin.linear();
  Eigen::Vector3d p = X_spin.translation();
  // sincos(theta + q) at q = 0: the workcell's own
  chain_step(wc, kSpin, wc.cos_theta0(kSpin), wc.sin_theta0(kSpin), prismatic ? L.d + q : L.d, R, p);
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  X.makeAffine();
  return X;
}

const Jacobian& tcp_jacobian(const Workcell& wc, KinematicsData& data, const JointVector& q) {
  forward_kinematics(wc, data, q);
  return jacobian_of_frames(wc, data);
}

const Jacobian& jacobian_of_frames(const Workcell& wc, KinematicsData& data) {
  const Eigen::Vector3d p_BT = data.X_BF[kNumJoints].translation();
  for (int j = 0; j < kNumJoints; ++j) {
    const Pose& X = data.X_BF[static_cast<std::size_t>(j)];
    const Eigen::Vector3d z = X.linear().col(2);
    if (wc.link(j).joint == JointKind::kPrismatic) {
      data.J.col(j).head<3>() = z;
      data.J.col(j).tail<3>().setZero();
    } else {
      data.J.col(j).head<3>() = z.cross(p_BT - X.translation());
      data.J.col(j).tail<3>() = z;
    }
  }
  return data.J;
}

namespace {

template <int Cols>
double inverse_condition(const Eigen::Matrix<double, 6, Cols>& J_h) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, Cols>> svd(J_h);
  const auto& s = svd.singularValues();
  const double s_max = s[0];
  if (!(s_max > 0.0)) return 0.0;
  return s[s.size() - 1] / s_max;
}

// Whether J^T J - t I is positive definite: its Cholesky factorisation (Crout, lower triangle only)
// completes with positive pivots. Written out for the 6 x 6 case: Eigen's general LLT and the full
// product cost the interpolation check twice as much. The rounding differs from Eigen's only in the
// order of the sums, far inside the caller's margin.
bool positive_definite_shifted(const ArmJacobian& J, double t) {
  constexpr int n = kNumArmJoints;
  double l[n][n];
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) l[i][j] = J.col(i).dot(J.col(j));
  }
  for (int k = 0; k < n; ++k) {
    double pivot = l[k][k] - t;
    for (int m = 0; m < k; ++m) pivot -= l[k][m] * l[k][m];
    if (!(pivot > 0.0)) return false;
    const double d = std::sqrt(pivot);
    l[k][k] = d;
    for (int i = k + 1; i < n; ++i) {
      double v = l[i][k];
      for (int m = 0; m < k; ++m) v -= l[i][m] * l[k][m];
      l[i][k] = v / d;
    }
  }
  return true;
}

int sign_of(double x) { return x >= 0.0 ? 1 : -1; }

}  // namespace

double stretch(const Workcell& wc, const KinematicsData& data) {
  const double reach = std::abs(wc.link(kA2).a) + std::hypot(wc.link(kA3).a, wc.link(kA4).d);
  return (data.X_BF[kA4 + 1].translation() - data.X_BF[kA2].translation()).norm() / reach;
}

Branch branch_of(const KinematicsData& data) { return branch_of(data, data.X_BF[kNumJoints]); }

BranchGeometry branch_geometry(const KinematicsData& data, const Pose& X_BT) {
  // Joint j turns about the z axis of X_BF[j]: A1 about X_BF[2], A2 about X_BF[3] (its origin is the
  // shoulder), A3 about X_BF[4] (the elbow), the wrist centre is the origin of X_BF[6] (= X_BF[7]).
  const Eigen::Vector3d o_A1 = data.X_BF[kA1].translation();
  const Eigen::Vector3d z_A1 = data.X_BF[kA1].linear().col(2);
  const Eigen::Vector3d p_S = data.X_BF[kA2].translation();
  const Eigen::Vector3d p_E = data.X_BF[kA3].translation();
  const Eigen::Vector3d p_W = data.X_BF[kA5].translation();
  auto radial = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d v = p - o_A1;
    return Eigen::Vector3d(v - v.dot(z_A1) * z_A1);
  };
  BranchGeometry g;
  g.u_S = radial(p_S);
  g.w_S = radial(p_W);
  g.u_E = p_E - p_S;
  g.w_E = p_W - p_S;
  g.z_E = data.X_BF[kA2].linear().col(2);
  g.z4 = data.X_BF[kA4].linear().col(2);
  g.z5 = data.X_BF[kA5].linear().col(2);
  g.z6 = data.X_BF[kA6].linear().col(2);
  g.u_T = p_W - X_BT.translation();
  g.z_T = X_BT.linear().col(2);
  return g;
}

Branch branch_of(const KinematicsData& data, const Pose& X_BT) { return branch_of(branch_geometry(data, X_BT)); }

Branch branch_of(const BranchGeometry& g) {
  Branch b;
  b.shoulder = sign_of(g.shoulder());
  b.elbow = sign_of(g.elbow());
  b.wrist = sign_of(g.wrist());
  b.spindle = sign_of(g.spindle());
  return b;
}

double inverse_condition_number(const ArmJacobian& J_arm, double L) {
  ArmJacobian J_h = J_arm;
  J_h.topRows<3>() /= L;
  return inverse_condition<kNumArmJoints>(J_h);
}

bool inverse_condition_at_least(const ArmJacobian& J_arm, double L, double threshold) {
  ArmJacobian J_h = J_arm;
  J_h.topRows<3>() /= L;
  // Below 1e-6, (threshold F)^2 drowns in the rounding of J^T J (1e-16 F^2): only the exact value decides.
  if (threshold < 1e-6) return inverse_condition<kNumArmJoints>(J_h) >= threshold;
  // The margin keeps the bound on the safe side of rounding in the product and the factorisation.
  const double t = threshold * threshold * J_h.squaredNorm() * (1.0 + 1e-9);
  if (positive_definite_shifted(J_h, t)) return true;
  return inverse_condition<kNumArmJoints>(J_h) >= threshold;
}

double inverse_condition_number(const Workcell& wc, const Jacobian& J) {
  const double L = wc.characteristic_length();
  Jacobian J_h = J;
  J_h.topRows<3>() /= L;
  for (int j = 0; j < kNumJoints; ++j) {
    if (wc.link(j).joint == JointKind::kPrismatic) J_h.col(j) *= L;
  }
  return inverse_condition<kNumJoints>(J_h);
}

}  // namespace millcell
