// ArmIk: the inverse kinematics of the 6R arm alone (A1..A6) for a frame F rigidly attached to link 8,
// with the table (E2) and the track (E1) given: one interface, one result type, two solvers (as Orocos
// KDL's ChainIkSolverPos family): the closed form on the tracker's branch (the TCP with the spin at 0;
// the start search and the controller's interpolation check) and a damped Newton for any frame on link 8
// (the calibration's laser). Neither checks collisions; the closed form does not check the limits.
#pragma once

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"

namespace millcell {

enum class [[nodiscard]] ArmIkStatus{
    kOk,
    kOutOfReach,    ///< the wrist centre is beyond the stretched or inside the folded arm (closed form)
    kUnsupported,   ///< the arm has not the closed form's geometry (closed form)
    kNotConverged,  ///< the iteration did not meet the pose (numeric)
    kJointLimit,    ///< the solution is outside an A1..A6 limit (numeric)
    kWrongBranch,   ///< the solution is on another configuration branch than HOME's (numeric)
};
const char* to_string(ArmIkStatus status);

struct ArmIkResult {
  ArmIkStatus status = ArmIkStatus::kOk;
  /// DH units: A1..A6 solved, E2/E1 as given, the spin at 0, other values as `near`.
  JointVector q = JointVector::Zero();
  /// kOutOfReach: the wrist centre is that far beyond the stretched arm [mm] (< 0: inside the folded
  /// arm's reach, by -reach_excess); 0 otherwise.
  double reach_excess = 0.0;
  double position_error = 0.0;     ///< [mm] (numeric)
  double orientation_error = 0.0;  ///< [rad] (numeric)
  int iterations = 0;              ///< (numeric)
  int joint = -1;                  ///< kJointLimit: the joint index
  bool ok() const { return status == ArmIkStatus::kOk; }
};

/// The TCP frame with tool tip p and unit tool axis z at tool roll `roll` [rad] about z, measured from
/// a zero that depends on z alone (the start search's roll).
Pose tcp_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& z, double roll);
/// The roll of frame X about its z axis in tcp_frame's measure.
double tcp_roll(const Pose& X);

/// The interface of both solvers.
class ArmIk {
 public:
  virtual ~ArmIk() = default;
  /// X_BF: the wanted pose of the solver's frame in B; q_table, q_track in DH units; `near`: the
  /// posture to stay near (the closed form's turns of each joint; the numeric solver starts from HOME).
  [[nodiscard]] virtual ArmIkResult solve(const Pose& X_BF, double q_table, double q_track,
                                          const JointVector& near) = 0;
};

/// The closed form for the TCP frame with the spin at 0 (spherical wrist, KUKA-like DH: supported()),
/// on HOME's branch (the shoulder, elbow and wrist signs that give back HOME from HOME's tool pose).
/// Each joint the turn nearest `near` within its limits, if any.
class ClosedFormArmIk final : public ArmIk {
 public:
  explicit ClosedFormArmIk(const Workcell& wc);
  ClosedFormArmIk(Workcell&&) = delete;  ///< it keeps a reference: a temporary would dangle
  /// Whether the workcell's arm has the closed form's geometry (else solve() says kUnsupported).
  bool supported() const { return supported_; }
  [[nodiscard]] ArmIkResult solve(const Pose& X_BT, double q_table, double q_track, const JointVector& near) override;
  /// After a solve() whose result is ok(): the frames
  /// X_BF[0 .. kA4] of forward_kinematics of the result, bit for bit (they depend on E2, E1 and A1..A3
  /// alone), for a caller that needs the whole chain of it.
  const KinematicsData& frames() const { return data_; }

 private:
  ArmIkResult solve_on_branch(const Pose& X_BT, double q_table, double q_track, const JointVector& near);

  const Workcell& wc_;
  KinematicsData data_;
  bool supported_ = false;  // the DH parameters have the closed form's shape, and a sign choice gives HOME
  int shoulder_ = 1;        // sign choices that give HOME's branch
  int elbow_ = 1;
  int wrist_ = 1;
  double beta_ = 0.0;  // forearm angle offset
  double l3_ = 0.0;    // forearm length (A3 to the wrist centre)
  Pose A_spin_inv_;    // the spin link's constant transform, inverted (roll 0)
  // A6's axis in the flange frame, (0, sin, cos) of alpha_6, and Rx(-alpha_6): once per workcell
  Eigen::Vector3d z7_in_8_ = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d Rx_minus_a6_ = Eigen::Matrix3d::Identity();
};

/// Damped Newton on A1..A6 (E1, E2 and the spin fixed) for the pose of a frame S rigidly attached to
/// link 8 (X_8S), from HOME's arm axes (A1 turned toward the target), accepted only on HOME's
/// configuration branch (Branch::same_arm, kinematics.hpp) and within limits.
class NumericArmIk final : public ArmIk {
 public:
  NumericArmIk(const Workcell& wc, const Pose& X_8S);
  NumericArmIk(Workcell&&, const Pose&) = delete;  ///< it keeps a reference: a temporary would dangle
  /// X_BS: wanted pose of S in B; `near` is not used (the iteration starts from HOME).
  [[nodiscard]] ArmIkResult solve(const Pose& X_BS, double q_table, double q_track, const JointVector& near) override;
  /// The same, near HOME.
  [[nodiscard]] ArmIkResult solve(const Pose& X_BS, double q_table, double q_track) {
    return solve(X_BS, q_table, q_track, wc_.home());
  }
  const Workcell& workcell() const { return wc_; }

 private:
  const Workcell& wc_;
  Pose X_8S_;
  Branch home_branch_;
  KinematicsData data_;
};

}  // namespace millcell
