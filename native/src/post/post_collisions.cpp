// The collision checks of the post's motion path (post_collisions.hpp).
#include "millcell/post/post_collisions.hpp"

#include "millcell/core/format.hpp"

namespace millcell {
namespace {

std::string tip_text(const Target& target) {
  return "(" + format_fixed(target.p_BT.x(), 3) + ", " + format_fixed(target.p_BT.y(), 3) + ", " +
         format_fixed(target.p_BT.z(), 3) + ") mm in {B}";
}

}  // namespace

PostCollisions::PostCollisions(const Workcell& wc, const std::shared_ptr<const CollisionModel>& model)
    : checker_(model ? std::make_unique<CollisionChecker>(wc, *model) : nullptr) {}

const std::string& PostCollisions::capsule_name(int i) const {
  return checker_->model().capsules[static_cast<std::size_t>(i)].name;
}

std::string PostCollisions::at(const KinematicsData& frames, const Target& target, std::string_view where,
                               double known_bound) {
  if (!checker_) return {};
  clearance_ = checker_->check_frames(frames, &colliding_, known_bound);
  return colliding_.empty() ? std::string() : posture_text(target, where);
}

std::string PostCollisions::at(const JointVector& q, const Target& target, std::string_view where) {
  if (!checker_) return {};
  clearance_ = checker_->check(q, &colliding_);
  return colliding_.empty() ? std::string() : posture_text(target, where);
}

bool PostCollisions::collides(const JointVector& q) {
  if (!checker_) return false;
  checker_->check(q, &colliding_);
  return !colliding_.empty();
}

std::string PostCollisions::posture_text(const Target& target, std::string_view where) const {
  std::string names;
  for (const int i : colliding_) {
    if (!names.empty()) names += ", ";
    names += capsule_name(i);
  }
  return "collision: " + names + " (deepest: " + capsule_name(clearance_.capsule) + " in the " +
         to_string(clearance_.obstacle) + " by " + format_fixed(-clearance_.distance, 1) +
         " mm) with the tool tip at " + tip_text(target) + std::string(where);
}

std::string PostCollisions::ptp(const JointVector& from, const JointVector& to, const Target& target) {
  if (!checker_) return {};
  const SweepClearance c = checker_->check_ptp(from, to);
  if (c.clearance.distance >= 0.0) return {};
  return "collision on the PTP to this point: " + ptp_collision_text(c, checker_->model()) + "; the tool tip at " +
         tip_text(target) + ": approach it from a safe height (a retract before the rapid to it)";
}

std::string PostCollisions::home(const JointVector& last, const JointVector& home, long last_line) {
  if (!checker_) return {};
  const SweepClearance c = checker_->check_ptp(last, home);
  if (c.clearance.distance >= 0.0) return {};
  return "collision on the PTP HOME after the last point (CLSF line " + std::to_string(last_line) +
         "): " + ptp_collision_text(c, checker_->model()) + "; end the job with a retract";
}

}  // namespace millcell
