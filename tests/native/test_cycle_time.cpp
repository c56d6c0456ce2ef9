// The cycle-time estimate (cycle_time.hpp) on hand-computable motions: every expected time below is the
// time law's formula written out (trapezoid: t = L/v + v/a when L >= v^2/a, else 2 sqrt(L/a)).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "millcell/core/error.hpp"
#include "millcell/io/workcell_file.hpp"
#include "millcell/krl/cycle_time.hpp"

using namespace millcell;

namespace {

// The bundled cell's limits: A1..A3 152 deg/s, 300 deg/s^2; A4 284, 600; A5 293, 600; A6 604, 1200;
// E1 1000 mm/s, 1000 mm/s^2; E2 60 deg/s, 120 deg/s^2.
const Workcell& example() {
  static const Workcell wc =
      load_workcell(std::string(MILLCELL_SOURCE_DIR) + "/examples/workcells/idf_upv_kr15_2.toml");
  return wc;
}

JointVector axes(double e2, double e1, double a1, double a4 = 0.0) {
  JointVector q = JointVector::Zero();
  q[kTable] = e2;
  q[kTrack] = e1;
  q[kA1] = a1;
  q[kA4] = a4;
  return q;
}

}  // namespace

TEST(CycleTime, ExampleLimitsAreRead) {
  const AxisLimits l = axis_limits(example());
  EXPECT_EQ(l.velocity[kA1], 152.0);
  EXPECT_EQ(l.velocity[kTrack], 1000.0);
  EXPECT_EQ(l.acceleration[kTable], 120.0);
}

// Three collinear 100 mm LINs at 0.05 m/s, the track alone carrying the TCP (E1 moves as far as the TCP):
// one blended chain, accelerating at E1's 1000 mm/s^2 once and stopping once.
TEST(CycleTime, BlendedStraightLinesAreOneTrapezoid) {
  CycleTimeEstimator est(axis_limits(example()));
  for (int k = 0; k < 3; ++k) {
    const MotionSpeeds m =
        est.lin(10 + k, axes(0, 100.0 * k, 0), axes(0, 100.0 * (k + 1), 0), 100.0, 0.05, MotionUse::kCut);
    EXPECT_DOUBLE_EQ(m.speed[kTrack], 50.0);
    EXPECT_EQ(m.scale, 1.0);
  }
  const CycleTime t = est.estimate();
  EXPECT_NEAR(t.cut_seconds, 300.0 / 50.0 + 50.0 / 1000.0, 1e-12);
  EXPECT_EQ(t.rapid_seconds, 0.0);
  EXPECT_TRUE(t.flags.empty());
  EXPECT_EQ(t.max_speed[kTrack], 50.0);
  EXPECT_EQ(t.max_speed_line[kTrack], 10);
  // A WAIT SEC 2.5 between them: its time, and each of the two chains ramps up and down.
  CycleTimeEstimator stops(axis_limits(example()));
  (void)stops.lin(1, axes(0, 0, 0), axes(0, 100, 0), 100.0, 0.05, MotionUse::kCut);
  stops.dwell(2.5);
  (void)stops.lin(2, axes(0, 100, 0), axes(0, 200, 0), 100.0, 0.05, MotionUse::kCut);
  EXPECT_NEAR(stops.estimate().cut_seconds, 2.0 * (100.0 / 50.0 + 50.0 / 1000.0), 1e-12);
  EXPECT_EQ(stops.estimate().dwell_seconds, 2.5);
  EXPECT_NEAR(stops.estimate().total(), 2.0 * (100.0 / 50.0 + 50.0 / 1000.0) + 2.5, 1e-12);
}

// A cut at 0.1 m/s then a rapid at 0.05 m/s (the junction at the lower speed), E1 carrying the TCP:
// first 0 -> 100 -> 50 mm/s over 200 mm, then 50 -> 0 over 100 mm.
TEST(CycleTime, SpeedChangeInsideAChain) {
  CycleTimeEstimator est(axis_limits(example()));
  (void)est.lin(1, axes(0, 0, 0), axes(0, 200, 0), 200.0, 0.1, MotionUse::kCut);
  (void)est.lin(2, axes(0, 200, 0), axes(0, 300, 0), 100.0, 0.05, MotionUse::kRapid);
  const double a = 1000.0;
  const double ramps1 = (2 * 100.0 * 100.0 - 50.0 * 50.0) / (2 * a);
  const double t1 = 100.0 / a + 50.0 / a + (200.0 - ramps1) / 100.0;
  const double t2 = 50.0 / a + (100.0 - 50.0 * 50.0 / (2 * a)) / 50.0;
  const CycleTime t = est.estimate();
  EXPECT_NEAR(t.cut_seconds, t1, 1e-12);
  EXPECT_NEAR(t.rapid_seconds, t2, 1e-12);
}

// 10,000 blended 5 mm LINs (more than the lookahead): still one trapezoid over 50 m.
TEST(CycleTime, LongChainsKeepTheFormula) {
  CycleTimeEstimator est(axis_limits(example()));
  for (int k = 0; k < 10000; ++k) {
    (void)est.lin(k, axes(0, 5.0 * k, 0), axes(0, 5.0 * (k + 1), 0), 5.0, 0.5, MotionUse::kCut);
  }
  EXPECT_NEAR(est.estimate().cut_seconds, 50000.0 / 500.0 + 500.0 / 1000.0, 1e-9);
}

// PTP: synchronous, at percent of every velocity limit, full acceleration, timed by the slower axis.
TEST(CycleTime, PtpWithKnownAngles) {
  {
    CycleTimeEstimator est(axis_limits(example()));
    const MotionSpeeds m = est.ptp(1, axes(0, 0, 0), axes(0, 0, 90.0), 20.0);
    const double v = 0.2 * 152.0, a = 300.0;
    EXPECT_NEAR(m.speed[kA1], v, 1e-12);
    EXPECT_NEAR(est.estimate().rapid_seconds, 90.0 / v + v / a, 1e-12);
    EXPECT_EQ(est.estimate().cut_seconds, 0.0);
  }
  {  // 1 deg is too short to reach the cruise speed: a triangle.
    CycleTimeEstimator est(axis_limits(example()));
    const MotionSpeeds m = est.ptp(1, axes(0, 0, 0), axes(0, 0, 1.0), 20.0);
    EXPECT_NEAR(est.estimate().rapid_seconds, 2.0 * std::sqrt(1.0 / 300.0), 1e-12);
    EXPECT_NEAR(m.speed[kA1], std::sqrt(300.0), 1e-12);  // the peak: sqrt(a * distance)
  }
  {  // A1 90 deg and E2 30 deg together: in the motion's fraction, cruise min(0.2 152/90, 0.2 60/30),
     // acceleration min(300/90, 120/30); both axes start and stop together.
    CycleTimeEstimator est(axis_limits(example()));
    const MotionSpeeds m = est.ptp(1, axes(0, 0, 0), axes(30.0, 0, 90.0), 20.0);
    const double v = std::min(0.2 * 152.0 / 90.0, 0.2 * 60.0 / 30.0), a = std::min(300.0 / 90.0, 120.0 / 30.0);
    EXPECT_NEAR(est.estimate().rapid_seconds, 1.0 / v + v / a, 1e-12);
    EXPECT_NEAR(m.speed[kTable], 30.0 * v, 1e-12);
  }
}

// A LIN that does not move the TCP (a reorientation) is led by its axes at their limits: A4 by 10 deg at
// 284 deg/s, 600 deg/s^2 is a triangle, 2 sqrt(10 / 600).
TEST(CycleTime, ReorientationIsLedByItsAxes) {
  CycleTimeEstimator est(axis_limits(example()));
  const MotionSpeeds m = est.lin(1, axes(0, 0, 0, 0), axes(0, 0, 0, 10.0), 0.0, 0.05, MotionUse::kCut);
  EXPECT_NEAR(est.estimate().cut_seconds, 2.0 * std::sqrt(10.0 / 600.0), 1e-12);
  EXPECT_NEAR(m.speed[kA4], 284.0, 1e-12);  // the cruise the lead allows
  EXPECT_EQ(m.scale, 1.0);
}

// An axis above its velocity limit slows the TCP until it runs at the limit; consecutive such motions are
// one flagged CLSF range, a motion within the limits ends it.
TEST(CycleTime, SpeedLimitsSlowTheTcpAndAreFlagged) {
  CycleTimeEstimator est(axis_limits(example()));
  // E1 moves 100 mm per 50 mm of TCP path at 1 m/s: it would need 2000 mm/s, twice its limit.
  for (int k = 0; k < 3; ++k) {
    const MotionSpeeds m =
        est.lin(20 + k, axes(0, 100.0 * k, 0), axes(0, 100.0 * (k + 1), 0), 50.0, 1.0, MotionUse::kCut);
    EXPECT_NEAR(m.speed[kTrack], 2000.0, 1e-9);
    EXPECT_NEAR(m.scale, 0.5, 1e-12);
    EXPECT_EQ(m.limiting_axis, kTrack);
  }
  (void)est.lin(23, axes(0, 300, 0), axes(0, 310, 0), 50.0, 1.0, MotionUse::kCut);        // 200 mm/s: within
  (void)est.lin(24, axes(0, 310, 0), axes(0, 310, 0, 30.0), 10.0, 0.2, MotionUse::kCut);  // A4 600 deg/s
  const CycleTime t = est.estimate();
  ASSERT_EQ(t.flags.size(), 2u);
  EXPECT_EQ(t.flags[0].first_line, 20);
  EXPECT_EQ(t.flags[0].last_line, 22);
  EXPECT_EQ(t.flags[0].motions, 3u);
  EXPECT_EQ(CycleTimeEstimator::message(t.flags[0], example()),
            "CLSF lines 20-22: E1 needs up to 2000.0 mm/s at the programmed $VEL.CP 1.000 m/s (limit 1000.0 mm/s, "
            "2.00 x): the controller slows the TCP to 0.500 m/s there (-50 %; 3 motions above a limit)");
  EXPECT_EQ(CycleTimeEstimator::message(t.flags[1], example()),
            "CLSF line 24: A4 needs up to 600.0 deg/s at the programmed $VEL.CP 0.200 m/s (limit 284.0 deg/s, "
            "2.11 x): the controller slows the TCP to 0.095 m/s there (-53 %; 1 motion above a limit)");
  EXPECT_NEAR(t.max_speed[kA4], 600.0, 1e-9);
  // Alone, the slowed motion cruises at 500 mm/s with E1's acceleration scaled by the path, 1000 * 50/100:
  // 50 mm is too short to reach 500 mm/s at 500 mm/s^2, a triangle.
  CycleTimeEstimator slowed(axis_limits(example()));
  (void)slowed.lin(1, axes(0, 0, 0), axes(0, 100, 0), 50.0, 1.0, MotionUse::kCut);
  EXPECT_NEAR(slowed.estimate().cut_seconds, 2.0 * std::sqrt(50.0 / 500.0), 1e-12);
}

// The workcell must give the limits; a limit <= 0 cannot reach the estimator.
TEST(CycleTime, MissingOrBadLimitsAreErrors) {
  Workcell wc = example();
  ControllerModel c = wc.controller();
  c.max_velocity.reset();
  wc.set_controller(c);
  try {
    (void)axis_limits(wc);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("idf_upv_kr15_2.toml: axis_limits: missing ([axis_limits] velocity"),
              std::string::npos)
        << e.what();
  }
  AxisLimits bad = axis_limits(example());
  bad.acceleration[kA3] = 0.0;
  EXPECT_THROW(CycleTimeEstimator{bad}, InputError);
}

// KSS runs a LIN so that translation or orientation, whichever needs longer, moves at its programmed
// velocity: 6 deg of swivel over 0.05 mm at 250 mm/min, with the cell's $VEL.ORI 150 deg/s, takes 0.04 s,
// not 0.012 s; the axes are measured at that speed (A6 turning 11 deg: 275 deg/s, within its 604), and
// the range is named as the orientation's, not as an axis over its limit.
TEST(CycleTime, OrientationLedLinIsSlowedByTheOrientationVelocity) {
  const AxisLimits limits = axis_limits(example());
  ASSERT_EQ(limits.orientation, 150.0);
  CycleTimeEstimator est(limits);
  const double v = 0.25 / 60.0;  // 250 mm/min [m/s]
  JointVector to = axes(0, 0, 0);
  to[kA6] = 11.0;
  const MotionSpeeds m = est.lin(5078, axes(0, 0, 0), to, 0.05, v, MotionUse::kCut, LinTurn{6.0, 2.0, 5.8});
  EXPECT_NEAR(m.orientation_scale, 0.05 / (6.0 / 150.0) / (1000.0 * v), 1e-12);
  EXPECT_NEAR(m.speed[kA6], 11.0 / (6.0 / 150.0), 1e-9);  // 275 deg/s
  EXPECT_EQ(m.limiting_axis, -1);
  const CycleTime t = est.estimate();
  EXPECT_TRUE(t.flags.empty());
  ASSERT_EQ(t.turns.size(), 1u);
  EXPECT_EQ(CycleTimeEstimator::message(t.turns[0], limits.orientation),
            "CLSF line 5078: the CLSF turns the tool axis 5.8 deg over 0.050 mm: at $VEL.ORI1/$VEL.ORI2 150 deg/s "
            "the controller slows the TCP to 0.0013 m/s there (-70 % of $VEL.CP 0.004 m/s; 1 motion)");
  // A LIN whose frame turns while its tool axis hardly does (the tracker's spin): the message says so,
  // with the CLSF's own turn of the axis beside it.
  CycleTimeEstimator spin(limits);
  spin.lin(24, axes(0, 0, 0), to, 0.005, v, MotionUse::kCut, LinTurn{1.2, 0.4, 0.01});
  const CycleTime s = spin.estimate();
  ASSERT_EQ(s.turns.size(), 1u);
  EXPECT_EQ(CycleTimeEstimator::message(s.turns[0], limits.orientation),
            "CLSF line 24: the tool frame turns 1.2 deg, mostly about the tool axis (the tracker's spin; the CLSF "
            "turns the axis 0.0 deg) over 0.005 mm: at $VEL.ORI1/$VEL.ORI2 150 deg/s the controller slows the TCP "
            "to 0.0006 m/s there (-85 % of $VEL.CP 0.004 m/s; 1 motion)");
  // Measured at $VEL.CP alone (the rule before) A6 would need 11 deg in 0.012 s: 917 deg/s, 1.52 x.
  EXPECT_GT(11.0 / (0.05 / (1000.0 * v)), limits.velocity[kA6]);
  // The same LIN with no turn is not slowed.
  CycleTimeEstimator straight(limits);
  EXPECT_EQ(straight.lin(1, axes(0, 0, 0), axes(0, 0.01, 0), 0.05, v, MotionUse::kCut).scale, 1.0);
  EXPECT_TRUE(straight.estimate().turns.empty());
}

// Where turn_may_lead() says no, the estimate given no turn is the estimate given the turn, bit for bit:
// random LINs whose turn and path put the orientation velocity on both sides of leading, nearly equal
// ones included, at feed and at the rapid velocity, and LINs that do not move the TCP.
TEST(CycleTime, ATurnThatCannotLeadChangesNothing) {
  const AxisLimits limits = axis_limits(example());
  CycleTimeEstimator given(limits), without(limits);
  std::srand(3);
  const auto uniform = [] { return std::rand() / (RAND_MAX + 1.0); };
  int skipped = 0, led = 0;
  JointVector from = axes(0, 0, 0);
  for (int i = 0; i < 20000; ++i) {
    JointVector to = from;
    for (int j = 0; j < kSpin; ++j) to[j] += 0.5 * (uniform() - 0.5);
    const double path = i % 50 == 0 ? 0.0 : std::pow(10.0, -3.0 + 3.0 * uniform());
    const double v = 0.001 + 0.05 * uniform();
    const double swivel = std::pow(10.0, -4.0 + 4.0 * uniform());
    const LinTurn turn{swivel, swivel * uniform(), swivel * uniform()};
    // The bound as the writer has it: a little above the larger angle, sometimes exactly it.
    const double bound = std::max(turn.swivel, turn.rotation) * (i % 2 == 0 ? 1.0 : 1.0 + 1e-6 * uniform());
    const MotionUse use = i % 7 == 0 ? MotionUse::kRapid : MotionUse::kCut;
    const MotionSpeeds a = given.lin(i, from, to, path, v, use, turn);
    const bool leads = without.turn_may_lead(path, v, bound);
    const MotionSpeeds b = without.lin(i, from, to, path, v, use, leads ? turn : LinTurn{});
    if (leads) {
      ++led;
    } else {
      ++skipped;
    }
    ASSERT_EQ(a.scale, b.scale) << i;
    ASSERT_EQ(a.orientation_scale, b.orientation_scale) << i;
    ASSERT_EQ(a.limiting_axis, b.limiting_axis) << i;
    ASSERT_EQ(a.speed, b.speed) << i;
    from = to;
  }
  const CycleTime ta = given.estimate(), tb = without.estimate();
  EXPECT_EQ(ta.total(), tb.total());
  EXPECT_EQ(ta.max_cut_speed, tb.max_cut_speed);
  ASSERT_EQ(ta.turns.size(), tb.turns.size());
  for (std::size_t i = 0; i < ta.turns.size(); ++i) {
    EXPECT_EQ(CycleTimeEstimator::message(ta.turns[i], limits.orientation),
              CycleTimeEstimator::message(tb.turns[i], limits.orientation));
  }
  EXPECT_GT(skipped, 2000);
  EXPECT_GT(led, 2000);
  EXPECT_FALSE(ta.turns.empty());
}
