// The time KUKA's controller plans a cutting LIN in: translation or orientation leads (docs/TRACKING.md
// "Orientation speed").
//
// KSS moves a CP motion so that at any moment at least one of its components, the translation at
// $VEL.CP, the swivel of the tool direction at $VEL.ORI1 or the rotation about it at $VEL.ORI2, runs at
// its programmed velocity, the others adapted phase-synchronously (KUKA, Expert Programming KSS 5.2,
// "CP motions"). A LIN that turns the tool far over a short path is therefore slower than $VEL.CP.
#pragma once

#include <Eigen/Dense>

namespace millcell {

/// A frame's turn split about a direction: swivel (the direction's own turn) and rotation about it [deg].
struct OrientationChange {
  double swivel = 0.0;
  double rotation = 0.0;
};

/// The turn from R0 to R1 (frames in one base) about their column `direction` (0 x, 1 y, 2 z): the
/// swing-twist split of R0^T R1.
OrientationChange orientation_change(const Eigen::Matrix3d& R0, const Eigen::Matrix3d& R1, int direction);

/// The least time [s] any controller tool direction and any rotation about the tool axis leave a CP
/// motion that turns the tool axis from z0 to z1 (unit vectors), at `ori_deg_s` for both swivel and
/// rotation: a turn of angle phi splits so that the larger part is at least 2 acos(sqrt(cos(phi / 2))),
/// and phi is at least the angle between z0 and z1.
double orientation_seconds_bound(const Eigen::Vector3d& z0, const Eigen::Vector3d& z1, double ori_deg_s);

/// A cutting motion's time: the longer of path / feed and orientation_seconds_bound (feed > 0, mm/s); 0
/// (not known: no speed criterion, as for a rapid) when the tip does not move (a turn at one point).
double cutting_seconds(double path_mm, double feed_mm_s, const Eigen::Vector3d& z0, const Eigen::Vector3d& z1,
                       double ori_deg_s);

}  // namespace millcell
