// Cycle time and axis speeds of a written KRL program (README "Speeds and cycle time").
//
// Time law: every motion is timed in its own path parameter with a trapezoidal velocity profile (constant
// acceleration, cruise, constant deceleration; no jerk limit):
// - LIN: the TCP path in the base (straight between the written points), cruise speed = the programmed
//   $VEL.CP, or less where the motion's orientation change leads: KSS runs translation, swivel and
//   rotation so that the dominant one moves at its programmed velocity (KUKA, Expert Programming KSS 5.2,
//   "CP motions"; docs/TRACKING.md "Orientation speed"), so the TCP runs at most at path * $VEL.ORI /
//   max(swivel, rotation) ($VEL.ORI1 = $VEL.ORI2, the workcell's [axis_limits] orientation, as the post
//   writes them); then, if an axis would still exceed its velocity limit, the TCP is slowed until the
//   fastest axis runs at its limit; path acceleration = the largest that keeps every axis within its
//   acceleration limit; axis speeds are taken proportional to the path speed along the motion (axis
//   change / path length). Consecutive LINs with C_DIS form one blended chain: the TCP does not stop
//   between them; the speed at each junction is the lower of the two cruise speeds, reduced where the
//   acceleration limits need it to reach the next junction (forward and backward pass, 2,048 motions of
//   lookahead). The rounding of the corners by C_DIS is ignored (path lengths are those of the written
//   polyline, and a corner costs no extra slowing). A LIN that does not move the TCP (a reorientation at
//   one point) is led by its axes or its orientation velocity, whichever is slower: the TCP stops before
//   it, and consecutive ones blend in the parameter "time of the leading axis at its limit".
// - PTP: synchronous, every axis at `percent` of its velocity limit and its full acceleration limit, all
//   axes starting and stopping together (timed by the axis that needs longest); an exact stop.
// - A statement that stops the advance run (WAIT, HALT, reading $IN: stop()) ends a chain at rest; a
//   WAIT SEC adds its time (dwell()); WAIT FOR and HALT add none (unknown).
// Not modelled: the controller's own path and orientation accelerations ($ACC.CP, $ACC.ORI1/2), jerk, the
// time the controller needs for the statements themselves.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "millcell/core/conventions.hpp"
#include "millcell/core/workcell.hpp"

namespace millcell {

/// Which total a motion's time goes to.
enum class MotionUse { kCut, kRapid };

/// Per controller axis velocity and acceleration limits (controller units: deg or mm per s, per s^2;
/// chain order, the spin's entry unused). Every value > 0.
struct AxisLimits {
  JointVector velocity = JointVector::Constant(1.0);
  JointVector acceleration = JointVector::Constant(1.0);
  double orientation = 200.0;  ///< $VEL.ORI1 = $VEL.ORI2 [deg/s], > 0
};

/// What a LIN turns [deg]: its frame's swivel and rotation about the controller's tool direction, and the
/// angle between its start and end tool axes (for the messages).
struct LinTurn {
  double swivel = 0.0;
  double rotation = 0.0;
  double tool_axis = 0.0;
};

/// The workcell's [axis_limits]; throws InputError naming the file and the key when it has none.
AxisLimits axis_limits(const Workcell& wc);

/// What one motion asks of the axes.
struct MotionSpeeds {
  JointVector speed = JointVector::Zero();  ///< axis speed at the programmed velocity (LIN) or the PTP's peak
  double scale = 1.0;                       ///< fraction of the programmed TCP speed the controller runs (1: all of it)
  int limiting_axis = -1;                   ///< the axis whose velocity limit slows it (chain index), else -1
  double orientation_scale = 1.0;           ///< the part of scale the orientation velocity takes (1: translation leads)
};

/// A CLSF line range in which a programmed $VEL.CP needs an axis above its velocity limit.
struct SpeedFlag {
  long first_line = 0, last_line = 0;  ///< CLSF lines of the first and last such motion
  int axis = -1;                       ///< the axis furthest above its limit (chain index)
  double required = 0.0;               ///< its largest required speed [deg/s or mm/s]
  double limit = 0.0;                  ///< its velocity limit
  double programmed = 0.0;             ///< the programmed $VEL.CP at the worst motion [m/s]
  double scale = 1.0;                  ///< the lowest fraction of it the controller can run in the range
  std::size_t motions = 0;             ///< how many motions of the range exceed a limit
  bool cut = false;                    ///< one of them is a LIN at feed (not a rapid LIN)
  double planned = 0.0;                ///< the TCP speed the orientation velocity leaves at the worst motion [m/s]
};

/// A CLSF line range of LINs at feed whose orientation change, not $VEL.CP, sets the TCP speed (no axis
/// need be above its limit): the CAM path turns the tool faster than $VEL.ORI1/2 allow at the feed.
struct TurnFlag {
  long first_line = 0, last_line = 0;
  double tool_axis = 0.0;   ///< the worst motion's turn of the tool axis [deg]
  double frame_turn = 0.0;  ///< ... its frame's turn as KSS times it, max(swivel, rotation) [deg]
  double path_mm = 0.0;     ///< its path length
  double programmed = 0.0;  ///< its programmed $VEL.CP [m/s]
  double scale = 1.0;       ///< the lowest fraction of $VEL.CP the orientation velocity leaves in the range
  std::size_t motions = 0;
};

/// The estimate.
struct CycleTime {
  double cut_seconds = 0.0;                         ///< LINs at feed
  double rapid_seconds = 0.0;                       ///< LINs at the rapid velocity and every PTP (HOME, starts)
  double dwell_seconds = 0.0;                       ///< WAIT SEC (dwells, exact stops, the spindle's run-up)
  JointVector max_speed = JointVector::Zero();      ///< largest speed each axis is asked for (any motion)
  std::array<long, kNumJoints> max_speed_line{};    ///< the CLSF line of that motion
  JointVector max_cut_speed = JointVector::Zero();  ///< the same over the LINs at feed along a TCP path
  std::array<long, kNumJoints> max_cut_speed_line{};
  std::vector<SpeedFlag> flags;
  std::vector<TurnFlag> turns;  ///< orientation-led ranges of LINs at feed
  double total() const { return cut_seconds + rapid_seconds + dwell_seconds; }
};

/// Streams the written motions and estimates the cycle time with the time law above. Memory is bounded
/// (the lookahead), so a job of any length can be fed through it.
class CycleTimeEstimator {
 public:
  explicit CycleTimeEstimator(AxisLimits limits);

  /// A LIN (C_DIS) from the controller values `from` to `to` along a TCP path of `path_mm` at the
  /// programmed $VEL.CP `velocity` [m/s], written for CLSF line `cl_line`.
  MotionSpeeds lin(long cl_line, const JointVector& from, const JointVector& to, double path_mm, double velocity,
                   MotionUse use, const LinTurn& turn = {});
  /// Whether lin()'s result can depend on its turn, for a LIN of `path_mm` at `velocity` whose swivel and
  /// rotation are at most `turn_bound` [deg] (turn_bound_deg). False: the orientation velocity
  /// cannot lead it, and lin() given LinTurn{} returns, and records, the same as given its turn.
  bool turn_may_lead(double path_mm, double velocity, double turn_bound) const;
  /// A synchronous PTP (exact stop) at `percent` (1..100) of the velocity limits.
  MotionSpeeds ptp(long cl_line, const JointVector& from, const JointVector& to, double percent);
  /// A statement that stops the advance run: the current chain ends at rest.
  void stop();
  /// A WAIT SEC of `seconds` (>= 0): a stop, and its time.
  void dwell(double seconds);

  /// The estimate so far, as if the program ended at rest now (the object is not changed).
  CycleTime estimate() const;

  /// "CLSF lines 120-245: A4 needs up to 412.3 deg/s at the programmed $VEL.CP 0.050 m/s (limit 284.0
  /// deg/s, 1.45 x): the controller slows the TCP to 0.034 m/s (-31 %) there (37 motions)".
  static std::string message(const SpeedFlag& flag, const Workcell& wc);
  /// The same without the CLSF lines (the report shows them as links of their own).
  static std::string message_text(const SpeedFlag& flag, const Workcell& wc);
  /// "CLSF line 5078: the CLSF turns the tool axis 5.8 deg over 0.047 mm: at $VEL.ORI1/$VEL.ORI2 200 deg/s
  /// the controller slows the TCP to 0.002 m/s there (-62 %; 3 motions; no axis above its limit)".
  static std::string message(const TurnFlag& flag, double orientation_velocity);

 private:
  struct Segment {
    double length;  // path parameter length (mm for a LIN, 1 for a PTP or a LIN without TCP path)
    double cruise;  // cruise speed in it
    double accel;   // acceleration in it
    MotionUse use;
  };
  enum class Chain { kNone, kPath, kAxisLed };
  MotionSpeeds axis_led(long cl_line, const JointVector& delta, MotionUse use, const LinTurn& turn);
  void push(const Segment& s);
  void plan(std::size_t count, bool to_rest);
  void track_speeds(long cl_line, const MotionSpeeds& m, bool cut);
  void flag(long cl_line, const MotionSpeeds& m, double velocity, bool cut);
  void close_flag();
  void turn_flag(long cl_line, const LinTurn& turn, double path_mm, double velocity, double scale);
  void close_turn();

  AxisLimits limits_;
  std::vector<Segment> chain_;  // the blended motions not yet timed
  double entry_speed_ = 0.0;    // at the start of chain_
  CycleTime done_;              // the motions already timed, the closed flags
  SpeedFlag open_;              // the flag of the current range (motions == 0: none)
  bool open_active_ = false;
  TurnFlag open_turn_;               // the orientation-led range open (motions == 0: none)
  TurnFlag turn_line_;               // its current CLSF line's motions, summed
  long worst_turn_line_ = 0;         // the CLSF line that names it
  Chain chain_kind_ = Chain::kNone;  // what the chain's path parameter is
};

}  // namespace millcell
