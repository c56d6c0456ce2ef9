// KrlWriter: the post's KRL program (krl_program.hpp) and its cycle time (cycle_time.hpp): each realised
// point becomes a PTP (the first, a fresh start), a LIN or a CIRC, timed as the controller runs it; the
// body lines of the .def stop the advance run where the controller's would.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "millcell/krl/cycle_time.hpp"
#include "millcell/krl/krl_pose.hpp"
#include "millcell/krl/krl_program.hpp"
#include "millcell/post/sink.hpp"

namespace millcell {

/// The flags of a cycle-time estimate as warnings: the first `max` messages, then one counting the rest.
std::vector<std::string> speed_warnings(const CycleTime& estimate, const Workcell& wc, std::size_t max = 100);

class KrlWriter final : public PostSink {
 public:
  KrlWriter(std::shared_ptr<const Workcell> wc, const KrlOptions& options);

  const Workcell& workcell() const { return *wc_; }
  KrlProgram& program() { return program_; }
  const KrlProgram& program() const { return program_; }
  /// The axis speeds of the motion to the last point (what the trace and the report show of it).
  const MotionSpeeds& speeds() const { return speeds_; }
  /// The estimated cycle time of the program so far, with its final PTP HOME.
  CycleTime cycle_time() const;

  void point(const PostPoint& p) override;
  void line(std::string_view text) override;
  void comment(std::string_view text) override;
  void discard() override { program_.discard(); }

 private:
  E6Pos tool_pose(E6Pos pos) const;
  // `tool`: the point's E6POS in the controller's tool frame (X, Y, Z, A, B, C).
  void time_motion(const PostPoint& p, std::size_t stops, const std::array<double, 6>& tool);

  std::shared_ptr<const Workcell> wc_;
  KrlOptions options_;
  KrlProgram program_;
  CycleTimeEstimator cycle_;
  KinematicsData aux_frames_;  // of a CIRC's auxiliary posture
  MotionSpeeds speeds_;
  bool has_point_ = false;
  bool after_continue_ = false;  // the last line() was CONTINUE
  long last_cl_line_ = 0;
  JointVector last_axes_ = JointVector::Zero();  // controller values of the last point
  Eigen::Vector3d last_p_BT_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_z_BT_ = Eigen::Vector3d::UnitZ();
  std::array<double, 6> last_tool_{};  // the last point's E6POS in the controller's tool frame
};

}  // namespace millcell
