// millcell's one convention for frames, units and joint order. Every other file follows this page.
//
// Frames (Drake's monogram notation: X_AB is the pose of frame B in frame A, p_AoBo_A the position of
// Bo from Ao expressed in A, R_AB a rotation):
//   B   the table frame {B}: centre of the rotary table, z up, origin on the table surface. The whole
//       kinematic chain starts here: the table is regarded as fixed and the robot "moves around it"
//       (METHOD.md section 1). Every target, every pose and every Jacobian is expressed in B.
//   Fi  the standard Denavit-Hartenberg frame after link i (i = 1..8); F0 = B.
//   T   the tool-centre point frame (after the virtual spin link): origin at the tool tip, z from the
//       tip up the tool toward the spindle, i.e. the CAM tool axis (i, j, k).
//   P   the CAM part frame (NX's MCS), placed in B by the workcell file's [part] frame.
//
// Standard DH (not modified): A_i = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i).
//
// Joint order: chain order from B to T, q = [theta_m, d_2, theta_1 .. theta_6, theta_7]
//   index 0 = rotary table (controller axis E2), 1 = linear track (E1), 2..7 = arm A1..A6,
//   8 = virtual tool spin. (The table comes first because the chain starts at the table.)
//
// Units: inside the library, mm and rad (as the paper's Table 1); joint values "in DH units" are rad for
// revolute joints and mm for the prismatic track. Degrees appear only where KRL or a user sees them:
// controller axis values (deg for rotary axes, mm for linear), KUKA A, B, C angles in files and KRL.
//
// Twists and Jacobian rows: linear then angular, [vx vy vz wx wy wz] (mm/s and rad/s per unit joint
// rate), reference point at the TCP, expressed in B (as Orocos KDL's ChainJntToJacSolver).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace millcell {

/// Number of joints of the workcell chain: table, track, six arm axes, virtual spin.
inline constexpr int kNumJoints = 9;
/// Number of arm joints (KUKA A1..A6), indices kFirstArmJoint .. kFirstArmJoint + 5.
inline constexpr int kNumArmJoints = 6;
inline constexpr int kFirstArmJoint = 2;

/// Joint indices in chain order.
enum JointIndex : int { kTable = 0, kTrack = 1, kA1 = 2, kA2, kA3, kA4, kA5, kA6, kSpin = 8 };

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;     ///< q in DH units, chain order.
using Jacobian = Eigen::Matrix<double, 6, kNumJoints>;        ///< TCP geometric Jacobian in B, [v; w].
using ArmJacobian = Eigen::Matrix<double, 6, kNumArmJoints>;  ///< columns A1..A6 of the TCP Jacobian.
using Twist = Eigen::Matrix<double, 6, 1>;                    ///< [v; w].
using Pose = Eigen::Isometry3d;                               ///< rigid transform X_AB, mm.

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg_from_rad(double rad) { return rad * (180.0 / kPi); }
inline constexpr double rad_from_deg(double deg) { return deg * (kPi / 180.0); }
/// std::remainder(x, 2 pi), bit for bit, without the call where that is x itself (|x| <= pi: the nearest
/// multiple of 2 pi is 0, a tie going to the even one).
inline double remainder_2pi(double x) { return std::abs(x) <= kPi ? x : std::remainder(x, 2.0 * kPi); }

}  // namespace millcell
