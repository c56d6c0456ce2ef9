// CycleTimeEstimator: axis speeds and the cycle time of the written motions (time law in cycle_time.hpp).
#include "millcell/krl/cycle_time.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "millcell/core/error.hpp"
#include "millcell/krl/krl_format.hpp"

namespace millcell {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kLookahead = 2048;  // motions planned ahead of the ones being timed
constexpr double kMinPath = 1e-6;         // [mm]: a LIN shorter than this is led by its axes
constexpr double kMinAxisMove = 1e-12;    // [deg or mm]: an axis that does not move

// The time of a trapezoidal profile over `length` at cruise `cruise`, acceleration `accel`, entering at
// u0 and leaving at u1 (both reachable: |u1^2 - u0^2| <= 2 accel length, u0, u1 <= cruise).
double profile_time(double length, double cruise, double accel, double u0, double u1) {
  if (!(length > 0.0)) return 0.0;
  if (!std::isfinite(accel)) return length / cruise;
  const double reach = std::sqrt((2.0 * accel * length + u0 * u0 + u1 * u1) / 2.0);
  const double peak = std::max({std::min(cruise, reach), u0, u1});
  const double ramps = (2.0 * peak * peak - u0 * u0 - u1 * u1) / (2.0 * accel);
  const double cruising = std::max(0.0, length - ramps);
  return (peak - u0) / accel + (peak - u1) / accel + cruising / peak;
}

std::string fixed(double v, int decimals) {
  char buffer[kFixedChars];
  return std::string(buffer, format_fixed(buffer, v, decimals));
}

}  // namespace

AxisLimits axis_limits(const Workcell& wc) {
  const ControllerModel& c = wc.controller();
  if (!c.max_velocity || !c.max_acceleration) {
    throw InputError(wc.source() +
                     ": axis_limits: missing ([axis_limits] velocity = { E2 = .., E1 = .., A1 = .., "
                     "... A6 = .. } and acceleration = { ... }, deg or mm per s and per s^2: the cycle time and the "
                     "speed check need them)");
  }
  return AxisLimits{*c.max_velocity, *c.max_acceleration, c.orientation_velocity};
}

CycleTimeEstimator::CycleTimeEstimator(AxisLimits limits) : limits_(std::move(limits)) {
  for (int i = 0; i < kSpin; ++i) {
    if (!(limits_.velocity[i] > 0.0) || !(limits_.acceleration[i] > 0.0)) {
      throw InputError(std::string("axis limits of ") + kAxisNames[static_cast<std::size_t>(i)] + ": must be > 0");
    }
  }
  if (!(limits_.orientation > 0.0)) throw InputError("axis_limits.orientation: must be > 0 [deg/s]");
  chain_.reserve(2 * kLookahead);
}

MotionSpeeds CycleTimeEstimator::lin(long cl_line, const JointVector& from, const JointVector& to, double path_mm,
                                     double velocity, MotionUse use, const LinTurn& turn) {
  MotionSpeeds m;
  const JointVector delta = (to - from).cwiseAbs();
  if (!(path_mm >= kMinPath)) return axis_led(cl_line, delta, use, turn);
  if (chain_kind_ != Chain::kPath) stop();
  chain_kind_ = Chain::kPath;
  const double programmed = velocity * 1000.0;  // [mm/s]
  // The orientation leads where its turn at $VEL.ORI takes longer than the path at $VEL.CP.
  const double turn_seconds = std::max(turn.swivel, turn.rotation) / limits_.orientation;
  double v = programmed;
  if (turn_seconds > 0.0) v = std::min(v, path_mm / turn_seconds);
  m.orientation_scale = v / programmed;
  double axis_scale = 1.0, accel = kInf;
  for (int i = 0; i < kSpin; ++i) {
    if (!(delta[i] > kMinAxisMove)) continue;
    m.speed[i] = delta[i] * v / path_mm;
    const double allowed = limits_.velocity[i] / m.speed[i];
    if (allowed < axis_scale) {
      axis_scale = allowed;
      m.limiting_axis = i;
    }
    accel = std::min(accel, limits_.acceleration[i] * path_mm / delta[i]);
  }
  m.scale = m.orientation_scale * axis_scale;
  push(Segment{path_mm, v * axis_scale, accel, use});
  track_speeds(cl_line, m, use == MotionUse::kCut);
  if (m.limiting_axis >= 0) {
    flag(cl_line, m, velocity, use == MotionUse::kCut);
  } else {
    close_flag();
  }
  if (use == MotionUse::kCut && m.orientation_scale < 1.0) {
    turn_flag(cl_line, turn, path_mm, velocity, m.orientation_scale);
  } else {
    close_turn();
  }
  return m;
}

bool CycleTimeEstimator::turn_may_lead(double path_mm, double velocity, double turn_bound) const {
  // lin(): v = min(programmed, path_mm / turn_seconds) with turn_seconds <= turn_bound / orientation
  // (rounding is monotonic), so path_mm / that >= programmed keeps v = programmed and the scale 1.
  if (!(path_mm >= kMinPath)) return true;  // axis-led: the turn's time counts
  return !(path_mm / (turn_bound / limits_.orientation) >= velocity * 1000.0);
}

// A LIN that does not move the TCP (a reorientation): the TCP is at rest, the leading axis runs at its
// velocity limit, or slower where the orientation velocity leads. Consecutive ones blend, in the parameter
// "time of the leading axis at its limit".
MotionSpeeds CycleTimeEstimator::axis_led(long cl_line, const JointVector& delta, MotionUse use, const LinTurn& turn) {
  MotionSpeeds m;
  double lead = std::max(turn.swivel, turn.rotation) / limits_.orientation;  // [s]
  for (int i = 0; i < kSpin; ++i) lead = std::max(lead, delta[i] / limits_.velocity[i]);
  if (!(lead > 0.0)) return m;  // nothing moves
  close_flag();
  close_turn();
  if (chain_kind_ != Chain::kAxisLed) stop();
  chain_kind_ = Chain::kAxisLed;
  double accel = kInf;
  for (int i = 0; i < kSpin; ++i) {
    if (!(delta[i] > kMinAxisMove)) continue;
    m.speed[i] = delta[i] / lead;
    accel = std::min(accel, limits_.acceleration[i] * lead / delta[i]);
  }
  push(Segment{lead, 1.0, accel, use});
  track_speeds(cl_line, m, false);
  return m;
}

MotionSpeeds CycleTimeEstimator::ptp(long cl_line, const JointVector& from, const JointVector& to, double percent) {
  MotionSpeeds m;
  close_flag();
  close_turn();
  stop();
  const JointVector delta = (to - from).cwiseAbs();
  double cruise = kInf, accel = kInf;  // in the motion's fraction per s, s^2
  for (int i = 0; i < kSpin; ++i) {
    if (!(delta[i] > kMinAxisMove)) continue;
    cruise = std::min(cruise, percent / 100.0 * limits_.velocity[i] / delta[i]);
    accel = std::min(accel, limits_.acceleration[i] / delta[i]);
  }
  if (!std::isfinite(cruise)) return m;                    // nothing moves
  const double peak = std::min(cruise, std::sqrt(accel));  // from rest to rest over the fraction 1
  for (int i = 0; i < kSpin; ++i) m.speed[i] = peak * delta[i];
  push(Segment{1.0, cruise, accel, MotionUse::kRapid});
  stop();
  track_speeds(cl_line, m, false);
  return m;
}

void CycleTimeEstimator::stop() {
  if (!chain_.empty()) plan(chain_.size(), true);
  entry_speed_ = 0.0;
  chain_kind_ = Chain::kNone;
}

void CycleTimeEstimator::dwell(double seconds) {
  stop();
  if (seconds > 0.0) done_.dwell_seconds += seconds;
}

void CycleTimeEstimator::push(const Segment& s) {
  chain_.push_back(s);
  if (chain_.size() >= 2 * kLookahead) plan(kLookahead, false);
}

// Times the first `count` motions of the chain: junction speeds capped by both cruise speeds, then
// reachable forward from the entry speed and backward from rest at the end of what is known (the end of
// the chain when to_rest, otherwise the lookahead's end, as if the TCP stopped there).
void CycleTimeEstimator::plan(std::size_t count, bool to_rest) {
  const std::size_t n = chain_.size();
  std::vector<double> u(n + 1, 0.0);
  u[0] = entry_speed_;
  for (std::size_t k = 1; k < n; ++k) u[k] = std::min(chain_[k - 1].cruise, chain_[k].cruise);
  u[n] = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    u[k + 1] = std::min(u[k + 1], std::sqrt(u[k] * u[k] + 2.0 * chain_[k].accel * chain_[k].length));
  }
  for (std::size_t k = n; k-- > 1;) {
    u[k] = std::min(u[k], std::sqrt(u[k + 1] * u[k + 1] + 2.0 * chain_[k].accel * chain_[k].length));
  }
  for (std::size_t k = 0; k < count; ++k) {
    const Segment& s = chain_[k];
    const double t = profile_time(s.length, s.cruise, s.accel, u[k], u[k + 1]);
    (s.use == MotionUse::kCut ? done_.cut_seconds : done_.rapid_seconds) += t;
  }
  entry_speed_ = to_rest && count == n ? 0.0 : u[count];
  chain_.erase(chain_.begin(), chain_.begin() + static_cast<std::ptrdiff_t>(count));
}

void CycleTimeEstimator::track_speeds(long cl_line, const MotionSpeeds& m, bool cut) {
  for (int i = 0; i < kSpin; ++i) {
    const auto at = static_cast<std::size_t>(i);
    if (m.speed[i] > done_.max_speed[i]) {
      done_.max_speed[i] = m.speed[i];
      done_.max_speed_line[at] = cl_line;
    }
    if (cut && m.speed[i] > done_.max_cut_speed[i]) {
      done_.max_cut_speed[i] = m.speed[i];
      done_.max_cut_speed_line[at] = cl_line;
    }
  }
}

void CycleTimeEstimator::flag(long cl_line, const MotionSpeeds& m, double velocity, bool cut) {
  const int i = m.limiting_axis;
  if (!open_active_) {
    open_ = SpeedFlag{};
    open_.first_line = cl_line;
    open_active_ = true;
  }
  open_.last_line = cl_line;
  open_.cut = open_.cut || cut;
  ++open_.motions;
  if (m.scale < open_.scale) {
    open_.scale = m.scale;
    open_.axis = i;
    open_.required = m.speed[i];
    open_.limit = limits_.velocity[i];
    open_.programmed = velocity;
    open_.planned = velocity * m.orientation_scale;
  }
}

// The range's motions, summed per CLSF line (a CLSF motion the interpolation check split is told whole):
// the line with the lowest speed names the range.
void CycleTimeEstimator::turn_flag(long cl_line, const LinTurn& turn, double path_mm, double velocity, double scale) {
  if (open_turn_.motions == 0) open_turn_ = TurnFlag{cl_line, cl_line};
  if (turn_line_.first_line != cl_line) turn_line_ = TurnFlag{cl_line, cl_line};
  turn_line_.tool_axis += turn.tool_axis;
  turn_line_.frame_turn += std::max(turn.swivel, turn.rotation);
  turn_line_.path_mm += path_mm;
  open_turn_.last_line = cl_line;
  ++open_turn_.motions;
  if (scale < open_turn_.scale || worst_turn_line_ == cl_line) {
    open_turn_.scale = std::min(open_turn_.scale, scale);
    open_turn_.tool_axis = turn_line_.tool_axis;
    open_turn_.frame_turn = turn_line_.frame_turn;
    open_turn_.path_mm = turn_line_.path_mm;
    open_turn_.programmed = velocity;
    worst_turn_line_ = cl_line;
  }
}

void CycleTimeEstimator::close_turn() {
  if (open_turn_.motions == 0) return;
  done_.turns.push_back(open_turn_);
  open_turn_ = TurnFlag{};
  turn_line_ = TurnFlag{};
  worst_turn_line_ = 0;
}

void CycleTimeEstimator::close_flag() {
  if (!open_active_) return;
  done_.flags.push_back(open_);
  open_active_ = false;
}

CycleTime CycleTimeEstimator::estimate() const {
  CycleTimeEstimator rest = *this;
  rest.stop();
  rest.close_flag();
  rest.close_turn();
  return rest.done_;
}

std::string CycleTimeEstimator::message(const SpeedFlag& f, const Workcell& wc) {
  const std::string range = f.first_line == f.last_line
                                ? "CLSF line " + std::to_string(f.first_line)
                                : "CLSF lines " + std::to_string(f.first_line) + "-" + std::to_string(f.last_line);
  return range + ": " + message_text(f, wc);
}

std::string CycleTimeEstimator::message_text(const SpeedFlag& f, const Workcell& wc) {
  const bool linear = wc.link(f.axis).joint == JointKind::kPrismatic;
  const std::string unit = linear ? " mm/s" : " deg/s";
  const long percent = std::lround(100.0 * (1.0 - f.scale));
  const bool led = f.planned < f.programmed;  // the orientation velocity slowed it first
  const std::string at = led ? " at the " + fixed(f.planned, 4) + " m/s the orientation velocity leaves of $VEL.CP " +
                                   fixed(f.programmed, 3) + " m/s"
                             : " at the programmed $VEL.CP " + fixed(f.programmed, 3) + " m/s";
  return std::string(kAxisNames[static_cast<std::size_t>(f.axis)]) + " needs up to " + fixed(f.required, 1) + unit +
         at + " (limit " + fixed(f.limit, 1) + unit + ", " + fixed(f.required / f.limit, 2) +
         " x): the controller slows the TCP to " + fixed(f.programmed * f.scale, 3) + " m/s there (-" +
         std::to_string(percent) + " %; " + std::to_string(f.motions) + " motion" + (f.motions == 1 ? "" : "s") +
         " above a limit)";
}

std::string CycleTimeEstimator::message(const TurnFlag& f, double orientation_velocity) {
  const std::string range = f.first_line == f.last_line
                                ? "CLSF line " + std::to_string(f.first_line)
                                : "CLSF lines " + std::to_string(f.first_line) + "-" + std::to_string(f.last_line);
  const long percent = std::lround(100.0 * (1.0 - f.scale));
  // Where the frame turns more than twice as far as the tool axis, the turn is mostly about the axis:
  // the tracker's free spin, not the CLSF's (the CLSF's own turn beside it).
  const std::string what = f.frame_turn > 2.0 * f.tool_axis
                               ? "the tool frame turns " + fixed(f.frame_turn, 1) +
                                     " deg, mostly about the tool axis (the tracker's spin; the CLSF turns the axis " +
                                     fixed(f.tool_axis, 1) + " deg)"
                               : "the CLSF turns the tool axis " + fixed(f.tool_axis, 1) + " deg";
  return range + ": " + what + " over " + fixed(f.path_mm, 3) + " mm: at $VEL.ORI1/$VEL.ORI2 " +
         fixed(orientation_velocity, 0) + " deg/s the controller slows the TCP to " + fixed(f.programmed * f.scale, 4) +
         " m/s there (-" + std::to_string(percent) + " % of $VEL.CP " + fixed(f.programmed, 3) + " m/s; " +
         std::to_string(f.motions) + " motion" + (f.motions == 1 ? "" : "s") + ")";
}

}  // namespace millcell
