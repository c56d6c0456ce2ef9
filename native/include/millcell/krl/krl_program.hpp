// KrlProgram: a streaming KRL .src/.dat writer (docs/KRL.md "Files and structure", "Large programs").
// Body lines go into NAME_000, NAME_001 ... when a file would exceed the limits; commit() writes the main
// module (the body inline, or calls of the parts in order). Files appear only on commit (output_set.hpp).
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "millcell/core/conventions.hpp"
#include "millcell/core/workcell.hpp"
#include "millcell/io/output_set.hpp"
#include "millcell/krl/krl_coupling.hpp"
#include "millcell/krl/krl_format.hpp"
#include "millcell/krl/krl_text.hpp"

namespace millcell {

/// What goes into a KRL program besides the motions. Defaults are the handler's defaults. The controller
/// generation and the flange frame come from the workcell file (ControllerModel).
struct KrlOptions {
  std::string name = "MILLCELL";  ///< module name = file name; <= 24 chars (<= 20 when split)
  std::string directory = ".";    ///< output directory (must exist)
  int tool_number = 1;            ///< BAS(#TOOL,n): the controller's TOOL_DATA[n], used as it is
  bool inline_tool = false;       ///< write $TOOL={...} (the tool frame) instead of BAS(#TOOL,n)
  int base_number = 1;            ///< BASE_DATA[n] / MACHINE_FRAME_DAT[n] for BaseCoupling::kBas
  BaseCoupling coupling = BaseCoupling::kEk;
  int machine_def = 2;                 ///< MACHINE_DEF[k] of the table kinematic (EK; KR C2 and KR C4 alike)
  Pose X_TableFlB = Pose::Identity();  ///< {B} in the table kinematic's flange frame (the EK offset) [mm]
  std::string kss;                     ///< the controller's KSS version; "" = the generation's (krl_coupling.hpp)
  bool xhome = false;               ///< HOME is the controller's XHOME ($H_POS=XHOME, PTP XHOME), not the cell's axes
  char tool_direction = 'Z';        ///< the tool's working direction in TOOL_DATA: 'Z' or 'X' (KUKA's $TOOL_DIRECTION)
  int spindle_ready_input = 0;      ///< n > 0: $IN[n] going FALSE raises an interrupt that BRAKEs and halts
  double reversal_angle = 120.0;    ///< [deg] a LIN into a turn of the path by more than this ends exactly (no C_DIS)
  std::optional<Pose> X_WFl;        ///< overrides the workcell's flange_frame [mm]
  double cdis = 1.0;                ///< $APO.CDIS [mm]
  int advance = 5;                  ///< $ADVANCE, 0..5
  int ptp_velocity = 20;            ///< BAS(#VEL_PTP, %) of the PTP motions (HOME, first point, part starts)
  double rapid_velocity = 0.5;      ///< $VEL.CP of rapids [m/s]
  std::size_t max_lines = 0;        ///< lines per file before splitting; 0: the controller's (max_lines_for)
  std::size_t max_bytes = 1000000;  ///< bytes per file before splitting
  std::size_t memory_bytes = 4000000;              ///< the controller's program memory: a larger job gets a warning
  std::string source;                              ///< what was post-processed (a comment in the header)
  std::optional<ControllerGeneration> generation;  ///< overrides the workcell's controller
  TextEncoding encoding = TextEncoding::kUtf8;     ///< of the text beyond ASCII (comments; krl_encoding)
};

/// Lines per file before splitting by default: 2,500 on a KR C2, 1,400 on a KR C4 (RoboDK's KUKA posts).
std::size_t max_lines_for(ControllerGeneration generation);

/// What a committed program consists of.
struct KrlFiles {
  std::vector<std::string> paths;  ///< every file written, main .src first
  std::size_t modules = 0;         ///< 1, or 1 + the number of NAME_nnn subprograms
  std::size_t body_lines = 0;      ///< lines of program body (motions, settings, comments)
  std::size_t bytes = 0;           ///< bytes of every .src and .dat
};

/// Streams a KRL program: body lines go to NAME_000 (then NAME_001 ... when a file would exceed
/// max_lines or max_bytes); commit() writes the main NAME.src/.dat (the body inline when it fitted into
/// one file, otherwise calls of NAME_000 ... in order) and moves the whole set into place at once
/// (output_set.hpp: NAME.src last, parts the earlier main NAME.src called and the new one lacks removed;
/// program_parts.hpp: a part file of another program in the way is an error). Until then everything lives
/// in a hidden staging directory beside the output, made at the first line; the destructor removes it
/// if commit() was not reached. No heap allocation per line. Not copyable (it owns its OutputSet).
class KrlProgram {
 public:
  KrlProgram(std::shared_ptr<const Workcell> wc, KrlOptions options);
  ~KrlProgram();

  /// A verbatim body line (a block from the .def): no line break or control byte (InputError), text
  /// beyond ASCII in the options' encoding; a comment line (";text") as comment text (comment_text).
  void line(std::string_view text);
  /// ";text" (line breaks replaced by spaces).
  void comment(std::string_view text);
  /// $VEL.CP=v [m/s], written only when it differs from the last one written.
  void velocity(double v);
  /// PTP to an axis target; `pos` its pose when known (the next motion's direction starts there).
  void ptp(const E6Axis& axes, const E6Pos* pos = nullptr);
  /// LIN with the full aggregate, C_DIS unless the path reverses there (reversal_angle: the motion is
  /// held back until the next one shows the turn); `axes` are the same posture's (a later part starts
  /// with a PTP to them). `cut` marks a feed motion: a part is split before a rapid where one lies in it.
  void lin(const E6Pos& pos, const E6Axis& axes, bool cut = true);
  /// CIRC through the auxiliary point to the end (full aggregates; C_DIS as lin()); `axes` the end posture's.
  void circ(const E6Pos& aux, const E6Pos& end, const E6Axis& axes, bool cut = true);
  /// Spline mode (KR C4; InputError on a KR C2): lin() and circ() write SPL (SLIN where the segment runs
  /// straight on from its neighbours) and SCIRC inside SPLINE ... ENDSPLINE blocks, a feed change as the
  /// segment's WITH $VEL.CP=. A block ends, with C_SPL where the path goes on, before any other statement
  /// but a comment (a PTP, a .def line), at a reversal (exactly, no C_SPL) and at the end of a part.
  void set_spline(bool on);
  bool spline() const { return spline_; }
  /// The interrupt number of the spindle-ready input (spindle_ready_input).
  static constexpr int kSpindleInterrupt = 20;
  /// Straight within this [deg]: the segment is an SLIN, the path does not turn.
  static constexpr double kStraightDeg = 0.002;

  /// Writes the main module and commits the output set. Throws InputError on I/O errors, a directory or
  /// read-only file in the way, or a concurrent run of the same name (and then leaves nothing behind).
  KrlFiles commit();
  /// Removes the temporary files (also done by the destructor).
  void discard();

  const KrlOptions& options() const { return options_; }
  std::size_t body_lines() const { return body_lines_; }
  /// Part files opened so far.
  std::size_t parts() const { return chunks_; }
  /// Exact stops the program has written so far where the path could have gone on: parts started with a
  /// PTP, LINs and spline blocks ended exactly at a reversal (the cycle time counts them).
  std::size_t exact_stops() const { return exact_stops_; }
  /// Parts that start inside a cut: no PTP, no settings (they continue the previous part's motion).
  std::size_t continued_parts() const { return continued_parts_; }
  /// Bytes written so far (every part; the main module's header not included).
  std::size_t bytes() const { return total_bytes_; }
  ControllerGeneration generation() const { return generation_; }
  /// An operation's tool number (1..32) and $APO.CDIS [mm] from here on: written where they change
  /// (BAS(#TOOL,n), $APO.CDIS=...) and in every later part's settings.
  void set_operation(int tool_number, double cdis);
  /// The tool frame the program assumes (TOOL_DATA[n] or the inline $TOOL): X_FlT0.
  const Pose& tool() const { return X_FlT_; }
  /// The files committed together with the program (KrlPost adds its trace).
  OutputSet& outputs() { return outputs_; }

 private:
  // Writes one statement line as it is (the spline block and the held motion end before it).
  void statement(std::string_view text);
  // A motion held back until the next one shows how the path goes on there.
  struct Held {
    bool active = false;
    bool circ = false;
    bool cut = true;
    E6Pos aux, end;
    E6Axis axes;
    double velocity = -1.0;  // $VEL.CP in force for it
  };
  void hold(const Held& next);
  void release(const Held* next, bool path_goes_on);
  void write_held(const Held& m, const Held* next, bool stop_follows);
  void write_held_spline(const Held& m, const Held* next, bool exact);
  void write_raw(const char* text, std::size_t size);
  bool full(std::size_t lines, std::size_t bytes) const;
  void split();
  void mark();
  void open_spline(double v);
  void write_comments();
  void end_spline(bool path_goes_on);
  std::FILE* stage(const std::string& file, bool entry);
  void open_chunk(bool continued);
  void close_chunk();
  void flush_tail();
  void write_direct(const char* text, std::size_t size);
  void open_part_settings();
  void check_options() const;
  std::string settings_fold(int tool_number, double cdis) const;
  std::string continued_note() const;
  std::string spindle_interrupt() const;
  std::string interrupt_routines() const;
  std::string main_header(bool ext_lines = true) const;  // ext_lines false: without the parts' EXT lines
  std::string home_lines(bool last) const;
  void write_main();
  void write_dats();
  void settle_parts();

  std::shared_ptr<const Workcell> wc_;
  KrlOptions options_;
  OutputSet outputs_;
  std::vector<std::string> final_paths_;  // every file of the program, as shown
  std::filesystem::path first_staged_;    // where NAME_000.src is written
  std::FILE* file_ = nullptr;             // the chunk being written
  std::size_t chunk_lines_ = 0;
  std::size_t chunk_bytes_ = 0;
  std::size_t chunks_ = 0;
  std::size_t body_lines_ = 0;
  double last_velocity_ = -1.0;
  bool spline_ = false;           // spline mode (set_spline)
  bool in_spline_ = false;        // a SPLINE block is open
  double block_velocity_ = -1.0;  // $VEL.CP in force when the open block began (a segment's WITH differs)
  double velocity_now_ = -1.0;    // the velocity the next motion runs at
  Held held_;
  Eigen::Vector3d last_dir_ = Eigen::Vector3d::Zero();  // direction of the last segment in the open block
  Eigen::Vector3d last_xyz_ = Eigen::Vector3d::Zero();  // where the last written motion ends (X, Y, Z)
  bool has_xyz_ = false;
  bool last_cut_ = false;
  // Split at marks (a rapid's start, a PTP): lines after the last mark wait in tail_; a full part ends
  // at the mark and the next one starts there with a PTP; without a mark it ends mid-cut and the next
  // one continues without a stop.
  std::string tail_;
  std::size_t tail_lines_ = 0;
  std::size_t flushed_body_lines_ = 0;  // body lines of the part in its file
  bool has_mark_ = false;
  bool mark_in_spline_ = false;
  E6Axis mark_axes_;
  double mark_velocity_ = -1.0;
  std::size_t exact_stops_ = 0;
  std::size_t continued_parts_ = 0;
  bool spindle_guard_ = false;  // the spindle-ready interrupt is on (INTERRUPT ON/OFF passed through line())
  bool committed_ = false;
  bool discarded_ = false;
  ControllerGeneration generation_ = ControllerGeneration::kKrc4;
  Pose X_FlT_ = Pose::Identity();        // the tool frame
  E6Axis home_;                          // the workcell's HOME
  E6Axis last_axes_;                     // the last motion's target (a part starts with a PTP to it)
  std::string comments_;                 // comments written after the held motion (CR LF each)
  std::size_t first_part_prologue_ = 0;  // bytes of NAME_000's header and settings (left out when inlined)
  std::size_t total_bytes_ = 0;
  std::string open_path_;
  std::optional<int> start_tool_number_;  // the program's first tool number and $APO.CDIS, for the main
  std::optional<double> start_cdis_;      // module's settings, once set_operation has changed them
  std::vector<std::string> old_parts_;    // the modules the earlier main NAME.src called
};

}  // namespace millcell
