// The workcell model: an immutable description of the redundant cell (DH chain, controller axis
// mapping, limits, HOME, characteristic length, part placement). Built once (usually by
// load_workcell), then shared read-only by every algorithm; scratch lives in the algorithms' own
// workspaces (Pinocchio's Model/Data split). Frames, units and joint order: conventions.hpp.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "millcell/core/conventions.hpp"

namespace millcell {

enum class JointKind { kRevolute, kPrismatic, kVirtual };

/// "revolute", "prismatic", "virtual".
std::string_view to_string(JointKind kind);

/// One standard-DH link: A = Rz(theta + q) * Tz(d) * Tx(a) * Rx(alpha) for a revolute or virtual joint,
/// Rz(theta) * Tz(d + q) * Tx(a) * Rx(alpha) for a prismatic one.
struct Link {
  std::string name;
  double alpha = 0.0;  ///< [rad]
  double a = 0.0;      ///< [mm]
  double theta = 0.0;  ///< constant part [rad]
  double d = 0.0;      ///< constant part [mm]
  JointKind joint = JointKind::kRevolute;
  std::string axis;  ///< controller axis name: "E2", "E1", "A1".."A6", "spin"
  /// controller value = sign * (joint value in controller units) + offset;
  /// controller units: deg for rotary axes, mm for linear ones.
  double sign = 1.0;
  double offset = 0.0;
  double min = 0.0;  ///< controller units; -inf for the virtual joint
  double max = 0.0;  ///< controller units; +inf for the virtual joint
};

/// The KUKA controller generation (docs/KRL.md): selects the EK form and the program size limits.
enum class ControllerGeneration { kKrc4, kKrc2 };
/// "krc4" or "krc2".
const char* to_string(ControllerGeneration generation);

/// What the workcell file says about the controller. Each is optional in the file (tracking alone needs
/// none); the KRL post requires every one (KrlProgram names the missing key).
struct ControllerModel {
  std::optional<ControllerGeneration> generation;  ///< `controller = "krc4" | "krc2"`
  std::optional<Pose> X_WFl;  ///< `flange_frame`: the controller's flange frame in the DH wrist frame [mm]
  /// `[axis_limits] velocity` and `acceleration`: controller units per s (s^2): deg for rotary axes, mm
  /// for the track; chain order, the spin's entry unused (infinite). Every value > 0.
  std::optional<JointVector> max_velocity;
  std::optional<JointVector> max_acceleration;
  /// `[axis_limits] orientation`: the CP orientation velocity the post programs as $VEL.ORI1 (swivel)
  /// and $VEL.ORI2 (rotation) [deg/s], > 0; KSS plans a LIN no faster than it (docs/TRACKING.md
  /// "Orientation speed"). 200: KUKA's stock DEF_VEL_ORI1/2, which BAS(#INITMOV) sets.
  double orientation_velocity = 200.0;
};

class Workcell {
 public:
  /// Checks the chain's shape (table E2, track E1, A1..A6, spin, in that order), finite numbers,
  /// sign = +-1, min < max, HOME within limits. Throws InputError naming `source` and the link.
  Workcell(std::array<Link, kNumJoints> links, JointVector home_axes, double characteristic_length, Pose X_BP,
           std::string source = "<workcell>");

  const std::array<Link, kNumJoints>& links() const { return links_; }
  const Link& link(int i) const { return links_[static_cast<std::size_t>(i)]; }

  /// HOME posture in DH units.
  const JointVector& home() const { return home_; }
  /// Characteristic length [mm] that homogenises Jacobians (linear rows divided by it).
  double characteristic_length() const { return characteristic_length_; }
  /// Pose of the CAM part frame (MCS) in B.
  const Pose& X_BP() const { return X_BP_; }
  /// The controller keys of the workcell file.
  const ControllerModel& controller() const { return controller_; }
  /// Sets them (the file reader does, after the chain is checked). Throws InputError for a limit <= 0.
  void set_controller(ControllerModel controller);
  /// Where the model came from (file path), for messages.
  const std::string& source() const { return source_; }

  /// Joint limits in DH units (the virtual spin: -inf, +inf). For a negative sign the controller
  /// range maps reversed, so lower() <= upper() always holds.
  const JointVector& lower() const { return lower_; }
  const JointVector& upper() const { return upper_; }

  /// Controller axis values (deg / mm) of DH joint values, chain order.
  JointVector axes_from_joints(const JointVector& q) const;
  /// DH joint values of controller axis values, chain order.
  JointVector joints_from_axes(const JointVector& axes) const;

  /// Index of the joint driven by controller axis `axis` ("E1", "A3", "spin", ...); -1 if none.
  int index_of_axis(std::string_view axis) const;

  /// cos and sin of link i's alpha, computed once (the kinematics' hot path needs them per link).
  double cos_alpha(int i) const { return cos_alpha_[i]; }
  double sin_alpha(int i) const { return sin_alpha_[i]; }
  /// cos and sin of link i's theta at joint value 0 (theta itself for a prismatic joint, theta + 0 for
  /// a revolute one), as the kinematics' sincos computes them: constant for the track and the spin free
  /// frames.
  double cos_theta0(int i) const { return cos_theta0_[i]; }
  double sin_theta0(int i) const { return sin_theta0_[i]; }

 private:
  std::array<Link, kNumJoints> links_;
  JointVector home_;
  double characteristic_length_;
  Pose X_BP_;
  ControllerModel controller_;
  std::string source_;
  JointVector lower_;
  JointVector upper_;
  JointVector cos_alpha_;
  JointVector sin_alpha_;
  JointVector cos_theta0_;
  JointVector sin_theta0_;
};

/// The controller axis expected at each chain position.
inline constexpr std::array<const char*, kNumJoints> kAxisNames = {"E2", "E1", "A1", "A2",  "A3",
                                                                   "A4", "A5", "A6", "spin"};

}  // namespace millcell
