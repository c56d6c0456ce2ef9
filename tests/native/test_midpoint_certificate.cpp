// The midpoint certificate (midpoint_certificate.hpp): a two-sample LIN's midpoint proven from its
// tracked end gives the interpolation check the results of the solved midpoint, bit for bit.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "../support/krl_fixtures.hpp"
#include "millcell/krl/interpolation_check.hpp"
#include "millcell/krl/midpoint_certificate.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/tracker.hpp"

using namespace millcell;

namespace {

const Workcell& cell() { return millcell::testing::example(); }

// The end of a LIN as the post hands it over: q1's frames and Jacobian, its homogenised arm Jacobian's
// extreme singular values.
struct End {
  KinematicsData frames;
  TrackedEnd tracked;
  explicit End(const JointVector& q1) {
    tcp_jacobian(cell(), frames, q1);
    Eigen::Matrix<double, 6, 1> h;
    h << Eigen::Vector3d::Constant(1.0 / cell().characteristic_length()), Eigen::Vector3d::Ones();
    const Eigen::JacobiSVD<ArmJacobian> svd(arm_jacobian(frames).array().colwise() * h.array());
    tracked = TrackedEnd{&frames, svd.singularValues()[5], svd.singularValues()[0]};
  }
};

// Two checks, solving every midpoint or proving it where it can, each with its own collision checker;
// every LIN given to both must come out the same, and leave both checkers' anchors the same.
struct Pair {
  CollisionChecker solved_checker{cell(), default_collision_model(cell())};
  CollisionChecker proven_checker{cell(), default_collision_model(cell())};
  InterpolationCheck solved;
  InterpolationCheck proven;
  int lins = 0, faults = 0;
  explicit Pair(bool collisions)
      : solved(cell(), TrackerOptions{},
               [] {
                 InterpolationOptions o;
                 o.certify_midpoint = false;
                 return o;
               }()),
        proven(cell(), TrackerOptions{}) {
    if (collisions) {
      solved.set_collision(&solved_checker);
      proven.set_collision(&proven_checker);
    }
  }
  // anchor: the posture checked exactly last (the post's last written point, or one further back)
  void lin(const JointVector& q0, const JointVector& q1, const JointVector& anchor) {
    EXPECT_EQ(solved_checker.check(anchor).distance, proven_checker.check(anchor).distance);
    const End end(q1);
    const InterpolationResult a = solved.lin(q0, q1, &end.tracked);
    const InterpolationResult b = proven.lin(q0, q1, &end.tracked);
    ASSERT_EQ(a.fault, b.fault) << to_string(a.fault) << " / " << to_string(b.fault) << " at LIN " << lins;
    EXPECT_EQ(a.s, b.s);
    EXPECT_EQ(a.joint, b.joint);
    EXPECT_EQ(a.capsule, b.capsule);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.axis_deviation, b.axis_deviation);
    EXPECT_EQ(solved_checker.clearance_bound(end.frames), proven_checker.clearance_bound(end.frames));
    ++lins;
    if (!a.ok()) ++faults;
  }
};

}  // namespace

TEST(MidpointCertificate, TheExampleCellHasItsGeometry) {
  EXPECT_TRUE(MidpointCertificate(cell(), 2e-3, 0.2).enabled());
  // The TCP off the spin axis: the bounds do not hold, nothing is proven.
  std::array<Link, kNumJoints> links = cell().links();
  links[kSpin].a = 1.0;
  const Workcell off(links, cell().axes_from_joints(cell().home()), cell().characteristic_length(), cell().X_BP());
  EXPECT_FALSE(MidpointCertificate(off, 2e-3, 0.2).enabled());
}

// Random LINs anywhere in the joint ranges (a quarter with an axis within 1e-9 .. 1e-4 rad of a limit at
// both ends, a fifth across the wrist singularity, others on other branches or into the table), of
// moves from 1e-5 to 0.05 rad per axis with the table, the track and the spin moving too, the collision
// checker anchored at the start or beyond the end: the same results and the same anchors with and
// without the certificate, which proves about a quarter of them. Weakening the joint-limit margin, the
// frames' motion in the clearance bound or the branch and singular tests makes it fail.
// MILLCELL_STRESS_LINS=1000000 makes it a stress run (about 30 s; 2 x 10^6 LINs gave no difference).
TEST(MidpointCertificate, ProvenMidpointsChangeNoResult) {
  const char* stress = std::getenv("MILLCELL_STRESS_LINS");
  const int lins = stress != nullptr ? std::atoi(stress) : 20000;
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const bool collisions : {false, true}) {
    Pair pair(collisions);
    for (int n = 0; n < lins; ++n) {
      JointVector q0;
      for (int j = 0; j < kNumJoints; ++j) {
        const double lo = std::max(cell().lower()[j], -4.0), hi = std::min(cell().upper()[j], 4.0);
        q0[j] = lo + (hi - lo) * unit(rng);
      }
      if (n % 3 == 0) q0.segment<kNumArmJoints>(kFirstArmJoint) = cell().home().segment<kNumArmJoints>(kFirstArmJoint);
      if (n % 5 == 0) q0[kA5] = 0.05 * (unit(rng) - 0.5);  // near the wrist singularity
      const double scale = std::pow(10.0, -5.0 + 3.7 * unit(rng));
      JointVector q1 = q0;
      for (int j = kA1; j <= kA6; ++j) q1[j] += scale * (2.0 * unit(rng) - 1.0);
      q1[kTable] += 0.5 * scale * (2.0 * unit(rng) - 1.0);
      q1[kTrack] += 100.0 * scale * (2.0 * unit(rng) - 1.0);
      q1[kSpin] += unit(rng) - 0.5;
      if (n % 4 == 1) {  // an arm axis at both ends within 1e-9 .. 1e-4 rad of a limit
        const int j = kA1 + static_cast<int>(6.0 * unit(rng)) % 6;
        const double gap = std::pow(10.0, -9.0 + 5.0 * unit(rng));
        const bool up = unit(rng) < 0.5;
        q0[j] = up ? cell().upper()[j] - gap : cell().lower()[j] + gap;
        q1[j] = up ? cell().upper()[j] - gap * unit(rng) : cell().lower()[j] + gap * unit(rng);
      }
      // The checker's anchor: q0 as the post checks it, or a posture beyond q1 (a path turning back).
      const JointVector anchor = n % 2 == 0 ? q0 : JointVector(q1 + 3.0 * unit(rng) * (q1 - q0));
      pair.lin(q0, q1, anchor);
    }
    EXPECT_EQ(pair.lins, lins);
    EXPECT_GT(pair.faults, lins / 4) << collisions;  // the bounds meet limits, flips, singular and colliding LINs
    EXPECT_GT(pair.proven.certified_midpoints(), lins / 5) << collisions;
    EXPECT_EQ(pair.solved.certified_midpoints(), 0);
  }
}

// A tracked 1 mm raster line with the tool axis tilting, as the post checks it: every midpoint proven.
TEST(MidpointCertificate, ATrackedPathIsProvenThroughout) {
  PathTracker tracker(cell(), TrackerOptions{});
  CollisionChecker checker(cell(), default_collision_model(cell()));
  InterpolationCheck check(cell(), TrackerOptions{});
  check.set_collision(&checker);
  KinematicsData data;
  const Pose X = forward_kinematics(cell(), data, cell().home());
  JointVector q0 = cell().home();
  int lins = 0;
  for (int i = 1; i <= 200; ++i) {
    const Eigen::Vector3d z = Eigen::AngleAxisd(0.0035 * i, Eigen::Vector3d::UnitX()) * X.linear().col(2);
    ASSERT_EQ(tracker.track(Target{X.translation() + Eigen::Vector3d(i, 0.3 * i, 0.0), z}).status, TrackStatus::kOk);
    ASSERT_GT(checker.check(q0).distance, 0.0);
    const TrackedEnd end{&tracker.frames(), std::sqrt(tracker.conditioning().l_min),
                         std::sqrt(tracker.conditioning().l_max)};
    EXPECT_TRUE(check.lin(q0, tracker.q(), &end).ok());
    q0 = tracker.q();
    ++lins;
  }
  EXPECT_EQ(check.certified_midpoints(), lins);
}
