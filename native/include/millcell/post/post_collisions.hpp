// PostCollisions: the collision checks of the post's motion path (KrlPost): each realised posture, the
// PTP to a first or fresh point and the final PTP HOME, each a failure text naming the capsules and the
// tool tip. Without a collision model nothing collides and no clearance is known.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "millcell/core/kinematics.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/tracker.hpp"

namespace millcell {

class PostCollisions {
 public:
  /// `model` nullptr: no check.
  PostCollisions(const Workcell& wc, const std::shared_ptr<const CollisionModel>& model);

  /// The checker for the start search and the interpolation check (nullptr without a model).
  CollisionChecker* checker() { return checker_.get(); }
  /// The clearance of the last posture at() checked (nullptr without a model).
  const Clearance* clearance() const { return checker_ ? &clearance_ : nullptr; }
  /// The name of capsule i of the model.
  const std::string& capsule_name(int i) const;

  /// The collision of the posture whose forward kinematics are `frames`, the tool tip at `target`:
  /// "collision: flange, spindle (deepest: ...) with the tool tip at (x, y, z) mm in {B}" + where, or
  /// empty when it does not collide. `known_bound`: as CollisionChecker::check_frames.
  std::string at(const KinematicsData& frames, const Target& target, std::string_view where = {},
                 double known_bound = std::numeric_limits<double>::quiet_NaN());
  /// The same for posture q (its forward kinematics computed here).
  std::string at(const JointVector& q, const Target& target, std::string_view where = {});
  /// Whether posture q collides (the clearance kept is not changed).
  bool collides(const JointVector& q);
  /// The collision of the PTP from `from` to posture `to` at `target`, or empty.
  std::string ptp(const JointVector& from, const JointVector& to, const Target& target);
  /// The collision of the program's final PTP HOME from `last` (the posture of CLSF line `last_line`), or empty.
  std::string home(const JointVector& last, const JointVector& home, long last_line);

 private:
  std::string posture_text(const Target& target, std::string_view where) const;

  std::unique_ptr<CollisionChecker> checker_;
  Clearance clearance_;
  std::vector<int> colliding_;
};

}  // namespace millcell
