// KUKA A, B, C angles (Z-Y-X Euler: R = Rz(A) * Ry(B) * Rx(C)) <-> rotation matrices (KRL.md).
#pragma once

#include <array>

#include "millcell/core/conventions.hpp"

namespace millcell {

/// Rotation R = Rz(a) * Ry(b) * Rx(c); angles [rad].
Eigen::Matrix3d rotation_from_abc(double a, double b, double c);

/// KUKA A, B, C [rad] of a rotation, each in (-pi, pi]. B = atan2(-r20, hypot(r00, r10)),
/// C = atan2(r21, r22), and A from R Rx(C)^T so that the three always reproduce R, near gimbal lock too.
/// At gimbal lock (cos B below `lock_tol`) C = 0 and A carries the whole rotation about z:
/// A = atan2(-r12, r11) for B = -pi/2, A = atan2(r12, r11) for B = +pi/2 (KRL.md).
Eigen::Vector3d abc_from_rotation(const Eigen::Matrix3d& R, double lock_tol = 1e-12);

/// Pose from {X, Y, Z [mm], A, B, C [deg]} as written in KRL and in millcell's files.
Pose pose_from_xyzabc_deg(const std::array<double, 6>& xyzabc);

/// {X, Y, Z [mm], A, B, C [deg]} of a pose, angles in (-180, 180].
std::array<double, 6> xyzabc_deg_from_pose(const Pose& X);

/// An upper bound on the angle between the orientations of two such poses [deg], without trigonometry:
/// the sum of the changes of A, B and C (each the nearest turn), since the angle of a product of rotations
/// is at most the sum of theirs. A swivel of any direction and a twist about it are each at most that angle.
double turn_bound_deg(const std::array<double, 6>& xyzabc0, const std::array<double, 6>& xyzabc1);

}  // namespace millcell
