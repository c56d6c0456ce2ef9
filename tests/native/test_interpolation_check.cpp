// The interpolation check (interpolation_check.hpp): a LIN replayed as the controller interpolates it.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "millcell/io/workcell_file.hpp"
#include "millcell/krl/interpolation_check.hpp"
#include "millcell/krl/krl_pose.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/start_search.hpp"
#include "millcell/motion/tracker.hpp"

using namespace millcell;

namespace {

const Workcell& cell() {
  static const Workcell wc =
      load_workcell(std::string(MILLCELL_SOURCE_DIR) + "/examples/workcells/idf_upv_kr15_2.toml");
  return wc;
}

// HOME with some controller axes changed (deg / mm).
JointVector home_with(std::initializer_list<std::pair<int, double>> axes) {
  JointVector a = cell().axes_from_joints(cell().home());
  for (const auto& [j, v] : axes) a[j] = v;
  return cell().joints_from_axes(a);
}

TEST(InterpolationCheck, NeighbouringTrackedPointsPass) {
  TrackerOptions options;
  PathTracker tracker(cell(), options);
  KinematicsData data;
  const Pose& X = forward_kinematics(cell(), data, cell().home());
  const Target t{X.translation() + Eigen::Vector3d(3.0, -2.0, 1.0), X.linear().col(2)};
  const JointVector q0 = cell().home();
  ASSERT_EQ(tracker.track(t).status, TrackStatus::kOk);
  InterpolationCheck check(cell(), options);
  const InterpolationResult r = check.lin(q0, tracker.q());
  EXPECT_TRUE(r.ok()) << to_string(r.fault);
  EXPECT_GE(r.samples, 2);
  EXPECT_LT(r.axis_deviation, check.options().axis_tolerance);
}

TEST(InterpolationCheck, TheSamePostureIsOneSampleOfNothing) {
  InterpolationCheck check(cell(), TrackerOptions{});
  const InterpolationResult r = check.lin(cell().home(), cell().home());
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.samples, 2);  // s = 1/2 and 1 at least
  EXPECT_EQ(r.axis_deviation, 0.0);
}

TEST(InterpolationCheck, A1AcrossItsLimitIsAJointLimit) {
  // A1 at -170 and +170 deg: the TCP's straight line passes behind the robot, where A1 turns through
  // -185 deg (its limit) on the way to -190 (the controller takes no 340 deg detour).
  InterpolationCheck check(cell(), TrackerOptions{});
  const InterpolationResult r = check.lin(home_with({{kA1, -170.0}}), home_with({{kA1, 170.0}}));
  EXPECT_EQ(r.fault, InterpolationFault::kJointLimit);
  EXPECT_EQ(r.joint, kA1);
  EXPECT_GT(r.s, 0.0);
  EXPECT_LT(r.s, 1.0);
}

TEST(InterpolationCheck, TheWristThroughZeroIsAFlip) {
  // HOME's A5 is -110.42 deg; a LIN to A5 = +30 deg must pass the wrist singularity (A5 = 0): the
  // controller's arm cannot stay on the branch.
  InterpolationCheck check(cell(), TrackerOptions{});
  const InterpolationResult r = check.lin(cell().home(), home_with({{kA5, 30.0}}));
  EXPECT_TRUE(r.fault == InterpolationFault::kFlip || r.fault == InterpolationFault::kSingular) << to_string(r.fault);
  EXPECT_GT(r.s, 0.0);
}

TEST(InterpolationCheck, SamplesAreFinerThanTheTableTurn) {
  // E2 turned by 30 deg with the arm's axes unchanged (the TCP swings about the table axis in {B}; in
  // the controller's LIN it goes straight while E2 turns linearly): at least 30 deg / sample_angle samples.
  InterpolationCheck check(cell(), TrackerOptions{});
  const InterpolationResult r = check.lin(cell().home(), home_with({{kTable, 30.0}}));
  EXPECT_TRUE(r.ok()) << to_string(r.fault) << " at s = " << r.s;
  EXPECT_EQ(r.samples, static_cast<int>(std::ceil(rad_from_deg(30.0) / check.options().sample_angle)));
}

TEST(InterpolationCheck, ACircTheArmFollowsAlonePasses) {
  // A 90 deg arc of 50 mm about a vertical axis near HOME's TCP, tracked with E1/E2 locked: the CIRC
  // through its half-way posture passes; with the auxiliary point equal to the start there is no circle.
  TrackerOptions options;
  options.lock_external = true;
  PathTracker tracker(cell(), options);
  KinematicsData data;
  const Pose X = forward_kinematics(cell(), data, cell().home());
  const Eigen::Vector3d c = X.translation() + Eigen::Vector3d(-50.0, 0.0, -200.0);
  std::vector<JointVector> q{cell().home()};
  for (const double deg : {0.0, 22.5, 45.0, 67.5, 90.0}) {
    const double a = rad_from_deg(deg);
    const Target t{c + 50.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), X.linear().col(2)};
    ASSERT_EQ(tracker.track(t).status, TrackStatus::kOk);
    q.push_back(tracker.q());
  }
  InterpolationCheck check(cell(), options);
  const InterpolationResult r = check.circ(q[1], q[3], q[5]);
  EXPECT_TRUE(r.ok()) << to_string(r.fault) << " at s = " << r.s;
  EXPECT_GE(r.samples, static_cast<int>(std::ceil(50.0 * kPi / 2.0 / check.options().sample_length)));
  EXPECT_EQ(check.circ(q[1], q[1], q[5]).fault, InterpolationFault::kOffPath);
}

}  // namespace

// A 300 mm LIN along the table's edge, 40 to 10 mm above it, the tool axis 5 deg above the horizontal
// pointing out over the edge: both ends are clear of the table, but half way along the controller's path
// (and the tracker's) the spindle holder dips into the table disk. With the collision checker the check
// names it; without, the motion passes (the post wrote such a LIN before).
TEST(InterpolationCheck, ACollisionAlongTheLinIsFound) {
  const Eigen::Vector3d axis(-0.7044160, -0.7044160, 0.0871557);
  CollisionChecker checker(cell(), default_collision_model(cell()));
  StartSearch search(cell(), TrackerOptions{});
  search.set_collision(&checker);
  const StartResult start = search.find(Target{Eigen::Vector3d(-450.0, 150.0, 40.0), axis}, cell().home());
  ASSERT_TRUE(start.found);
  PathTracker tracker(cell(), TrackerOptions{});
  tracker.reset(start.q);
  const TrackResult& end = tracker.track(Target{Eigen::Vector3d(-450.0, -150.0, 10.0), axis});
  ASSERT_EQ(end.status, TrackStatus::kOk);
  EXPECT_GT(checker.check(start.q).distance, 0.0);
  EXPECT_GT(checker.check(end.q).distance, 0.0);
  InterpolationCheck check(cell(), TrackerOptions{});
  EXPECT_TRUE(check.lin(start.q, end.q).ok());
  check.set_collision(&checker);
  const InterpolationResult r = check.lin(start.q, end.q);
  EXPECT_EQ(r.fault, InterpolationFault::kCollision);
  ASSERT_GE(r.capsule, 0);
  EXPECT_EQ(checker.model().capsules[static_cast<std::size_t>(r.capsule)].name, "spindle holder");
  EXPECT_GT(r.s, 0.0);  // strictly between the clear ends (the first colliding sample)
  EXPECT_LT(r.s, 1.0);
}

// LINs along and down to the table's edge (the geometry of ACollisionAlongTheLinIsFound), some colliding
// half way, some not: the check with its sample checks skipped where the start's clearance allows finds
// exactly what the check of every sample finds (fault, where, which capsule, samples), and does skip.
TEST(InterpolationCheck, SkippedSampleChecksNeverMissACollision) {
  const Eigen::Vector3d axis(-0.7044160, -0.7044160, 0.0871557);
  CollisionChecker checker(cell(), default_collision_model(cell()));
  StartSearch search(cell(), TrackerOptions{});
  search.set_collision(&checker);
  InterpolationCheck skipping(cell(), TrackerOptions{});
  InterpolationOptions every_sample;
  every_sample.skip_clear_samples = false;
  InterpolationCheck full(cell(), TrackerOptions{}, every_sample);
  skipping.set_collision(&checker);
  full.set_collision(&checker);
  int collisions = 0, clear = 0, skipped = 0;
  for (const double z0 : {200.0, 120.0, 60.0, 40.0}) {
    const StartResult start = search.find(Target{Eigen::Vector3d(-450.0, 150.0, z0), axis}, cell().home());
    ASSERT_TRUE(start.found) << z0;
    for (const double length : {1.0, 3.0, 20.0, 80.0, 150.0, 300.0}) {
      for (const double z1 : {z0, 40.0, 10.0}) {
        PathTracker tracker(cell(), TrackerOptions{});
        tracker.reset(start.q);
        const TrackResult& end = tracker.track(Target{Eigen::Vector3d(-450.0, 150.0 - length, z1), axis});
        if (end.status != TrackStatus::kOk) continue;
        const JointVector q1 = end.q;
        const InterpolationResult a = full.lin(start.q, q1);
        const double c0 = checker.check(start.q).distance;  // as the post does: the start checked as a point
        const InterpolationResult b = skipping.lin(start.q, q1);
        KinematicsData d0;
        forward_kinematics(cell(), d0, start.q);
        // No sample checked since: the start is still the checker's anchor.
        if (checker.clearance_bound(d0) == c0 - kClearMargin && b.samples > 1) ++skipped;
        EXPECT_EQ(a.fault, b.fault) << z0 << " " << length << " " << z1;
        EXPECT_EQ(a.s, b.s);
        EXPECT_EQ(a.capsule, b.capsule);
        EXPECT_EQ(a.samples, b.samples);
        (a.fault == InterpolationFault::kCollision ? collisions : clear) += 1;
      }
    }
  }
  EXPECT_GT(collisions, 0);
  EXPECT_GT(clear, 0);
  EXPECT_GT(skipped, 0);
}

// The tracked end (TrackedEnd: the tracker's frames, Jacobian and singular values of q1) changes no
// result: the same fault, sample, joint and deviation as the closed form's own end sample and bounds,
// on LINs along a tracked path and on LINs through the wrist singularity, where its singular values
// must not prove a sample regular.
TEST(InterpolationCheck, TheTrackedEndChangesNoResult) {
  InterpolationCheck plain(cell(), TrackerOptions{});
  InterpolationCheck tracked_end(cell(), TrackerOptions{});
  auto same = [&](const JointVector& q0, const JointVector& q1, const TrackedEnd& end) {
    const InterpolationResult a = plain.lin(q0, q1);
    const InterpolationResult b = tracked_end.lin(q0, q1, &end);
    EXPECT_EQ(a.fault, b.fault);
    EXPECT_EQ(a.s, b.s);
    EXPECT_EQ(a.joint, b.joint);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.axis_deviation, b.axis_deviation);
    return a.fault;
  };
  auto end_of = [](const PathTracker& t) {
    return TrackedEnd{&t.frames(), std::sqrt(t.conditioning().l_min), std::sqrt(t.conditioning().l_max)};
  };
  PathTracker tracker(cell(), TrackerOptions{});
  KinematicsData data;
  const Pose X = forward_kinematics(cell(), data, cell().home());
  JointVector q0 = cell().home();
  int lins = 0;
  for (int i = 1; i <= 200; ++i) {  // 1 mm steps, the tool axis tilting 0.2 deg per step
    const double a = 0.0035 * i;
    const Eigen::Vector3d z = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * X.linear().col(2);
    const Target t{X.translation() + Eigen::Vector3d(i, 0.3 * i, 0.0), z};
    if (tracker.track(t).status != TrackStatus::kOk) break;
    EXPECT_EQ(same(q0, tracker.q(), end_of(tracker)), InterpolationFault::kNone);
    q0 = tracker.q();
    ++lins;
  }
  EXPECT_EQ(lins, 200);
  // A5 from -2 deg to +0.05 .. +2 deg: the LIN passes the wrist singularity near its end or its middle.
  std::vector<InterpolationFault> faults;
  for (const double a5 : {0.05, 0.2, 0.5, 2.0}) {
    const JointVector from = home_with({{kA5, -2.0}});
    const JointVector to = home_with({{kA5, a5}});
    KinematicsData frames;
    tcp_jacobian(cell(), frames, to);
    const Eigen::JacobiSVD<ArmJacobian> svd(
        arm_jacobian(frames).array().colwise() *
        (Eigen::Matrix<double, 6, 1>() << Eigen::Vector3d::Constant(1.0 / cell().characteristic_length()),
         Eigen::Vector3d::Ones())
            .finished()
            .array());
    faults.push_back(same(from, to, TrackedEnd{&frames, svd.singularValues()[5], svd.singularValues()[0]}));
  }
  EXPECT_NE(std::count(faults.begin(), faults.end(), InterpolationFault::kNone), 4);
}

// The largest deviation is acos of the smallest cosine: acos decreases (checked here on the doubles
// below 1, where the samples' cosines lie), and only cosines below cos(tolerance) need their own acos.
TEST(InterpolationCheck, TheToolAxisDeviationIsDecidedAtTheTolerance) {
  double c = 1.0;
  double last = std::acos(c);
  for (int i = 0; i < 200000; ++i) {
    c = std::nextafter(c, 0.0) - (i % 7) * 1e-13;
    const double a = std::acos(c);
    ASSERT_GE(a, last) << "acos increases at c = " << c;
    last = a;
  }
  // A5 and A6 turning together: the tool axis leaves the great circle between its ends.
  const JointVector q0 = home_with({{kA5, -100.0}});
  const JointVector q1 = home_with({{kA5, -95.0}, {kA4, 5.0}, {kA6, 85.0}});
  InterpolationOptions lenient;
  lenient.axis_tolerance = 0.5;
  const double d = InterpolationCheck(cell(), TrackerOptions{}, lenient).lin(q0, q1).axis_deviation;
  ASSERT_GT(d, 1e-5) << to_string(InterpolationCheck(cell(), TrackerOptions{}, lenient).lin(q0, q1).fault);
  for (const double f : {1.0 - 1e-6, 1.0 + 1e-6}) {
    InterpolationOptions o;
    o.axis_tolerance = f * d;
    const InterpolationResult r = InterpolationCheck(cell(), TrackerOptions{}, o).lin(q0, q1);
    EXPECT_EQ(r.fault, f < 1.0 ? InterpolationFault::kOffPath : InterpolationFault::kNone) << f;
    if (f > 1.0) {
      EXPECT_EQ(r.axis_deviation, d);
    }
  }
}
