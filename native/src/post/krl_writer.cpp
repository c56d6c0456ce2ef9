// The post's KRL program and its cycle time (krl_writer.hpp).
#include "millcell/post/krl_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "millcell/core/rotation.hpp"
#include "millcell/krl/krl_coupling.hpp"
#include "millcell/motion/motion_time.hpp"

namespace millcell {
namespace {

std::string statement_upper(std::string_view text) {
  std::string upper(text.substr(0, text.find(';')));  // a comment does not count
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return upper;
}

// `after_continue`: the line before was CONTINUE (the statement runs in the advance run).
bool stops_advance_run(const std::string& upper, bool after_continue) {
  for (const char* word : {"WAIT", "HALT", "$IN[", "$POS_ACT"}) {
    if (upper.find(word) != std::string::npos) return true;
  }
  const bool output = upper.rfind("$OUT[", 0) == 0 || upper.rfind("$ANOUT[", 0) == 0 || upper.rfind("$OUT_C[", 0) == 0;
  return output && !after_continue;
}

// The seconds of a "WAIT SEC t" statement, else -1.
double wait_seconds(const std::string& upper) {
  const std::size_t at = upper.find("WAIT SEC");
  if (at == std::string::npos) return -1.0;
  char* end = nullptr;
  const double t = std::strtod(upper.c_str() + at + 8, &end);
  return end != upper.c_str() + at + 8 && std::isfinite(t) && t >= 0.0 ? t : -1.0;
}

}  // namespace

std::vector<std::string> speed_warnings(const CycleTime& estimate, const Workcell& wc, std::size_t max) {
  std::vector<std::string> out;
  const std::size_t n = estimate.flags.size();
  for (std::size_t i = 0; i < std::min(n, max); ++i) out.push_back(CycleTimeEstimator::message(estimate.flags[i], wc));
  if (n > max) {
    out.push_back(std::to_string(n - max) +
                  " more CLSF ranges need an axis above its velocity limit (the trace's "
                  "speed_ columns and speed_scale have every motion)");
  }
  const std::size_t turns = estimate.turns.size();
  const double ori = wc.controller().orientation_velocity;
  for (std::size_t i = 0; i < std::min(turns, max); ++i) {
    out.push_back(CycleTimeEstimator::message(estimate.turns[i], ori));
  }
  if (turns > max) {
    out.push_back(std::to_string(turns - max) +
                  " more CLSF ranges where the orientation velocity slows the TCP (the trace's speed_scale has "
                  "every motion)");
  }
  return out;
}

KrlWriter::KrlWriter(std::shared_ptr<const Workcell> wc, const KrlOptions& options)
    : wc_(std::move(wc)), options_(options), program_(wc_, options_), cycle_(axis_limits(*wc_)) {}

// The E6POS in the controller's tool frame: the workcell's TCP frame (z along the tool), or with
// tool_direction X that frame turned -90 deg about its y axis (x along the tool).
E6Pos KrlWriter::tool_pose(E6Pos pos) const {
  if (options_.tool_direction != 'X') return pos;
  const Pose X = pose_from_xyzabc_deg(pos.xyzabc) * x_along_tool();
  pos.xyzabc = xyzabc_deg_from_pose(X);
  return pos;
}

// The KRL motion to the point: the first PTP (the TCP frame as it is), a PTP to a fresh start posture,
// else a LIN or a CIRC; a rapid's motions are no cut (the program splits before a rapid).
void KrlWriter::point(const PostPoint& p) {
  const JointVector& q = p.tracked->q;
  const std::size_t stops = program_.exact_stops();
  const E6Pos at = e6pos_from_frames(*wc_, *p.frames, q);
  const E6Pos tool = tool_pose(at);
  if (p.motion == Motion::kFirst) {
    program_.ptp(e6axis_from_joints(*wc_, q), &at);
  } else if (p.motion == Motion::kPtp) {
    program_.ptp(e6axis_from_joints(*wc_, q), &tool);
  } else {
    if (p.velocity > 0.0) program_.velocity(p.velocity);
    if (p.motion == Motion::kCirc) {
      program_.circ(tool_pose(e6pos_from_joints(*wc_, aux_frames_, *p.aux)), tool, e6axis_from_joints(*wc_, q),
                    !p.rapid);
    } else {
      program_.lin(tool, e6axis_from_joints(*wc_, q), !p.rapid);
    }
  }
  time_motion(p, stops, tool.xyzabc);
  has_point_ = true;
  last_cl_line_ = p.cl_line;
  last_axes_ = p.axes;
  last_p_BT_ = p.target->p_BT;
  last_z_BT_ = p.target->z_BT;
  last_tool_ = tool.xyzabc;
}

// The motion just written, for the cycle time: the first one comes from HOME (the program's first PTP).
// An exact stop the program wrote before it (a part started with a PTP, a LIN or spline block ended at
// a reversal) ends the blended chain at rest.
void KrlWriter::time_motion(const PostPoint& p, std::size_t stops, const std::array<double, 6>& tool) {
  const double percent = options_.ptp_velocity;
  if (p.motion == Motion::kFirst) {
    speeds_ = cycle_.ptp(p.cl_line, wc_->axes_from_joints(wc_->home()), p.axes, percent);
    return;
  }
  if (program_.exact_stops() != stops) cycle_.stop();
  if (p.motion == Motion::kPtp) {
    speeds_ = cycle_.ptp(p.cl_line, last_axes_, p.axes, percent);
    return;
  }
  // A LIN before any feed runs at the $VEL.CP in force, which the post cannot know: the rapid velocity.
  const double v = p.velocity > 0.0 ? p.velocity : options_.rapid_velocity;
  const double length = p.length >= 0.0 ? p.length : (p.target->p_BT - last_p_BT_).norm();
  // The turn as the controller sees it: about its tool frame's X axis (KUKA's $TOOL_DIRECTION #X); only
  // where it may lead the motion (else the estimate is the same without it, and its angles cost more
  // than the rest of the estimate).
  LinTurn turn;
  if (cycle_.turn_may_lead(length, v, turn_bound_deg(last_tool_, tool))) {
    const OrientationChange c =
        orientation_change(pose_from_xyzabc_deg(last_tool_).linear(), pose_from_xyzabc_deg(tool).linear(), 0);
    const Eigen::Vector3d& z = p.target->z_BT;
    turn = LinTurn{c.swivel, c.rotation, deg_from_rad(std::atan2(last_z_BT_.cross(z).norm(), last_z_BT_.dot(z)))};
  }
  speeds_ = cycle_.lin(p.cl_line, last_axes_, p.axes, length, v, p.rapid ? MotionUse::kRapid : MotionUse::kCut, turn);
}

// A statement that stops the advance run (docs/KRL.md "Advance run": WAIT, HALT, reading $IN or $POS_ACT,
// an $OUT or $ANOUT assignment without CONTINUE before it) ends the blended chain at rest; so does an exact
// stop the program wrote for it (a new part's PTP).
void KrlWriter::line(std::string_view text) {
  const std::size_t stops = program_.exact_stops();
  program_.line(text);
  const std::string upper = statement_upper(text);
  if (stops_advance_run(upper, after_continue_) || program_.exact_stops() != stops) cycle_.stop();
  const std::size_t first = upper.find_first_not_of(' ');
  after_continue_ = first != std::string::npos && upper.substr(first, 8) == "CONTINUE";
  const double wait = wait_seconds(upper);
  if (wait >= 0.0) cycle_.dwell(wait);
}

void KrlWriter::comment(std::string_view text) {
  const std::size_t stops = program_.exact_stops();
  program_.comment(text);
  if (program_.exact_stops() != stops) cycle_.stop();
}

CycleTime KrlWriter::cycle_time() const {
  CycleTimeEstimator rest = cycle_;
  if (has_point_) rest.ptp(last_cl_line_, last_axes_, wc_->axes_from_joints(wc_->home()), options_.ptp_velocity);
  return rest.estimate();
}

}  // namespace millcell
