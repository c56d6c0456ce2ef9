// KrlPost: the NX post's motion path. It places each CL target in the table frame {B} through the part
// frame, tracks it with a PathTracker (bisecting a LIN the controller's interpolation would fail, an arc
// as CIRC or linearised) and hands each realised point to its sinks (sink.hpp): the KRL program, the
// summary, the trace, the report; a collecting post hands the placed points to a job instead.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "millcell/core/kinematics.hpp"
#include "millcell/core/workcell.hpp"
#include "millcell/io/clsf.hpp"
#include "millcell/job/job_check.hpp"
#include "millcell/krl/interpolation_check.hpp"
#include "millcell/motion/collision.hpp"
#include "millcell/motion/start_search.hpp"
#include "millcell/motion/tracker.hpp"
#include "millcell/post/arc_path.hpp"
#include "millcell/post/krl_writer.hpp"
#include "millcell/post/mcs_frames.hpp"
#include "millcell/post/post_collisions.hpp"
#include "millcell/post/post_failure.hpp"
#include "millcell/post/report_sink.hpp"
#include "millcell/post/sink.hpp"
#include "millcell/post/summary_sink.hpp"

namespace millcell {

/// Points one CLSF record may make the post write (an arc's segments, a cycle's pecks, a NURBS's
/// samples): more is an error naming the record. As many as one NURBS may have (kMaxNurbsPoints).
inline constexpr std::size_t kMaxPointsPerRecord = kMaxNurbsPoints;
/// Points one job may make the post write (10^8 LIN lines are some 10 GB of KRL).
inline constexpr std::size_t kMaxPointsPerJob = 100000000;
/// The least arc chord tolerance [mm]: KRL positions have 4 decimals, a finer chord is not expressed.
inline constexpr double kMinArcTolerance = 1e-4;

/// Options of the post driver.
struct PostOptions {
  KrlOptions krl;
  TrackerOptions tracker;
  bool override_part = false;       ///< use X_BP below instead of the workcell's [part] frame
  Pose X_BP = Pose::Identity();     ///< part frame (NX MCS) in B [mm]
  std::string trace_path;           ///< CSV trace (empty: none), committed with the KRL files
  std::vector<std::string> inputs;  ///< files the run reads (the CLSF, the .def): no output may be one
  double arc_tolerance = 0.01;      ///< chord tolerance [mm] when the CLSF gives none
  /// Checked at every point; a collision is a failure naming the capsules (nullptr: no check).
  std::shared_ptr<const CollisionModel> collision;
  double fixture_height = 200.0;  ///< [mm] tallest fixture: a cutting path lowest above it is warned
  std::string report_dir;         ///< commit() also writes report_dir/report.html (empty: no report)
  /// Every LIN replayed as the controller interpolates it (interpolation_check.hpp); where it fails, the
  /// tracker's own postures are inserted (bisecting the motion) until it passes.
  bool check_interpolation = true;
  InterpolationOptions interpolation;
  ReportInfo report;  ///< what the report's header says
  /// Collect instead of post: every placed CL point goes into this job (with what the post would track
  /// it with), nothing is tracked or written, and commit() writes no file (millcell-post --check,
  /// millcell-place). Excludes trace_path and report_dir.
  std::shared_ptr<Job> collect;
};

/// The NX post's motion path: places each MCS target in B through the part frame, tracks it and hands
/// the realised point to the sinks. The first tracked point becomes a PTP E6AXIS, every later one a LIN.
/// A fresh point (the first of an operation, or one reached by a rapid) that cannot be tracked from the
/// current posture starts from the global start posture (start_search.hpp) instead, reached by a PTP.
class KrlPost {
 public:
  KrlPost(std::shared_ptr<const Workcell> wc, PostOptions options);
  ~KrlPost();
  KrlPost(const KrlPost&) = delete;
  KrlPost& operator=(const KrlPost&) = delete;

  /// A CL motion to p_M (the operation's MCS, mm; see mcs()) with tool axis z_M; `rapid` selects the rapid velocity,
  /// otherwise feed [mm/min] (<= 0: keep the current velocity). Returns false (nothing written, failure()
  /// says why) if the target is not realisable. Throws InputError for a non-finite number or a zero axis.
  [[nodiscard]] bool move(long cl_line, std::string_view event, const Eigen::Vector3d& p_M, const Eigen::Vector3d& z_M,
                          bool rapid, double feed);
  /// An arc from the last point to end_P about centre_P, axis_P, clockwise if `clockwise` as seen with
  /// axis_P turned toward the tool axis z_P (NX's mom_arc_direction),
  /// linearised within `tolerance` [mm] (chord error; <= 0: options' arc_tolerance); a helix when the end
  /// is off the start plane. Returns false as move() does.
  [[nodiscard]] bool arc(long cl_line, std::string_view event, const Eigen::Vector3d& end_P, const Eigen::Vector3d& z_P,
                         const Eigen::Vector3d& centre_P, const Eigen::Vector3d& axis_P, bool clockwise,
                         double tolerance, double feed);
  /// The operation's MSYS (its MCS in NX's absolute frame: origin, X and Y axes): from here on move() and
  /// arc() take points, tool axes and arc centres and axes in it; they are brought into the first MSYS,
  /// which the part frame places (mcs_frames.hpp). Throws InputError for axes that are not orthonormal.
  void mcs(const Eigen::Vector3d& origin, const Eigen::Vector3d& x_axis, const Eigen::Vector3d& y_axis) {
    mcs_.set(origin, x_axis, y_axis);
  }
  /// Counts an operation (its comment line comes from the .def through line()).
  void operation();
  /// The same, and `name` and the CLSF line of its first record mark it in the report.
  void operation(long cl_line, const std::string& name);
  /// A warning of the runtime, for the report.
  void warning(long cl_line, const std::string& text);
  /// The tool in use from `cl_line` on (TLDATA's diameter and length, mm), for the report's drawing.
  void tool(long cl_line, double diameter, double length);
  /// Writes the report of a job that failed (the failure marked, at `cl_line` with `why` unless the post
  /// recorded its own failure) and returns its path; with `clsf`, the report also shows that file's path
  /// as planned (planned_path()). Throws InputError when it cannot be written.
  std::string write_failure_report(long cl_line, const std::string& why, const std::string& clsf = {});
  /// A verbatim body line (blocks formatted from the .def).
  void line(std::string_view text);
  void comment(std::string_view text);
  /// Spline mode from here on (KrlProgram::set_spline: KR C4 only), e.g. per operation.
  void spline(bool on) { krl_.program().set_spline(on); }
  /// An operation's tool number and $APO.CDIS from here on (KrlProgram::set_operation).
  void set_operation(int tool_number, double cdis) { krl_.program().set_operation(tool_number, cdis); }

  /// Commits KRL and trace; returns the files.
  KrlFiles commit();
  /// Drops everything written so far.
  void discard();

  const PostSummary& summary() const { return summary_; }
  const PostOptions& options() const { return options_; }
  /// The estimated cycle time, axis speeds and speed flags of the program so far, with its final PTP HOME
  /// (cycle_time.hpp).
  CycleTime cycle_time() const { return krl_.cycle_time(); }
  const PostFailure& failure() const { return failure_; }
  /// The report's recorder (nullptr without report_dir).
  const JobRecorder* recorder() const { return report_ != nullptr ? &report_->recorder() : nullptr; }
  const Workcell& workcell() const { return *wc_; }
  const Pose& X_BP() const { return X_BP_; }
  const KrlProgram& program() const { return krl_.program(); }
  bool has_point() const { return has_point_; }
  /// The tracker's last posture [DH units].
  const JointVector& q() const { return tracker_.q(); }

  /// The plausibility warnings of the job so far (plausibility.hpp).
  std::vector<std::string> plausibility() const;

 private:
  void add(std::unique_ptr<PostSink> sink);
  void add_sinks();
  void check_operation_size();
  void count_point(long cl_line);
  void check_feed(long cl_line, std::string_view event, double feed) const;
  void start_motion(long cl_line, double feed, bool rapid);
  bool realise(long cl_line, std::string_view event, const Eigen::Vector3d& p_P, const Eigen::Vector3d& z_P);
  // A collecting post's point: placed, not tracked.
  bool place(long cl_line, const Eigen::Vector3d& p_P, const Eigen::Vector3d& z_P);
  // Tracks target; a fresh point the path cannot reach starts from the global start posture (ptp set).
  // nullptr (failure_ filled) if neither reaches it.
  const TrackResult* track_fresh(const Target& target, bool& ptp);
  // The tracker's frames when it stands at posture q (bit for bit), else nullptr.
  const KinematicsData* tracked_frames(const JointVector& q) const;
  // The LIN from the last written posture to r (tracked to target), with the tracked points that the
  // controller's interpolation needs before it (bisection, `depth` halvings so far).
  bool write_lin(long cl_line, std::string_view event, const Target& target, const TrackResult& r, int depth);
  void count_check(long cl_line, const InterpolationResult& c);
  bool interpolation_failure(long cl_line, const InterpolationResult& c, const TrackResult& why, const Target& at);
  bool circ_arc(long cl_line, std::string_view event, const ArcPath& arc, const Eigen::Vector3d& z_P);
  // Hands one tracked point (PTP, LIN or a CIRC through the posture aux) to the sinks; `length` the
  // motion's path length when not the chord; `end_bound` the collision checker's clearance_bound() of r's
  // frames if the interpolation check computed it (InterpolationResult::end_clearance_bound).
  bool emit(long cl_line, std::string_view event, const Target& target, const TrackResult& r, bool ptp,
            const JointVector* aux = nullptr, double length = -1.0,
            double end_bound = std::numeric_limits<double>::quiet_NaN());
  // The point the sinks see of posture r at target.
  PostPoint post_point(long cl_line, std::string_view event, const Target& target, const TrackResult& r) const;
  // A collision (text not empty) is the job's failure at target; returns whether there is one.
  bool collision_failure(long cl_line, const Target& target, const TrackResult& r, std::string text);
  void fail(long cl_line, const std::string& why, const Eigen::Vector3d* p_BT = nullptr);

  std::shared_ptr<const Workcell> wc_;
  PostOptions options_;
  Pose X_BP_;
  KrlWriter krl_;
  PathTracker tracker_;
  PathTracker arm_only_;  // E1/E2 locked: whether an arc can be a CIRC
  StartSearch start_;
  InterpolationCheck interpolation_;
  PostCollisions collisions_;
  KinematicsData frames_;  // of a point being realised off the tracker's posture: forward kinematics once
  PostSummary summary_;
  PostFailure failure_;
  // The sinks in the order they see each point: the KRL writer first (the trace and the report show its
  // timing of the motion), or a collecting post's job collector; report_ is one of them (or nullptr).
  std::vector<std::unique_ptr<PostSink>> owned_;
  std::vector<PostSink*> sinks_;
  ReportSink* report_ = nullptr;
  bool tracking_ = true;  // false: a collecting post (its sinks take the placed points)
  bool has_point_ = false;
  bool fresh_ = true;                         // the next point may start from a fresh posture (operation start, rapid)
  std::size_t operation_start_bytes_ = 0;     // program bytes when the current operation began
  long operation_line_ = 0;                   // CLSF line of its first motion (0: none yet)
  JointVector last_q_ = JointVector::Zero();  ///< the last written posture [DH units]
  Target last_target_;                        ///< its target in B
  Eigen::Vector3d last_p_P_ = Eigen::Vector3d::Zero();
  double feed_velocity_ = -1.0;  // [m/s] of the last FEDRAT
  double velocity_ = -1.0;       // [m/s] of the motion being realised
  bool rapid_ = false;           // the motion being realised is a rapid
  long last_cl_line_ = 0;
  long record_line_ = 0;           // the CLSF record whose points are being written
  std::size_t record_points_ = 0;  // points written for it
  std::size_t job_points_ = 0;     // points written for the job
  McsFrames mcs_;                  // the operations' MCS in the first (MSYS)
};

}  // namespace millcell
