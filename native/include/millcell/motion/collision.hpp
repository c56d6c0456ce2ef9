// Collision check of the arm against the table and the part: the arm's links, flange and spindle as
// capsules (a segment fixed in a link's DH frame, swept by a sphere), against the table-top plane, the
// table disk and the part's bounding box, all fixed in the table frame {B} (conventions.hpp: the robot
// moves around the table). The capsules and the table come from the workcell file's [[collision]] and
// [table] tables (schema and the KR15/2 defaults: examples/workcells/idf_upv_kr15_2.toml); a file
// without them gets default_collision_model(). Distances are signed: < 0 is a penetration [mm].
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"

namespace millcell {

/// One capsule: the segment from `a` to `b` (in the DH frame after link `link`, mm) and its radius.
struct Capsule {
  std::string name;  ///< what it is ("flange", "spindle", "upper arm (A2)")
  int link = kA1;    ///< chain index of the link whose frame carries it (kA1 .. kSpin)
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< [mm]
  bool plane = true;    ///< also checked against the table-top plane (not only the disk and the part)
};

/// The obstacles, fixed in {B}.
struct CollisionScene {
  double table_radius = 500.0;    ///< the table disk: top at z = 0, centre on the E2 axis [mm]
  double table_thickness = 80.0;  ///< it reaches down to z = -thickness [mm]
  bool has_part_box = false;
  Pose X_BP = Pose::Identity();                       ///< the frame the part box is aligned with (the part frame)
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero();  ///< part box corners in that frame [mm]
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
};

/// Capsules a workcell file may define: the check tests every one at every point and sample, so the
/// post's time grows with their number (100,000 made a post 437 times slower).
inline constexpr std::size_t kMaxCapsules = 1000;

struct CollisionModel {
  std::vector<Capsule> capsules;
  CollisionScene scene;
  bool defaults = false;  ///< true: the workcell file has no [[collision]] table, the built-in defaults apply
  std::string source;     ///< the file, or "built-in KR15/2 defaults"
  /// true: CollisionChecker::check and check_frames give every posture's exact clearance (a trace or a
  /// report shows them). false: only whether it collides is wanted, so where clearance_bound() proves it
  /// clear they return that lower bound (capsule -1) without computing any distance; a colliding
  /// posture always gets its exact clearance.
  bool exact_clearances = true;
};

/// What each obstacle is called in messages and reports.
enum class Obstacle { kNone = -1, kTablePlane = 0, kTableDisk = 1, kPartBox = 2 };
const char* to_string(Obstacle obstacle);

/// The endpoints of link `link`'s DH segments in its own frame (after the link): the d part from the
/// previous frame's origin along its z axis, then the a part along x to this frame's origin.
/// Returns {start, knee, end}; for a prismatic link the d part is taken at joint value 0.
std::array<Eigen::Vector3d, 3> dh_segment_points(const Workcell& wc, int link);

/// The built-in model for the KR15/2 of the example cell, placed on `wc`'s DH geometry: base column and
/// shoulder (A1, not checked against the plane: it stands beside the table), upper arm (A2), elbow (A3)
/// and forearm (A4) (also checked against the plane), wrist (A5), flange and spindle holder (A6), tool
/// holder and spindle (along the tool axis, above the tool; the tool itself cuts and is not checked).
CollisionModel default_collision_model(const Workcell& wc);

/// The smallest clearance of one posture, and between what.
struct Clearance {
  double distance = 0.0;  ///< signed [mm]; < 0: in collision
  int capsule = -1;       ///< index into CollisionModel::capsules
  Obstacle obstacle = Obstacle::kNone;
};

/// Signed distances of a segment swept by a sphere of radius r (a capsule in {B}) to each obstacle.
double capsule_plane_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r);
double capsule_disk_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double radius,
                             double thickness);
/// Box axis-aligned in the frame of the segment's coordinates (transform the segment first).
double capsule_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                            const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max);

/// The clearance along a PTP motion: the first colliding posture's, or the smallest one's.
struct SweepClearance {
  Clearance clearance;  ///< distance < 0: the motion collides there
  double s = 0.0;       ///< where, as a fraction of the motion
  int samples = 0;      ///< postures checked
};

/// "spindle holder in the table disk by 2.0 mm at s = 0.179 of the motion (a PTP moves every axis ...)".
std::string ptp_collision_text(const SweepClearance& c, const CollisionModel& model);

/// More than the golden-section search's error on a capsule's distance (1e-6 of a segment up to 1 m) and
/// rounding: the margin of every clearance CollisionChecker::clearance_bound proves [mm].
inline constexpr double kClearMargin = 1.0;

/// Checks postures against the model; owns its kinematics scratch (one per thread).
class CollisionChecker {
 public:
  CollisionChecker(const Workcell& wc, CollisionModel model);
  CollisionChecker(const Workcell&& wc, CollisionModel model) = delete;  ///< it keeps a reference to wc

  /// The smallest clearance of posture q (DH units) over every capsule and obstacle; `colliding` (if
  /// given) receives the indices of every capsule with a negative distance. With the model's
  /// exact_clearances false, a lower bound where that proves q clear (see there).
  Clearance check(const JointVector& q, std::vector<int>* colliding = nullptr);
  /// The motion from `from` to `to` (DH units) as a KUKA PTP moves it: every axis at once, linearly in
  /// axis space. Between the ends (each checked as a point of its own), conservative advancement: from
  /// each checked posture the next is as far along as no point of the arm can move more than that
  /// posture's clearance (at least `min_step` mm), every point's speed bounded by the joints' moves
  /// times `lever()`. In the first colliding stretch it goes on in `min_step`s to its deepest posture,
  /// which it returns, and stops.
  SweepClearance check_ptp(const JointVector& from, const JointVector& to, double min_step = 2.0);
  /// A bound on any capsule point's distance from any joint axis [mm]: the chain's lengths, the track's
  /// travel and the capsules' own extent.
  double lever() const { return lever_; }
  /// A bound on how far any point of any capsule is from where it was when the arm goes from posture `a`
  /// to posture `b` (DH units) [mm]: each revolute joint's turn times lever(), plus the track's travel.
  /// Clearances are 1-Lipschitz in the capsules' points, so clearance(b) >= clearance(a) - this.
  double motion_bound(const JointVector& a, const JointVector& b) const;
  /// A lower bound on the clearance of the posture whose frames `data` holds: the clearance of the last
  /// posture checked exactly minus how far any capsule point has moved since (a capsule's points move
  /// affinely with its frame, so at most as far as its two end points) minus kClearMargin; -infinity
  /// before any exact check. > 0 proves the posture clear.
  double clearance_bound(const KinematicsData& data) const;
  /// How far each frame X_BF[g] of `data` may be from the frame of a posture the caller does not compute:
  /// its points p within t[g] + r[g] |p| of where `data` has them [mm, rad].
  struct FrameMotion {
    std::array<double, kNumJoints + 1> t{};
    std::array<double, kNumJoints + 1> r{};
  };
  /// A lower bound on what clearance_bound() gives for any posture whose frames are within `motion` of
  /// those of `data` (the bound's rounding apart, far below kClearMargin); -infinity before any exact check.
  /// With `at_data`, also clearance_bound(data), bit for bit, from the same pass over the points.
  double clearance_bound(const KinematicsData& data, const FrameMotion& motion, double* at_data = nullptr) const;
  /// The same for frames already computed (data.X_BF filled by forward_kinematics). `known_bound`:
  /// clearance_bound(data) if the caller has it for these frames and the anchor since (NaN: computed here).
  Clearance check_frames(const KinematicsData& data, std::vector<int>* colliding = nullptr,
                         double known_bound = std::numeric_limits<double>::quiet_NaN());

  const CollisionModel& model() const { return model_; }
  void set_part_box(const Pose& X_BP, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max);

 private:
  double capsule_distance(const Capsule& c, const KinematicsData& data, Obstacle& which) const;
  // The smallest clearance over every capsule (the distances computed).
  Clearance distances(const KinematicsData& data, std::vector<int>* colliding) const;
  // check_frames computing the distances (and taking the posture as the anchor of later bounds).
  Clearance exact(const KinematicsData& data, std::vector<int>* colliding);

  // The capsules' end points per frame, each point once (clearance_bound): the frame's origin apart.
  struct FramePoints {
    std::size_t frame = 0;
    bool origin = false;
    std::vector<Eigen::Vector3d> points;
    double extent = 0.0;  // the largest |p|
  };

  const Workcell& wc_;
  CollisionModel model_;
  std::vector<FramePoints> bound_points_;
  Pose X_PB_ = Pose::Identity();  // the part box frame's inverse
  double lever_ = 0.0;
  KinematicsData data_;
  bool has_anchor_ = false;  // the last posture checked exactly: its frames and clearance
  std::array<Pose, kNumJoints + 1> anchor_frames_;
  double anchor_distance_ = 0.0;
};

}  // namespace millcell
