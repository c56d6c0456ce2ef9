// Capsules against the table-top plane, the table disk and the part box. Each obstacle is convex, so the
// signed distance of a point to it is a convex function and its minimum along a segment is found by
// golden-section search (exact to 1e-6 of the segment length); capsules whose bounding sphere is farther
// than the best clearance so far are skipped (the signed distance is 1-Lipschitz).
#include "millcell/motion/collision.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "millcell/core/error.hpp"
#include "millcell/core/format.hpp"

namespace millcell {
namespace {

double cylinder_sdf(const Eigen::Vector3d& p, double radius, double thickness) {
  const double dr = std::hypot(p.x(), p.y()) - radius;
  const double dz = std::max(p.z(), -thickness - p.z());
  if (dr <= 0.0 && dz <= 0.0) return std::max(dr, dz);
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
}

double box_sdf(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (p - 0.5 * (lo + hi)).cwiseAbs() - 0.5 * (hi - lo);
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

// Minimum of a convex f(a + t (b - a)) over t in [0, 1].
template <class F>
double segment_minimum(const Eigen::Vector3d& a, const Eigen::Vector3d& b, F f) {
  constexpr double kRatio = 0.6180339887498949;
  const Eigen::Vector3d ab = b - a;
  double lo = 0.0, hi = 1.0;
  double t1 = hi - kRatio * (hi - lo), t2 = lo + kRatio * (hi - lo);
  double f1 = f(a + t1 * ab), f2 = f(a + t2 * ab);
  for (int i = 0; i < 32 && hi - lo > 1e-6; ++i) {
    if (f1 < f2) {
      hi = t2;
      t2 = t1;
      f2 = f1;
      t1 = hi - kRatio * (hi - lo);
      f1 = f(a + t1 * ab);
    } else {
      lo = t1;
      t1 = t2;
      f1 = f2;
      t2 = lo + kRatio * (hi - lo);
      f2 = f(a + t2 * ab);
    }
  }
  return std::min({f1, f2, f(a), f(b)});
}

}  // namespace

const char* to_string(Obstacle obstacle) {
  // Indexed by the obstacles' values (0, 1, 2: collision.hpp); kNone (-1) is none of them.
  static constexpr const char* kNames[] = {"table-top plane", "table disk", "part box"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(Obstacle::kPartBox) + 1);
  const auto i = static_cast<std::size_t>(obstacle);
  return i < std::size(kNames) ? kNames[i] : "nothing";
}

std::array<Eigen::Vector3d, 3> dh_segment_points(const Workcell& wc, int link) {
  const Link& L = wc.link(link);
  // Frame i = frame i-1 * Rz Tz(d) Tx(a) Rx(alpha): in frame i, its origin is 0, the knee (end of the d
  // part) is -a x, and the previous origin is the knee minus d times the previous z, (0, sin, cos) alpha.
  const Eigen::Vector3d knee(-L.a, 0.0, 0.0);
  const Eigen::Vector3d start = knee - L.d * Eigen::Vector3d(0.0, std::sin(L.alpha), std::cos(L.alpha));
  return {start, knee, Eigen::Vector3d::Zero()};
}

CollisionModel default_collision_model(const Workcell& wc) {
  CollisionModel m;
  m.defaults = true;
  m.source = "built-in KR15/2 defaults";
  auto add = [&](const char* name, int link, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, bool plane) {
    m.capsules.push_back(Capsule{name, link, a, b, r, plane});
  };
  auto seg = [&](int link) { return dh_segment_points(wc, link); };
  const auto a1 = seg(kA1), a2 = seg(kA2), a3 = seg(kA3), a4 = seg(kA4), a5 = seg(kA5), a6 = seg(kA6);
  add("base column (A1)", kA1, a1[0], a1[1], 180.0, false);
  add("shoulder (A1)", kA1, a1[1], a1[2], 160.0, false);
  add("upper arm (A2)", kA2, a2[0], a2[2], 110.0, true);
  add("elbow (A3)", kA3, a3[0], a3[2], 110.0, true);
  add("forearm (A4)", kA4, a4[0], a4[2], 90.0, false);
  add("wrist (A5)", kA5, a5[2], a5[2], 90.0, false);
  // A6's d part runs from the wrist centre along the A6 axis to the spindle's reference point (frame 8).
  const Eigen::Vector3d& wrist = a6[0];
  const Eigen::Vector3d& tip = a6[2];
  const double length = (tip - wrist).norm();
  const Eigen::Vector3d flange_end = length > 150.0 ? wrist + (tip - wrist) * (150.0 / length) : tip;
  add("flange", kA6, wrist, flange_end, 80.0, false);
  add("spindle holder", kA6, flange_end, tip, 60.0, false);
  // Along the tool axis (z of frame 8, away from the tip): the tool holder, then the spindle body.
  add("tool holder", kA6, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 80.0), 30.0, false);
  add("spindle", kA6, Eigen::Vector3d(0.0, 0.0, 80.0), Eigen::Vector3d(0.0, 0.0, 380.0), 60.0, false);
  return m;
}

double capsule_plane_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  return std::min(a.z(), b.z()) - r;
}

double capsule_disk_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double radius,
                             double thickness) {
  return segment_minimum(a, b, [&](const Eigen::Vector3d& p) { return cylinder_sdf(p, radius, thickness); }) - r;
}

double capsule_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                            const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max) {
  return segment_minimum(a, b, [&](const Eigen::Vector3d& p) { return box_sdf(p, box_min, box_max); }) - r;
}

CollisionChecker::CollisionChecker(const Workcell& wc, CollisionModel model) : wc_(wc), model_(std::move(model)) {
  if (model_.scene.has_part_box) set_part_box(model_.scene.X_BP, model_.scene.box_min, model_.scene.box_max);
  for (int j = 0; j < kNumJoints; ++j) lever_ += std::abs(wc_.link(j).a) + std::abs(wc_.link(j).d);
  lever_ += std::max(std::abs(wc_.lower()[kTrack]), std::abs(wc_.upper()[kTrack]));
  double reach = 0.0;
  for (const Capsule& c : model_.capsules) reach = std::max({reach, c.a.norm() + c.radius, c.b.norm() + c.radius});
  lever_ += reach;
  for (const Capsule& c : model_.capsules) {
    const std::size_t f = static_cast<std::size_t>(c.link) + 1;
    auto group =
        std::find_if(bound_points_.begin(), bound_points_.end(), [f](const FramePoints& g) { return g.frame == f; });
    if (group == bound_points_.end()) group = bound_points_.insert(bound_points_.end(), FramePoints{f, false, {}});
    for (const Eigen::Vector3d& p : {c.a, c.b}) {
      if (p.isZero(0.0)) {
        group->origin = true;
      } else if (std::find(group->points.begin(), group->points.end(), p) == group->points.end()) {
        group->points.push_back(p);
        group->extent = std::max(group->extent, p.norm());
      }
    }
  }
}

std::string ptp_collision_text(const SweepClearance& c, const CollisionModel& model) {
  const Capsule& worst = model.capsules.at(static_cast<std::size_t>(c.clearance.capsule));
  return worst.name + " in the " + to_string(c.clearance.obstacle) + " by " + format_fixed(-c.clearance.distance, 1) +
         " mm at s = " + format_fixed(c.s, 3) +
         " of the motion (a PTP moves every axis at once, linearly in axis space)";
}

double CollisionChecker::motion_bound(const JointVector& a, const JointVector& b) const {
  const JointVector d = b - a;
  double bound = std::abs(d[kTrack]);
  for (int j = 0; j < kNumJoints; ++j) {
    if (j != kTrack && wc_.link(j).joint == JointKind::kRevolute) bound += std::abs(d[j]) * lever_;
  }
  return bound;
}

SweepClearance CollisionChecker::check_ptp(const JointVector& from, const JointVector& to, double min_step) {
  const JointVector d = to - from;
  // The fastest any point can move per unit of s: the revolute joints' turns at the lever, the track's move.
  const double speed = motion_bound(from, to);
  SweepClearance out;
  out.clearance.distance = std::numeric_limits<double>::infinity();
  if (!(speed > 0.0)) return out;
  min_step = std::max(min_step, 1e-3);
  for (double s = min_step / speed; s < 1.0;) {
    forward_kinematics(wc_, data_, from + s * d);
    const Clearance c = exact(data_, nullptr);
    ++out.samples;
    if (c.distance < out.clearance.distance) {
      out.clearance = c;
      out.s = s;
    }
    // In collision: on in small steps to the deepest posture of this stretch, then stop.
    if (out.clearance.distance < 0.0 && c.distance >= 0.0) break;
    s += std::max(c.distance, min_step) / speed;
  }
  return out;
}

void CollisionChecker::set_part_box(const Pose& X_BP, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max) {
  if (!box_min.allFinite() || !box_max.allFinite() || (box_max - box_min).minCoeff() < 0.0) {
    throw InputError("part box: expected finite corners with min <= max");
  }
  model_.scene.has_part_box = true;
  model_.scene.X_BP = X_BP;
  model_.scene.box_min = box_min;
  model_.scene.box_max = box_max;
  X_PB_ = X_BP.inverse();
}

Clearance CollisionChecker::check(const JointVector& q, std::vector<int>* colliding) {
  forward_kinematics(wc_, data_, q);
  return check_frames(data_, colliding);
}

double CollisionChecker::clearance_bound(const KinematicsData& data) const {
  if (!has_anchor_) return -std::numeric_limits<double>::infinity();
  // The largest squared distance, one square root: sqrt is correctly rounded, hence monotonic, so this is
  // bit for bit the largest of the distances.
  double moved2 = 0.0;
  for (const FramePoints& g : bound_points_) {
    const Pose& X0 = anchor_frames_[g.frame];
    const Pose& X1 = data.X_BF[g.frame];
    // X1 p - X0 p = (R1 - R0) p + (t1 - t0): one product per point, each point once (rounding far below
    // kClearMargin)
    const Eigen::Matrix3d dR = X1.linear() - X0.linear();
    const Eigen::Vector3d dt = X1.translation() - X0.translation();
    if (g.origin) moved2 = std::max(moved2, dt.squaredNorm());
    for (const Eigen::Vector3d& p : g.points) moved2 = std::max(moved2, (dR * p + dt).squaredNorm());
  }
  return anchor_distance_ - std::sqrt(moved2) - kClearMargin;
}

double CollisionChecker::clearance_bound(const KinematicsData& data, const FrameMotion& motion, double* at_data) const {
  if (!has_anchor_) {
    if (at_data != nullptr) *at_data = -std::numeric_limits<double>::infinity();
    return -std::numeric_limits<double>::infinity();
  }
  // Each point of frame g: |X p - X0 p| <= |X1 p - X0 p| + t[g] + r[g] |p| for the posture X near X1.
  // The largest of the squares over every frame is clearance_bound(data)'s (max is exact in any order).
  double moved = 0.0;
  double moved2_all = 0.0;
  for (const FramePoints& g : bound_points_) {
    const Pose& X0 = anchor_frames_[g.frame];
    const Pose& X1 = data.X_BF[g.frame];
    const Eigen::Matrix3d dR = X1.linear() - X0.linear();
    const Eigen::Vector3d dt = X1.translation() - X0.translation();
    double moved2 = g.origin ? dt.squaredNorm() : 0.0;
    for (const Eigen::Vector3d& p : g.points) moved2 = std::max(moved2, (dR * p + dt).squaredNorm());
    moved2_all = std::max(moved2_all, moved2);
    moved = std::max(moved, std::sqrt(moved2) + motion.t[g.frame] + motion.r[g.frame] * g.extent);
  }
  if (at_data != nullptr) *at_data = anchor_distance_ - std::sqrt(moved2_all) - kClearMargin;
  return anchor_distance_ - moved - kClearMargin;
}

Clearance CollisionChecker::exact(const KinematicsData& data, std::vector<int>* colliding) {
  const Clearance c = distances(data, colliding);
  anchor_frames_ = data.X_BF;
  anchor_distance_ = c.distance;
  has_anchor_ = true;
  return c;
}

double CollisionChecker::capsule_distance(const Capsule& c, const KinematicsData& data, Obstacle& which) const {
  const Pose& X = data.X_BF[static_cast<std::size_t>(c.link) + 1];
  const Eigen::Vector3d a = X * c.a, b = X * c.b;
  const CollisionScene& s = model_.scene;
  double best = capsule_disk_distance(a, b, c.radius, s.table_radius, s.table_thickness);
  which = Obstacle::kTableDisk;
  if (c.plane) {
    const double d = capsule_plane_distance(a, b, c.radius);
    if (d < best) {
      best = d;
      which = Obstacle::kTablePlane;
    }
  }
  if (s.has_part_box) {
    const double d = capsule_box_distance(X_PB_ * a, X_PB_ * b, c.radius, s.box_min, s.box_max);
    if (d < best) {
      best = d;
      which = Obstacle::kPartBox;
    }
  }
  return best;
}

Clearance CollisionChecker::check_frames(const KinematicsData& data, std::vector<int>* colliding, double known_bound) {
  if (!model_.exact_clearances) {
    const double bound = std::isnan(known_bound) ? clearance_bound(data) : known_bound;
    if (bound > 0.0) {  // clear, whatever the exact distance
      if (colliding != nullptr) colliding->clear();
      return Clearance{bound, -1, Obstacle::kNone};
    }
  }
  return exact(data, colliding);
}

Clearance CollisionChecker::distances(const KinematicsData& data, std::vector<int>* colliding) const {
  Clearance best;
  best.distance = std::numeric_limits<double>::infinity();
  if (colliding != nullptr) colliding->clear();
  const CollisionScene& s = model_.scene;
  for (std::size_t i = 0; i < model_.capsules.size(); ++i) {
    const Capsule& c = model_.capsules[i];
    // A lower bound from the bounding sphere; the disk and box bounds use their own signed distances.
    const Pose& X = data.X_BF[static_cast<std::size_t>(c.link) + 1];
    const Eigen::Vector3d mid = X * (0.5 * (c.a + c.b));
    const double reach = 0.5 * (c.b - c.a).norm() + c.radius;
    double bound = cylinder_sdf(mid, s.table_radius, s.table_thickness);
    if (c.plane) bound = std::min(bound, mid.z());
    if (s.has_part_box) bound = std::min(bound, box_sdf(X_PB_ * mid, s.box_min, s.box_max));
    const double threshold = colliding != nullptr ? std::max(best.distance, 0.0) : best.distance;
    if (bound - reach >= threshold) continue;
    Obstacle which = Obstacle::kNone;
    const double d = capsule_distance(c, data, which);
    if (colliding != nullptr && d < 0.0) colliding->push_back(static_cast<int>(i));
    if (d < best.distance) {
      best.distance = d;
      best.capsule = static_cast<int>(i);
      best.obstacle = which;
    }
  }
  return best;
}

}  // namespace millcell
