// KrlProgram's settings: the main module's header and INI, the settings fold every part restates (tool,
// base coupling, external axes, orientation control, approximation, advance run, PTP velocity, the
// spindle-ready interrupt) and HOME (docs/KRL.md "Files and structure", "Coupling", "Orientation").
#include <cstdio>
#include <string>

#include "millcell/core/error.hpp"
#include "millcell/core/format.hpp"
#include "millcell/core/rotation.hpp"
#include "millcell/krl/krl_format.hpp"
#include "millcell/krl/krl_program.hpp"
#include "millcell/krl/krl_ranges.hpp"
#include "millcell/krl/krl_text.hpp"

namespace millcell {
namespace {

CouplingOptions coupling_of(const KrlOptions& o) {
  CouplingOptions c;
  c.coupling = o.coupling;
  c.machine_def = o.machine_def;
  c.base_number = o.base_number;
  c.tool_number = o.tool_number;
  c.X_TableFlB = o.X_TableFlB;
  c.kss = o.kss;
  return c;
}

// The interrupt of the spindle-ready input and its routine (a local subprogram of every module).
constexpr char kSpindleRoutine[] = "MC_SPINDLE_FAULT";

std::string file_header_text() { return "&ACCESS RVP\r\n&REL 1\r\n"; }

std::string part_name(const std::string& name, std::size_t index) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "_%03zu", index);
  return name + digits;
}

}  // namespace

// The options' ranges (krl_ranges.hpp, also the post's settings' ranges) and forms; max_lines is resolved
// (0: the controller's) by now.
void KrlProgram::check_options() const {
  const KrlOptions& o = options_;
  if (o.max_lines < kMinLinesPerFile || !kMaxLinesRange.contains(static_cast<double>(o.max_lines))) {
    throw InputError("max_lines " + std::to_string(o.max_lines) + ": must be 0 (the controller's) or " +
                     std::to_string(kMinLinesPerFile) + ".." + bound_text(kMaxLinesRange.max));
  }
  if (!kMaxBytesRange.contains(static_cast<double>(o.max_bytes)))
    throw InputError("max_bytes " + std::to_string(o.max_bytes) + ": must be " + kMaxBytesRange.text());
  if (!kMemoryBytesRange.contains(static_cast<double>(o.memory_bytes)))
    throw InputError("memory_bytes " + std::to_string(o.memory_bytes) + ": must be " + kMemoryBytesRange.text());
  if (o.memory_bytes < o.max_bytes) throw InputError("memory_bytes: at least max_bytes");
  check_krl_value("cdis ($APO.CDIS)", o.cdis, kCdisRange.min, kCdisRange.max, "mm");
  if (!kAdvanceRange.contains(o.advance))
    throw InputError("advance " + std::to_string(o.advance) + ": must be " + kAdvanceRange.text());
  if (!kPtpVelocityRange.contains(o.ptp_velocity))
    throw InputError("ptp_velocity: must be " + kPtpVelocityRange.text() + " [%]");
  check_krl_value("rapid_velocity ($VEL.CP)", o.rapid_velocity, kRapidVelocityRange.min, kRapidVelocityRange.max, "m/s",
                  "the controller's $VEL_MA.CP");
  if (o.tool_direction != 'X' && o.tool_direction != 'Z') {
    throw InputError(
        std::string("tool_direction '") + o.tool_direction +
        "': expected X or Z (the axis of TOOL_DATA along the spindle: X is KUKA's $TOOL_DIRECTION default)");
  }
  if (!kSpindleReadyInputRange.contains(o.spindle_ready_input)) {
    throw InputError("spindle_ready_input " + std::to_string(o.spindle_ready_input) +
                     ": must be 0 (none) or an input 1.." + bound_text(kSpindleReadyInputRange.max) + " ($IN[1.." +
                     bound_text(kSpindleReadyInputRange.max) + "])");
  }
  if (!kReversalAngleRange.contains(o.reversal_angle))
    throw InputError("reversal_angle " + format_number(o.reversal_angle) + ": must be " + kReversalAngleRange.text() +
                     " [deg]");
  check_coupling(generation_, coupling_of(o));
}

std::string KrlProgram::main_header(bool ext_lines) const {
  const std::string& name = options_.name;
  std::string head = file_header_text();
  head += "&PARAM TEMPLATE = C:\\KRC\\Roboter\\Template\\vorgabe\r\n&PARAM EDITMASK = *\r\n";
  head += "DEF " + name + "( )\r\n";
  if (ext_lines && chunks_ > 1) {
    for (std::size_t i = 0; i < chunks_; ++i) head += "EXT " + part_name(name, i) + "( )\r\n";
  }
  head += ";millcell post: " +
          (options_.source.empty() ? std::string("(no source)") : comment_text(options_.source, options_.encoding)) +
          "\r\n";
  head += ";workcell: " + comment_text(wc_->source(), options_.encoding) + "\r\n";
  head += ";FOLD INI\r\n";
  head += "  ;FOLD BASISTECH INI\r\n";
  head += "    GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )\r\n";
  head += "    INTERRUPT ON 3\r\n";
  head += "    BAS (#INITMOV,0 )\r\n";
  head += "  ;ENDFOLD (BASISTECH INI)\r\n";
  head += "  ;FOLD USER INI\r\n";
  head += "  ;ENDFOLD (USER INI)\r\n";
  head += ";ENDFOLD (INI)\r\n";
  return head + settings_fold(start_tool_number_ ? *start_tool_number_ : options_.tool_number,
                              start_cdis_ ? *start_cdis_ : options_.cdis);
}

// The routine the spindle interrupt runs: BRAKE stops the motion on the path, HALT waits for the operator.
std::string KrlProgram::interrupt_routines() const {
  if (options_.spindle_ready_input <= 0) return {};
  return std::string("DEF ") + kSpindleRoutine + " ( )\r\n" + "BRAKE\r\n" + "HALT\r\n" + "END\r\n";
}

// The settings every module states (the main with the program's first tool number and $APO.CDIS, each
// part with those in force where it starts): tool, base, external axes, orientation control,
// approximation, advance run, PTP velocity. TOOL_DATA / BASE_DATA are never written.
std::string KrlProgram::settings_fold(int tool_number, double cdis) const {
  std::string head = ";FOLD TOOL, BASE, ORIENTATION, APPROXIMATION, ADVANCE\r\n";
  const std::string tool = std::to_string(tool_number);
  CouplingOptions coupling = coupling_of(options_);
  coupling.tool_number = tool_number;
  const std::string tool_text = format_frame(X_FlT_);
  const std::string direction =
      options_.tool_direction == 'X'
          ? "its X axis along the spindle, from the tip up the tool (KUKA's $TOOL_DIRECTION #X)"
          : "its Z axis along the spindle, from the tip up the tool";
  const bool frames = options_.coupling == BaseCoupling::kBas;  // BAS(#FRAMES) sets $TOOL too
  if (options_.inline_tool) {
    head += ";TOOL: inline, the physical TCP (tool spin excluded) in the flange frame, from the workcell, " +
            direction + "\r\n";
    if (frames) head += coupling_text(generation_, coupling);
    head += "$TOOL=" + tool_text + "\r\n";
  } else {
    head += ";TOOL: the controller's TOOL_DATA[" + tool + "] as it is; the post assumed " + tool_text +
            " (the physical TCP in the flange frame, from the workcell), " + direction + "\r\n";
    head += frames ? coupling_text(generation_, coupling) : "BAS (#TOOL," + tool + " )\r\n";
  }
  if (!frames) head += coupling_text(generation_, coupling);
  head +=
      ";ORIENTATION: the tool axis turns from start to end in the base, CIRC too (the post's interpolation check)\r\n";
  head += "$ORI_TYPE=#VAR\r\n$CIRC_TYPE=#BASE\r\n";
  char buffer[kFixedChars];
  // The orientation velocity the cycle time and the speed check assume (docs/TRACKING.md "Orientation speed").
  const std::string ori(buffer, format_fixed(buffer, wc_->controller().orientation_velocity, 4));
  head += "$VEL.ORI1=" + ori + "\r\n$VEL.ORI2=" + ori + "\r\n";
  char* end = format_fixed(buffer, cdis, 4);
  head += "$APO.CDIS=" + std::string(buffer, end) + "\r\n";
  head += "$ADVANCE=" + std::to_string(options_.advance) + "\r\n";
  head += "BAS (#VEL_PTP," + std::to_string(options_.ptp_velocity) + " )\r\n";
  head += spindle_interrupt();
  head += ";ENDFOLD\r\n";
  return head;
}

// The spindle-ready interrupt, declared in each module (a part may run alone) and on while the spindle
// runs (the handler switches it on after the run-up, off before the spindle stops: it fires on the edge).
std::string KrlProgram::spindle_interrupt() const {
  if (options_.spindle_ready_input <= 0) return {};
  const std::string n = std::to_string(options_.spindle_ready_input);
  const std::string i = std::to_string(kSpindleInterrupt);
  std::string text = ";SPINDLE: the drive's ready input $IN[" + n +
                     "] dropping while it runs brakes the robot on its path and halts\r\n";
  text += "INTERRUPT DECL " + i + " WHEN $IN[" + n + "]==FALSE DO " + kSpindleRoutine + " ( )\r\n";
  if (spindle_guard_) text += "INTERRUPT ON " + i + "\r\n";
  return text;
}

// A part that continues a cut restates nothing (that would stop the advance run).
std::string KrlProgram::continued_note() const {
  return ";PART CONTINUED: the cut goes on from the previous part without a stop; tool, base and velocities are "
         "its. Run it from " +
         options_.name + " (select " + options_.name + " and the line calling it), not alone\r\n" + spindle_interrupt();
}

// HOME at the start (first part) and at the end: the cell's HOME axes, or the controller's XHOME.
std::string KrlProgram::home_lines(bool last) const {
  std::string text = last ? ";HOME\r\n" : ";HOME (the workcell's HOME, E1 and E2 included)\r\n";
  if (options_.xhome) {
    text =
        ";HOME: the controller's XHOME ($config.dat); the post planned from the workcell's HOME, which XHOME must "
        "equal\r\n";
    return text + "$H_POS=XHOME\r\nPTP XHOME\r\n";
  }
  char buffer[kMotionChars];
  return text + std::string(buffer, format_ptp(buffer, home_)) + "\r\n";
}

// An operation's tool number and $APO.CDIS (UDE millcell_operation): each stated where it changes, and
// in the settings of every later part. With the tool inline ($TOOL) the number is only kept.
void KrlProgram::set_operation(int tool_number, double cdis) {
  if (!kToolNumberRange.contains(tool_number))
    throw InputError("tool_number " + std::to_string(tool_number) + ": must be " + kToolNumberRange.text());
  check_krl_value("cdis ($APO.CDIS)", cdis, kCdisRange.min, kCdisRange.max, "mm");
  if (!start_tool_number_) start_tool_number_ = options_.tool_number;
  if (!start_cdis_) start_cdis_ = options_.cdis;
  if (tool_number != options_.tool_number) {
    options_.tool_number = tool_number;
    if (!options_.inline_tool) line("BAS (#TOOL," + std::to_string(tool_number) + " )");
  }
  if (cdis != options_.cdis) {
    options_.cdis = cdis;
    char buffer[kFixedChars];
    char* end = format_fixed(buffer, cdis, 4);
    line("$APO.CDIS=" + std::string(buffer, end));
  }
}

}  // namespace millcell
