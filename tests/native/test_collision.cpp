// The collision check against an independent computation (brute-force sampling of capsule points, the
// obstacles' distances written out here) and the [[collision]] table (motion/collision, io/collision_file).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

#include "millcell/core/error.hpp"
#include "millcell/core/kinematics.hpp"
#include "millcell/io/workcell_file.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/start_search.hpp"
#include "millcell/motion/tracker.hpp"
#include "millcell/report/report.hpp"

namespace millcell {
namespace {

const std::string kWorkcell = std::string(MILLCELL_SOURCE_DIR) + "/examples/workcells/idf_upv_kr15_2.toml";

// Unsigned distance of a point to a solid box / cylinder (0 inside), the textbook clamp way; inside, the
// depth as the distance to the nearest face. Independent of collision.cpp's signed-distance functions.
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = p.cwiseMax(lo).cwiseMin(hi);
  if ((c - p).norm() > 0.0) return (c - p).norm();
  double depth = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) depth = std::min({depth, p[i] - lo[i], hi[i] - p[i]});
  return -depth;
}

double cylinder_distance(const Eigen::Vector3d& p, double radius, double thickness) {
  const double rho = std::sqrt(p.x() * p.x() + p.y() * p.y());
  const double cr = std::min(rho, radius);
  const double cz = std::clamp(p.z(), -thickness, 0.0);
  const double d = std::sqrt((rho - cr) * (rho - cr) + (p.z() - cz) * (p.z() - cz));
  if (d > 0.0) return d;
  return -std::min({radius - rho, -p.z(), p.z() + thickness});
}

// The capsule's distance by sampling 20001 points of its axis (the sphere swept along it).
template <class F>
double sampled(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, F distance) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 20000; ++i) best = std::min(best, distance(a + (b - a) * (static_cast<double>(i) / 20000.0)));
  return best - r;
}

TEST(Collision, CapsuleDistancesEqualBruteForceSampling) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-900.0, 900.0);
  std::uniform_real_distribution<double> ur(5.0, 150.0);
  const Eigen::Vector3d lo(-300, -200, 0), hi(250, 300, 400);
  double worst_box = 0.0, worst_disk = 0.0, worst_plane = 0.0;
  int inside = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng) * 0.6), b(u(rng), u(rng), u(rng) * 0.6);
    const double r = ur(rng);
    const double step = (b - a).norm() / 20000.0;  // the sampling's own error bound
    const double box = capsule_box_distance(a, b, r, lo, hi);
    const double box_ref = sampled(a, b, r, [&](const Eigen::Vector3d& p) { return box_distance(p, lo, hi); });
    worst_box = std::max(worst_box, std::abs(box - box_ref) - step);
    const double disk = capsule_disk_distance(a, b, r, 500.0, 80.0);
    const double disk_ref =
        sampled(a, b, r, [&](const Eigen::Vector3d& p) { return cylinder_distance(p, 500.0, 80.0); });
    worst_disk = std::max(worst_disk, std::abs(disk - disk_ref) - step);
    const double plane = capsule_plane_distance(a, b, r);
    worst_plane = std::max(worst_plane,
                           std::abs(plane - sampled(a, b, r, [](const Eigen::Vector3d& p) { return p.z(); })) - step);
    inside += box < 0.0 || disk < 0.0;
  }
  EXPECT_LT(worst_box, 1e-4);
  EXPECT_LT(worst_disk, 1e-4);
  EXPECT_LT(worst_plane, 1e-9);
  EXPECT_GT(inside, 40);  // both signs were exercised
}

TEST(Collision, CheckerIsTheMinimumOverEveryCapsuleAndObstacle) {
  const Workcell wc = load_workcell(kWorkcell);
  CollisionModel model = load_workcell_file(kWorkcell).collision;
  EXPECT_TRUE(model.defaults);  // the example workcell has no [[collision]] table
  model.scene.has_part_box = true;
  model.scene.X_BP = Pose(Eigen::Translation3d(40, -30, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  model.scene.box_min = Eigen::Vector3d(-250, -250, 0);
  model.scene.box_max = Eigen::Vector3d(250, 250, 300);
  CollisionChecker checker(wc, model);
  KinematicsData data;
  std::mt19937 rng(11);
  int collisions = 0;
  for (int k = 0; k < 60; ++k) {
    JointVector q = wc.home();
    std::uniform_real_distribution<double> du(-0.6, 0.6);
    for (int j = kA1; j <= kA6; ++j) q[j] += du(rng);
    q[kTable] += 3 * du(rng);
    std::vector<int> colliding;
    const Clearance c = checker.check(q, &colliding);
    forward_kinematics(wc, data, q);
    double best = std::numeric_limits<double>::infinity();
    std::vector<int> expected;
    const Pose X_PB = model.scene.X_BP.inverse();
    for (std::size_t i = 0; i < model.capsules.size(); ++i) {
      const Capsule& cap = model.capsules[i];
      const Pose& X = data.X_BF[static_cast<std::size_t>(cap.link + 1)];
      const Eigen::Vector3d a = X * cap.a, b = X * cap.b;
      double d = sampled(a, b, cap.radius, [&](const Eigen::Vector3d& p) { return cylinder_distance(p, 500.0, 80.0); });
      d = std::min(d, sampled(a, b, cap.radius, [&](const Eigen::Vector3d& p) {
                     return box_distance(X_PB * p, model.scene.box_min, model.scene.box_max);
                   }));
      if (cap.plane) d = std::min(d, std::min(a.z(), b.z()) - cap.radius);
      if (d < 0.0) expected.push_back(static_cast<int>(i));
      best = std::min(best, d);
    }
    EXPECT_NEAR(c.distance, best, 0.05) << "posture " << k;
    EXPECT_EQ(colliding, expected) << "posture " << k;
    collisions += !colliding.empty();
  }
  EXPECT_GT(collisions, 0);
  EXPECT_LT(collisions, 60);
}

// A PTP's sweep (every axis at once, linearly in axis space) against dense sampling: 10,000 postures
// along each of 40 motions between the collision-free start postures of random low targets over the table
// (tip 10 to 40 mm above it, the tool axis 5 to 60 deg above the horizontal), where the arm comes close
// to the table. Every motion that dense sampling finds more than 2 mm deep in a collision (the sweep's
// smallest step) is found, and what the sweep reports is a real collision no deeper than the deepest.
TEST(Collision, PtpSweepFindsWhatDenseSamplingFinds) {
  const Workcell wc = load_workcell(kWorkcell);
  CollisionChecker checker(wc, load_workcell_file(kWorkcell).collision);
  StartSearch search(wc, TrackerOptions{});
  search.set_collision(&checker);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto low_start = [&] {
    for (;;) {
      const double az = 2.0 * kPi * u(rng), el = rad_from_deg(5.0 + 55.0 * u(rng));
      const Target t{Eigen::Vector3d(900.0 * u(rng) - 450.0, 900.0 * u(rng) - 450.0, 10.0 + 30.0 * u(rng)),
                     Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el))};
      const StartResult r = search.find(t, wc.home());
      if (r.found && checker.check(r.q).distance > 0.0) return r.q;
    }
  };
  int colliding = 0, free = 0;
  long sweep_samples = 0;
  for (int k = 0; k < 40; ++k) {
    const JointVector q0 = low_start(), q1 = low_start();
    double dense = std::numeric_limits<double>::infinity();
    for (int i = 1; i < 10000; ++i) {
      dense = std::min(dense, checker.check(q0 + (q1 - q0) * (static_cast<double>(i) / 10000.0)).distance);
    }
    const SweepClearance sweep = checker.check_ptp(q0, q1);
    sweep_samples += sweep.samples;
    if (dense < -2.0) {
      EXPECT_LT(sweep.clearance.distance, 0.0) << "motion " << k << ": dense " << dense;
    }
    if (sweep.clearance.distance < 0.0) {
      EXPECT_GE(sweep.clearance.distance, dense - 1.0) << "motion " << k;  // (dense sampling moves < 1 mm a step)
      EXPECT_NEAR(checker.check(q0 + (q1 - q0) * sweep.s).distance, sweep.clearance.distance, 1e-9);
      ++colliding;
    } else {
      EXPECT_GT(dense, -2.0) << "motion " << k;
      ++free;
    }
  }
  EXPECT_GT(colliding, 3);
  EXPECT_GT(free, 3);
  std::printf("PTP sweeps: %d colliding, %d free, %.0f postures checked per sweep (dense: 9,999)\n", colliding, free,
              static_cast<double>(sweep_samples) / 40.0);
}

TEST(Collision, TheCollisionTableAndItsErrors) {
  const Workcell wc = load_workcell(kWorkcell);
  const std::string base = "[table]\nradius = 450.0\nthickness = 60.0\n";
  const CollisionModel m = parse_collision_model(base + R"([[collision]]
name = "spindle"
link = "A6"
radius = 55.0
from = [0.0, 0.0, 0.0]
to = [0.0, 0.0, 300.0]
plane = true
[[collision]]
name = "forearm"
link = "A4"
radius = 90.0
)",
                                                 "cell.toml", wc);
  EXPECT_FALSE(m.defaults);
  ASSERT_EQ(m.capsules.size(), 2u);
  EXPECT_EQ(m.capsules[0].name, "spindle");
  EXPECT_EQ(m.capsules[0].link, kA6);
  EXPECT_EQ(m.capsules[0].b, Eigen::Vector3d(0, 0, 300));
  EXPECT_TRUE(m.capsules[0].plane);
  EXPECT_EQ(m.capsules[1].b, Eigen::Vector3d::Zero());  // the DH segment: ends at the link's frame origin
  EXPECT_NEAR(m.capsules[1].a.norm(), 600.0, 1e-9);     // A4's d = -600
  EXPECT_DOUBLE_EQ(m.scene.table_radius, 450.0);
  const CollisionModel d = parse_collision_model(base, "cell.toml", wc);
  EXPECT_TRUE(d.defaults);
  EXPECT_DOUBLE_EQ(d.scene.table_radius, 450.0);  // the [table] still applies to the defaults
  auto message = [&](const std::string& text) {
    try {
      parse_collision_model(text, "cell.toml", wc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("[[collision]]\nname = \"x\"\nlink = \"A4\"\nradius = -1.0\n"),
            "cell.toml:4: collision[0].radius: must be > 0 [mm]");
  EXPECT_EQ(message("[[collision]]\nname = \"x\"\nlink = \"E1\"\nradius = 1.0\n"),
            "cell.toml:3: collision[0].link: 'E1' is not an arm link (A1 .. A6 or spin)");
  EXPECT_EQ(message("[[collision]]\nname = \"x\"\nlink = \"A4\"\nradius = 1.0\nwidth = 2\n"),
            "cell.toml:5: collision[0].width: unknown key");
  EXPECT_EQ(message("[table]\nradius = 0\n"), "cell.toml:2: table.radius: must be > 0 [mm]");
  // Regression: 100,000 capsules made a post 437 times slower; more than 1,000 are refused, naming the
  // file, the key and the limit; 1,000 are a model.
  std::string many;
  for (int i = 0; i < 1000; ++i) many += "[[collision]]\nname = \"c\"\nlink = \"A4\"\nradius = 1.0\n";
  EXPECT_EQ(parse_collision_model(many, "cell.toml", wc).capsules.size(), kMaxCapsules);
  many += "[[collision]]\nname = \"c\"\nlink = \"A4\"\nradius = 1.0\n";
  EXPECT_EQ(message(many),
            "cell.toml:1: collision: 1001 capsules: at most 1000 (an arm's model needs tens; every one "
            "is checked at every point)");
}

TEST(Collision, TheDocumentedDefaultsAreTheBuiltInModel) {
  const Workcell wc = load_workcell(kWorkcell);
  std::ifstream in(kWorkcell);
  std::string line, text;
  bool on = false;
  while (std::getline(in, line)) {
    if (line.find("# The built-in defaults, written out") == 0)
      on = true;
    else if (on && line.rfind("# ", 0) == 0)
      text += line.substr(2) + "\n";
  }
  const CollisionModel written = parse_collision_model(text, "documented defaults", wc);
  const CollisionModel built_in = default_collision_model(wc);
  ASSERT_EQ(written.capsules.size(), built_in.capsules.size());
  for (std::size_t i = 0; i < written.capsules.size(); ++i) {
    const Capsule& w = written.capsules[i];
    const Capsule& b = built_in.capsules[i];
    EXPECT_EQ(w.name, b.name);
    EXPECT_EQ(w.link, b.link) << w.name;
    EXPECT_DOUBLE_EQ(w.radius, b.radius) << w.name;
    EXPECT_EQ(w.plane, b.plane) << w.name;
    EXPECT_LT((w.a - b.a).norm(), 0.01) << w.name;
    EXPECT_LT((w.b - b.b).norm(), 0.01) << w.name;
  }
}

// The example cell, for the checker's motion bound and lower bounds.
const Workcell& moved_cell() {
  static const Workcell wc = load_workcell(kWorkcell);
  return wc;
}

// The bound behind the skipped sample checks: no posture's clearance is less than a checked posture's
// minus CollisionChecker::motion_bound between them (up to the golden-section search's 1e-6 of a segment).
TEST(CollisionChecker, MotionBoundBoundsTheChangeOfClearance) {
  CollisionChecker checker(moved_cell(), default_collision_model(moved_cell()));
  const JointVector lo = moved_cell().lower(), hi = moved_cell().upper();
  std::srand(28);
  auto random_posture = [&] {
    JointVector q = moved_cell().home();
    for (int j = 0; j < kNumJoints; ++j) {
      const double u = static_cast<double>(std::rand()) / RAND_MAX;
      const double a = std::isfinite(lo[j]) ? std::max(lo[j], -3.0) : -3.0;
      const double b = std::isfinite(hi[j]) ? std::min(hi[j], 3.0) : 3.0;
      q[j] = j == kTrack ? -1000.0 + 2000.0 * u : a + (b - a) * u;
    }
    return q;
  };
  int pairs = 0;
  for (int k = 0; k < 2000; ++k) {
    const JointVector a = random_posture();
    JointVector b = a;
    const double scale = k % 2 == 0 ? 0.01 : 0.1;
    for (int j = 0; j < kNumJoints; ++j) b[j] += scale * (static_cast<double>(std::rand()) / RAND_MAX - 0.5);
    const double ca = checker.check(a).distance, cb = checker.check(b).distance;
    EXPECT_GE(cb, ca - checker.motion_bound(a, b) - 1e-3) << k;
    ++pairs;
  }
  EXPECT_EQ(pairs, 2000);
}

// A checker that needs only whether postures collide (no trace, no report: exact_clearances false) on a
// path of tracked points down to and into the table: the same colliding capsules at every point, every
// collision with its exact clearance, and where it skipped the distances a positive lower bound of them.
TEST(CollisionChecker, LowerBoundsFindEveryCollisionTheExactCheckFinds) {
  const Eigen::Vector3d axis(-0.7044160, -0.7044160, 0.0871557);
  CollisionModel lazy_model = default_collision_model(moved_cell());
  lazy_model.exact_clearances = false;
  CollisionChecker exact(moved_cell(), default_collision_model(moved_cell())), lazy(moved_cell(), lazy_model);
  StartSearch search(moved_cell(), TrackerOptions{});
  search.set_collision(&exact);
  const StartResult start = search.find(Target{Eigen::Vector3d(-450.0, 150.0, 120.0), axis}, moved_cell().home());
  ASSERT_TRUE(start.found);
  PathTracker tracker(moved_cell(), TrackerOptions{});
  tracker.reset(start.q);
  int bounds = 0, collisions = 0, points = 0;
  std::vector<int> a, b;
  for (int k = 0; k <= 600; ++k) {  // 0.5 mm steps along the edge, down from 120 to -30 mm
    const TrackResult& r = tracker.track(Target{Eigen::Vector3d(-450.0, 150.0 - 0.5 * k, 120.0 - 0.25 * k), axis});
    if (r.status != TrackStatus::kOk) break;
    ++points;
    const Clearance ce = exact.check(r.q, &a), cl = lazy.check(r.q, &b);
    EXPECT_EQ(a, b) << k;
    if (cl.capsule < 0) {
      ++bounds;
      EXPECT_GT(cl.distance, 0.0) << k;
      EXPECT_LE(cl.distance, ce.distance) << k;
    } else {
      EXPECT_EQ(cl.distance, ce.distance) << k;
    }
    if (!a.empty()) ++collisions;
  }
  EXPECT_GT(points, 300);
  EXPECT_GT(bounds, 0);
  EXPECT_GT(collisions, 0);
}

// The widened bound's pass also gives clearance_bound(data) bit for bit, and a check handed that bound
// decides, and reports, as one that computes it: along a path into a collision and out of it, with two
// checkers fed the same postures.
TEST(CollisionChecker, TheWidenedPassGivesThePlainBound) {
  const Eigen::Vector3d axis(-0.7044160, -0.7044160, 0.0871557);
  CollisionModel lazy_model = default_collision_model(moved_cell());
  lazy_model.exact_clearances = false;
  CollisionChecker own(moved_cell(), lazy_model), handed(moved_cell(), lazy_model);
  StartSearch search(moved_cell(), TrackerOptions{});
  const StartResult start = search.find(Target{Eigen::Vector3d(-450.0, 150.0, 120.0), axis}, moved_cell().home());
  ASSERT_TRUE(start.found);
  PathTracker tracker(moved_cell(), TrackerOptions{});
  tracker.reset(start.q);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.01);
  KinematicsData data;
  std::vector<int> a, b;
  int handed_bounds = 0, exact_checks = 0;
  for (int k = 0; k <= 600; ++k) {
    const double z = k <= 300 ? 120.0 - 0.5 * k : -30.0 + 0.5 * (k - 300);  // down into the table and up
    const TrackResult& r = tracker.track(Target{Eigen::Vector3d(-450.0, 150.0 - 0.25 * k, z), axis});
    if (r.status != TrackStatus::kOk) break;
    forward_kinematics(moved_cell(), data, r.q);
    CollisionChecker::FrameMotion motion;
    for (std::size_t g = 0; g < motion.t.size(); ++g) {
      motion.t[g] = 10.0 * u(rng);
      motion.r[g] = u(rng);
    }
    double plain = 0.0;
    const double widened = handed.clearance_bound(data, motion, &plain);
    const double expected = handed.clearance_bound(data);
    ASSERT_EQ(std::memcmp(&plain, &expected, sizeof plain), 0) << k;
    if (std::isfinite(plain)) {
      EXPECT_LE(widened, plain) << k;
      ++handed_bounds;
    }
    const Clearance c_own = own.check_frames(data, &a), c_handed = handed.check_frames(data, &b, plain);
    EXPECT_EQ(a, b) << k;
    EXPECT_EQ(c_own.distance, c_handed.distance) << k;
    EXPECT_EQ(c_own.capsule, c_handed.capsule) << k;
    if (c_own.capsule >= 0 || !(c_own.distance > 0.0)) ++exact_checks;
  }
  EXPECT_GT(handed_bounds, 300);
  EXPECT_GT(exact_checks, 10);
}

}  // namespace
}  // namespace millcell
