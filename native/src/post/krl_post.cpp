// KrlPost: the NX post's motion path (post.hpp). Each CL motion is placed in B through the part frame,
// tracked by the PathTracker (redundancy resolution) and handed to the sinks (sink.hpp) as one realised
// point, its forward kinematics computed once. A LIN the controller's interpolation would fail gets
// tracked points inserted (bisection). Arcs: post_arc.cpp.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "checked_input.hpp"
#include "millcell/core/error.hpp"
#include "millcell/core/format.hpp"
#include "millcell/io/atomic_file.hpp"
#include "millcell/motion/motion_time.hpp"
#include "millcell/post/job_collector.hpp"
#include "millcell/post/post.hpp"
#include "millcell/post/post_settings.hpp"
#include "millcell/post/trace_sink.hpp"

namespace millcell {
namespace {

TrackerOptions arm_only(TrackerOptions options) {
  options.lock_external = true;
  return options;
}

}  // namespace

KrlPost::KrlPost(std::shared_ptr<const Workcell> wc, PostOptions options)
    : wc_(std::move(wc)),
      options_(std::move(options)),
      X_BP_(options_.override_part ? options_.X_BP : wc_->X_BP()),
      krl_(wc_, options_.krl),
      tracker_(*wc_, options_.tracker),
      arm_only_(*wc_, arm_only(options_.tracker)),
      start_(*wc_, options_.tracker),
      interpolation_(*wc_, options_.tracker, options_.interpolation),
      collisions_(*wc_, options_.collect ? nullptr : options_.collision) {
  check_post_options(options_);
  if (options_.collision && options_.collision->scene.has_part_box && !options_.collect) {
    const CollisionScene& box = options_.collision->scene;
    const std::string why = stock_beyond_reach(*wc_, X_BP_, box.box_min, box.box_max);
    if (!why.empty()) throw InputError(why);
  }
  if (options_.collect) {
    if (!options_.trace_path.empty() || !options_.report_dir.empty()) {
      throw InputError("post: a collecting post writes no trace and no report");
    }
    add(std::make_unique<JobCollector>(options_.collect, wc_, options_.tracker, options_.collision, X_BP_));
    add(std::make_unique<SummarySink>(summary_, options_.tracker.singular_threshold));
    tracking_ = false;
    return;
  }
  start_.set_collision(collisions_.checker());          // fresh starts avoid colliding postures
  interpolation_.set_collision(collisions_.checker());  // and the controller's path between points is checked
  add_sinks();
}

// The KRL writer first, then the summary, the trace and the report (the order their files are staged).
void KrlPost::add_sinks() {
  sinks_.push_back(&krl_);
  add(std::make_unique<SummarySink>(summary_, options_.tracker.singular_threshold));
  // No output may be an input, by file identity (the workcell, the CLSF, the .def).
  std::vector<std::filesystem::path> inputs{path_from_utf8(wc_->source())};
  for (const std::string& input : options_.inputs) inputs.push_back(path_from_utf8(input));
  for (const std::filesystem::path& input : inputs) krl_.program().outputs().protect(input);
  // The trace is staged with the first row (no file before the first write); its path is checked now.
  if (!options_.trace_path.empty()) {
    add(std::make_unique<TraceSink>(wc_, options_.trace_path, inputs, krl_.program().outputs(), krl_.speeds()));
  }
  if (!options_.report_dir.empty()) {
    if (options_.report.program.empty()) options_.report.program = options_.krl.name + ".src";
    auto report = std::make_unique<ReportSink>(wc_, options_.collision, options_.report_dir, options_.report,
                                               options_.tracker, krl_, summary_);
    report_ = report.get();
    add(std::move(report));
  }
}

KrlPost::~KrlPost() { discard(); }

void KrlPost::add(std::unique_ptr<PostSink> sink) {
  sinks_.push_back(sink.get());
  owned_.push_back(std::move(sink));
}

void KrlPost::operation() {
  check_operation_size();
  ++summary_.operations;
  fresh_ = true;
  operation_start_bytes_ = krl_.program().bytes();
  operation_line_ = 0;
}

// An operation larger than the controller's program memory cannot be loaded even part by part.
void KrlPost::check_operation_size() {
  const KrlProgram& program = krl_.program();
  const std::size_t bytes = program.bytes() - operation_start_bytes_;
  const std::size_t memory = options_.krl.memory_bytes;
  if (summary_.operations == 0 || bytes <= memory) return;
  summary_.warnings.push_back("operation " + std::to_string(summary_.operations) + " (from CLSF line " +
                              std::to_string(operation_line_) + "): " + std::to_string(bytes) +
                              " bytes of KRL, more than the " + to_string(program.generation()) +
                              "'s program memory (" + std::to_string(memory) +
                              " bytes, memory_bytes): it cannot be loaded even part by part; stream it (KUKA.CNC "
                              "or CamRob on a KR C4, EthernetKRL) or split the operation in NX");
}

void KrlPost::operation(long cl_line, const std::string& name) {
  operation();
  for (PostSink* sink : sinks_) sink->operation(cl_line, name);
}

void KrlPost::warning(long cl_line, const std::string& text) {
  for (PostSink* sink : sinks_) sink->warning(cl_line, text);
}

void KrlPost::tool(long cl_line, double diameter, double length) {
  for (PostSink* sink : sinks_) sink->tool(cl_line, diameter, length);
}

void KrlPost::line(std::string_view text) {
  for (PostSink* sink : sinks_) sink->line(text);
}

void KrlPost::comment(std::string_view text) {
  for (PostSink* sink : sinks_) sink->comment(text);
}

void KrlPost::fail(long cl_line, const std::string& why, const Eigen::Vector3d* p_BT) {
  for (PostSink* sink : sinks_) sink->failure(cl_line, why, p_BT);
}

std::string KrlPost::write_failure_report(long cl_line, const std::string& why, const std::string& clsf) {
  return report_ != nullptr ? report_->write_failure_report(cl_line, why, clsf, X_BP_) : std::string();
}

std::vector<std::string> KrlPost::plausibility() const {
  return job_plausibility(summary_.cut_extent, options_.collision.get(), options_.fixture_height);
}

// A feed motion needs a feed: one given (> 0) or one in force from an earlier FEDRAT; otherwise the
// controller would run it at whatever $VEL.CP was set before.
void KrlPost::check_feed(long cl_line, std::string_view event, double feed) const {
  if (feed > 0.0 || feed_velocity_ > 0.0) return;
  throw InputError(
      "CLSF line " + std::to_string(cl_line) + ": " + std::string(event) +
      ": a feed motion with no feed rate before it (no FEDRAT, or FEDRAT 0): give the operation a feed in NX");
}

// The velocity of a CL motion about to be realised.
void KrlPost::start_motion(long cl_line, double feed, bool rapid) {
  ++summary_.cl_motions;
  if (operation_line_ == 0) operation_line_ = cl_line;
  if (feed > 0.0) feed_velocity_ = feed / 60000.0;
  velocity_ = rapid ? options_.krl.rapid_velocity : feed_velocity_;
  rapid_ = rapid;
}

bool KrlPost::move(long cl_line, std::string_view event, const Eigen::Vector3d& p_M, const Eigen::Vector3d& z_M,
                   bool rapid, double feed) {
  if (!finite3(p_M)) throw InputError("target: not a finite number");
  const Eigen::Vector3d z = mcs_.vector(unit_axis(z_M, "tool axis"));
  const Eigen::Vector3d p_P = mcs_.point(p_M);
  if (!std::isfinite(feed)) throw InputError("feed rate: not a finite number");
  if (!rapid) check_feed(cl_line, event, feed);
  start_motion(cl_line, feed, rapid);
  fresh_ = fresh_ || rapid;
  return realise(cl_line, event, p_P, z);
}

const TrackResult* KrlPost::track_fresh(const Target& target, bool& ptp) {
  const FreshTrack t = millcell::track_fresh(tracker_, start_, target, fresh_);
  if (t.result == nullptr) {
    failure_.result = t.failed;
    failure_.p_BT = target.p_BT;
    failure_.z_BT = target.z_BT;
    failure_.cause = t.cause;
    return nullptr;
  }
  fresh_ = false;
  ptp = t.restarted;
  return t.result;
}

const KinematicsData* KrlPost::tracked_frames(const JointVector& q) const {
  // Bitwise, not ==: the frames of -0.0 and +0.0 may differ in the sign of a zero.
  return std::memcmp(q.data(), tracker_.q().data(), sizeof(double) * kNumJoints) == 0 ? &tracker_.frames() : nullptr;
}

// Bounded work: a record (an arc, a cycle, a NURBS) or a job that would write too many points is refused.
void KrlPost::count_point(long cl_line) {
  if (cl_line != record_line_) record_points_ = 0;
  record_line_ = cl_line;
  if (++record_points_ > kMaxPointsPerRecord) {
    throw InputError("CLSF line " + std::to_string(cl_line) + ": the record makes more than " +
                     std::to_string(kMaxPointsPerRecord) + " points (a tolerance or a step far too fine?)");
  }
  if (++job_points_ > kMaxPointsPerJob) {
    throw InputError("CLSF line " + std::to_string(cl_line) + ": the job makes more than " +
                     std::to_string(kMaxPointsPerJob) + " points: split it");
  }
}

bool KrlPost::place(long cl_line, const Eigen::Vector3d& p_P, const Eigen::Vector3d& z_P) {
  const double feed = rapid_ ? 0.0 : 1000.0 * velocity_;  // [mm/s] of the motion to it
  const JobPoint placed{cl_line, p_P, z_P, fresh_, feed};
  for (PostSink* sink : sinks_) sink->placed(placed);
  fresh_ = false;
  has_point_ = true;
  last_p_P_ = p_P;
  return true;
}

bool KrlPost::realise(long cl_line, std::string_view event, const Eigen::Vector3d& p_P, const Eigen::Vector3d& z_P) {
  count_point(cl_line);
  if (!tracking_) return place(cl_line, p_P, z_P);
  Target target;
  target.p_BT = X_BP_ * p_P;
  target.z_BT = X_BP_.linear() * z_P;
  // A cutting LIN's time at the programmed feed, or at the controller's orientation velocity where the
  // turn leads: the tracker keeps the axes within their speed limits over it.
  if (has_point_ && !fresh_ && !rapid_ && velocity_ > 0.0) {
    target.seconds = cutting_seconds((target.p_BT - last_target_.p_BT).norm(), 1000.0 * velocity_, last_target_.z_BT,
                                     target.z_BT, wc_->controller().orientation_velocity);
  }
  bool ptp = false;
  const TrackResult* tracked = track_fresh(target, ptp);
  if (tracked == nullptr) {
    fail(cl_line, failure_.message(*wc_), &target.p_BT);
    return false;
  }
  if (!has_point_ || ptp || !options_.check_interpolation) return emit(cl_line, event, target, *tracked, ptp);
  return write_lin(cl_line, event, target, *tracked, 0);
}

// A LIN the check could not replay (no closed-form arm) is said once, not counted as checked.
void KrlPost::count_check(long cl_line, const InterpolationResult& c) {
  if (c.samples == 0 && summary_.unchecked_lins++ == 0) {
    summary_.warnings.push_back("CLSF line " + std::to_string(cl_line) +
                                ": the LIN motions are not checked as the "
                                "controller interpolates them, nor their paths for collisions: this arm has no "
                                "closed-form inverse (spherical wrist) for the check");
  }
  if (c.samples > 0) ++summary_.checked_lins;
  summary_.check_samples += static_cast<std::size_t>(c.samples);
}

bool KrlPost::interpolation_failure(long cl_line, const InterpolationResult& c, const TrackResult& why,
                                    const Target& at) {
  failure_.result = why;
  failure_.p_BT = at.p_BT;
  failure_.z_BT = at.z_BT;
  std::string what = to_string(c.fault);
  if (c.joint >= 0) what += " at " + wc_->link(c.joint).axis;
  if (c.capsule >= 0) what += " of the " + collisions_.capsule_name(c.capsule);
  failure_.interpolation = "the controller's interpolation of the LIN to this point fails (" + what +
                           " at s = " + format_fixed(c.s, 3) +
                           " of the motion) and inserted tracked points do not mend it";
  fail(cl_line, failure_.interpolation);
  return false;
}

bool KrlPost::write_lin(long cl_line, std::string_view event, const Target& target, const TrackResult& r, int depth) {
  // Halvings before giving up: a motion cut into 1024 LINs that still fails has a cause no point fixes.
  static constexpr int kMaxDepth = 10;
  TrackedEnd tracked;
  tracked.frames = tracked_frames(r.q);
  if (tracked.frames != nullptr) {
    tracked.s_min = std::sqrt(tracker_.conditioning().l_min);
    tracked.s_max = std::sqrt(tracker_.conditioning().l_max);
  }
  const InterpolationResult c = interpolation_.lin(last_q_, r.q, &tracked);
  count_check(cl_line, c);
  if (c.ok()) {
    summary_.max_axis_deviation = std::max(summary_.max_axis_deviation, c.axis_deviation);
    return emit(cl_line, event, target, r, false, nullptr, -1.0, c.end_clearance_bound);
  }
  // A collision near the end may be the end's own: then that is the failure (emit() would find it).
  if (c.fault == InterpolationFault::kCollision && collision_failure(cl_line, target, r, collisions_.at(r.q, target))) {
    return false;
  }
  if (depth >= kMaxDepth) return interpolation_failure(cl_line, c, r, target);
  // Half way along the tracker's path: the straight line and the tool axis' great-circle turn.
  Target mid;
  mid.p_BT = 0.5 * (last_target_.p_BT + target.p_BT);
  mid.seconds = 0.5 * target.seconds;  // each half of the motion takes half its time
  Target end = target;
  end.seconds = mid.seconds;
  const Eigen::Vector3d n = last_target_.z_BT.cross(target.z_BT);
  mid.z_BT = n.norm() < 1e-12
                 ? target.z_BT
                 : Eigen::Vector3d(Eigen::AngleAxisd(0.5 * std::atan2(n.norm(), last_target_.z_BT.dot(target.z_BT)),
                                                     n.normalized()) *
                                   last_target_.z_BT);
  tracker_.reset(last_q_);
  const TrackResult m = tracker_.track(mid);
  if (m.status != TrackStatus::kOk) return interpolation_failure(cl_line, c, m, mid);
  // The path itself collides, not only the controller's interpolation of it.
  constexpr std::string_view kHalfWay =
      ", on the way to this point (half way along a LIN the interpolation check split)";
  if (collision_failure(cl_line, mid, m, collisions_.at(m.q, mid, kHalfWay))) return false;
  if (!write_lin(cl_line, kInsertedEvent, mid, m, depth + 1)) return false;
  const TrackResult e = tracker_.track(end);
  if (e.status != TrackStatus::kOk) return interpolation_failure(cl_line, c, e, end);
  return write_lin(cl_line, event, end, e, depth + 1);
}

PostPoint KrlPost::post_point(long cl_line, std::string_view event, const Target& target, const TrackResult& r) const {
  PostPoint p;
  p.cl_line = cl_line;
  p.event = event;
  p.target = &target;
  p.tracked = &r;
  p.p_P = X_BP_.inverse() * target.p_BT;
  p.axes = wc_->axes_from_joints(r.q);
  p.velocity = velocity_;
  p.rapid = rapid_;
  p.clearance = collisions_.clearance();
  return p;
}

bool KrlPost::emit(long cl_line, std::string_view event, const Target& target, const TrackResult& r, bool ptp,
                   const JointVector* aux, double length, double end_bound) {
  // The tracker's (nothing changes them until the sinks are done), or once here: for the collision check
  // and every sink.
  const KinematicsData* frames = tracked_frames(r.q);
  if (frames == nullptr) {
    forward_kinematics(*wc_, frames_, r.q);
    frames = &frames_;
    end_bound = std::numeric_limits<double>::quiet_NaN();  // of the tracker's frames, not these
  }
  if (collision_failure(cl_line, target, r, collisions_.at(*frames, target, {}, end_bound))) return false;
  if ((!has_point_ || ptp) &&
      collision_failure(cl_line, target, r, collisions_.ptp(has_point_ ? last_q_ : wc_->home(), r.q, target))) {
    return false;
  }
  PostPoint p = post_point(cl_line, event, target, r);
  p.motion = !has_point_ ? Motion::kFirst : ptp ? Motion::kPtp : aux != nullptr ? Motion::kCirc : Motion::kLin;
  p.frames = frames;
  p.aux = aux;
  p.length = length;
  for (PostSink* sink : sinks_) sink->point(p);
  has_point_ = true;
  last_cl_line_ = cl_line;
  last_q_ = r.q;
  last_target_ = target;
  last_p_P_ = p.p_P;
  return true;
}

// The failure of a colliding posture (or motion to it); the report shows that posture.
bool KrlPost::collision_failure(long cl_line, const Target& target, const TrackResult& r, std::string text) {
  if (text.empty()) return false;
  failure_.result = r;
  failure_.p_BT = target.p_BT;
  failure_.z_BT = target.z_BT;
  failure_.collision = std::move(text);
  fail(cl_line, failure_.collision);
  const PostPoint p = post_point(cl_line, {}, target, r);
  for (PostSink* sink : sinks_) sink->failed(p);
  return true;
}

KrlFiles KrlPost::commit() {
  if (!tracking_) return KrlFiles{};  // a collecting post wrote nothing, and writes nothing
  std::vector<std::string> paths;     // staged with the program: all of it or nothing
  try {
    check_operation_size();
    // The program's last motion, PTP HOME, must not collide either.
    const std::string home = has_point_ ? collisions_.home(last_q_, wc_->home(), last_cl_line_) : std::string();
    if (!home.empty()) throw InputError(home);
    for (PostSink* sink : sinks_) {
      std::string path = sink->stage(krl_.program().outputs());
      if (!path.empty()) paths.push_back(std::move(path));
    }
  } catch (...) {
    discard();
    throw;
  }
  KrlFiles files = krl_.program().commit();  // commits the staged files with it; discards itself on failure
  for (const std::string& w : krl_.program().outputs().warnings()) summary_.warnings.push_back(w);
  files.paths.insert(files.paths.end(), paths.begin(), paths.end());
  if (files.bytes > options_.krl.memory_bytes) {
    summary_.warnings.push_back(
        "the job is " + std::to_string(files.bytes) + " bytes of KRL, more than the " +
        to_string(krl_.program().generation()) + "'s program memory (" + std::to_string(options_.krl.memory_bytes) +
        " bytes, memory_bytes): load and run the " + std::to_string(files.modules - 1) +
        " parts in turn (each restates its settings and "
        "starts with a PTP), or stream the program (KUKA.CNC or CamRob on a KR C4, EthernetKRL)");
  }
  return files;
}

// Last sink first: the files staged in the program's output set are closed before it removes them.
void KrlPost::discard() {
  for (auto sink = sinks_.rbegin(); sink != sinks_.rend(); ++sink) (*sink)->discard();
}

}  // namespace millcell
