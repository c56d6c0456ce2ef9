// KrlProgram's statements: motions, velocities, verbatim lines (docs/KRL.md "Motions", "Approximation",
// "Spline blocks"). Each LIN/CIRC is held back until the next motion shows how the path goes on there:
// into a reversal it ends exactly (no C_DIS; in spline mode the block ends), elsewhere it is approximated;
// in spline mode a segment that runs straight on from its neighbours is an SLIN, any other an SPL.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "millcell/core/error.hpp"
#include "millcell/core/format.hpp"
#include "millcell/krl/krl_program.hpp"
#include "millcell/krl/krl_text.hpp"

namespace millcell {
namespace {

Eigen::Vector3d xyz(const E6Pos& p) { return Eigen::Vector3d(p.xyzabc[0], p.xyzabc[1], p.xyzabc[2]); }

// The angle [deg] between two directions; 0 when either is (nearly) zero.
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm();
  const double nb = b.norm();
  if (na < 1e-9 || nb < 1e-9) return 0.0;
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

// angle_deg(a, b) > deg: without the atan2 where deg is beyond 90 and a . b > 0 (atan2(y, x > 0) < pi / 2).
bool turns_beyond(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double deg) {
  if (deg > 90.0 + 1e-6 && a.dot(b) > 0.0) return false;
  return angle_deg(a, b) > deg;
}

void check_coordinate(const char* field, double value, const char* unit) {
  // In range (every written value): no string views of the names to build (eight per motion).
  if (value >= -kMaxCoordinate && value <= kMaxCoordinate) return;
  check_krl_value(field, value, -kMaxCoordinate, kMaxCoordinate, unit);
}

void check_pos(const E6Pos& p, const char* const (&names)[8]) {
  for (std::size_t i = 0; i < 6; ++i) check_coordinate(names[i], p.xyzabc[i], i < 3 ? "mm" : "deg");
  check_coordinate(names[6], p.e1, "mm");
  check_coordinate(names[7], p.e2, "deg");
}

}  // namespace

void KrlProgram::set_spline(bool on) {
  if (on && generation_ == ControllerGeneration::kKrc2) {
    throw InputError(
        "spline: a KR C2 (KSS 5.x) has no spline blocks (SPLINE, SPL, SLIN and SCIRC need KSS 8 on a "
        "KR C4); set spline 0 or controller = \"krc4\" in the workcell file");
  }
  if (!on) release(nullptr, true);
  if (!on) end_spline(true);
  spline_ = on;
}

void KrlProgram::open_spline(double v) {
  if (v > 0.0 && v != last_velocity_) {  // the block's own velocity, before it
    const double now = velocity_now_;
    velocity(v);
    velocity_now_ = now;
  }
  static constexpr char kSpline[] = "SPLINE";
  write_raw(kSpline, sizeof kSpline - 1);  // (a split here opens the block in the next part)
  in_spline_ = true;
  block_velocity_ = last_velocity_;
  last_dir_.setZero();
}

// ENDSPLINE C_SPL approximates the block into what follows; a plain ENDSPLINE stops exactly.
void KrlProgram::end_spline(bool path_goes_on) {
  if (!in_spline_) return;
  static constexpr char kEnd[] = "ENDSPLINE";
  static constexpr char kEndApprox[] = "ENDSPLINE C_SPL";
  if (path_goes_on) {
    write_raw(kEndApprox, sizeof kEndApprox - 1);
  } else {
    write_raw(kEnd, sizeof kEnd - 1);
  }
  in_spline_ = false;  // after the line: a split at it closes the block in the part that ends
}

// The held motion goes out, ending as `next` says (nullptr: a statement follows; path_goes_on: one that
// does not stop the advance run).
void KrlProgram::release(const Held* next, bool path_goes_on) {
  if (!held_.active) return;
  const Held m = held_;
  held_.active = false;
  if (spline_) {
    const bool reversal =
        next != nullptr && turns_beyond(xyz(m.end) - (m.circ ? xyz(m.aux) : last_xyz_),
                                        xyz(next->circ ? next->aux : next->end) - xyz(m.end), options_.reversal_angle);
    write_held_spline(m, next, reversal);
    if (reversal) {
      end_spline(false);
      ++exact_stops_;
    } else if (next == nullptr) {
      end_spline(path_goes_on);
    }
  } else {
    write_held(m, next, !path_goes_on);
  }
  write_comments();
  last_xyz_ = xyz(m.end);
  has_xyz_ = true;
  last_axes_ = m.axes;
}

// A LIN or CIRC: exact into a reversal (counted) or before a statement that stops the advance run anyway
// (a WAIT at a hole's bottom: its C_DIS would not round anything); else approximated.
void KrlProgram::write_held(const Held& m, const Held* next, bool stop_follows) {
  if (m.velocity > 0.0) velocity(m.velocity);
  const Eigen::Vector3d in = xyz(m.end) - (m.circ ? xyz(m.aux) : last_xyz_);
  const bool reversal = next != nullptr && has_xyz_ &&
                        turns_beyond(in, xyz(next->circ ? next->aux : next->end) - xyz(m.end), options_.reversal_angle);
  if (reversal) ++exact_stops_;
  const bool exact = reversal || (next == nullptr && stop_follows);
  char buffer[2 * kMotionChars];
  const char* end =
      format_motion(buffer, m.circ ? "CIRC" : "LIN", m.circ ? &m.aux : nullptr, m.end, exact ? "" : " C_DIS");
  write_raw(buffer, static_cast<std::size_t>(end - buffer));
}

void KrlProgram::write_held_spline(const Held& m, const Held* next, bool exact) {
  if (!in_spline_) open_spline(m.velocity);
  const Eigen::Vector3d dir = xyz(m.end) - last_xyz_;
  const bool straight_in = last_dir_.norm() < 1e-9 || angle_deg(last_dir_, dir) < kStraightDeg;
  const bool straight_out =
      exact || next == nullptr || next->circ || angle_deg(dir, xyz(next->end) - xyz(m.end)) < kStraightDeg;
  const char* keyword = m.circ ? "SCIRC" : (straight_in && straight_out ? "SLIN" : "SPL");
  char with[24 + kFixedChars] = "";
  if (m.velocity > 0.0 && m.velocity != block_velocity_) {
    check_krl_value("$VEL.CP", m.velocity, kMinCpVelocity, kMaxCpVelocity, "m/s", "the controller's $VEL_MA.CP");
    std::memcpy(with, " WITH $VEL.CP=", 15);
    *format_fixed(with + 14, m.velocity, 6) = '\0';
  }
  char buffer[2 * kMotionChars];
  const char* end = format_motion(buffer, keyword, m.circ ? &m.aux : nullptr, m.end, with);
  write_raw(buffer, static_cast<std::size_t>(end - buffer));
  last_dir_ = m.circ ? Eigen::Vector3d(xyz(m.end) - xyz(m.aux)) : dir;
}

// The next motion: the held one goes out first; a rapid that starts after a cut is a place to split at.
void KrlProgram::hold(const Held& next) {
  if (held_.active) release(&next, true);
  if (!next.cut && last_cut_) mark();
  last_cut_ = next.cut;
  held_ = next;
  held_.active = true;
}

void KrlProgram::line(std::string_view text) {
  // A comment line (a PPRINT, an operation's name through the .def's Comment address) holds outside text:
  // comment text as comment() writes it (control bytes blank, fold markers escaped, the one encoding).
  const std::size_t first = text.find_first_not_of(' ');
  if (first != std::string_view::npos && text[first] == ';') {
    return statement(std::string(text.substr(0, first)) + ";" +
                     comment_text(text.substr(first + 1, 510), options_.encoding));
  }
  if (text.find_first_of("\r\n") != std::string_view::npos) {
    throw InputError("KRL line '" + excerpt(text) + "': contains a line break");
  }
  const auto control = [](char c) { return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == '\x7F'; };
  if (std::any_of(text.begin(), text.end(), control)) {
    throw InputError("KRL line '" + excerpt(text) + "': contains a control byte");
  }
  // A statement beyond ASCII (a comment after a mapped AUXFUN line) in the file's one encoding.
  if (std::any_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; })) {
    return statement(encode_text(text, options_.encoding));
  }
  statement(text);
}

void KrlProgram::statement(std::string_view text) {
  std::string upper(text.substr(0, text.find(';')));
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const bool stops = upper.find("WAIT") != std::string::npos || upper.find("HALT") != std::string::npos;
  if (upper.rfind("INTERRUPT ON " + std::to_string(kSpindleInterrupt), 0) == 0) spindle_guard_ = true;
  if (upper.rfind("INTERRUPT OFF " + std::to_string(kSpindleInterrupt), 0) == 0) spindle_guard_ = false;
  release(nullptr, !stops);  // a statement that is no spline segment ends the block
  end_spline(!stops);
  write_raw(text.data(), text.size());
}

// A comment follows the held motion (it stood after it), and stands inside a spline block.
void KrlProgram::comment(std::string_view text) {
  // Outside text as comment text only: no CR/LF or control bytes, one encoding (krl_text.hpp).
  const std::string safe = ";" + comment_text(text.substr(0, 510), options_.encoding);
  const char* buffer = safe.data();
  const std::size_t n = safe.size();
  if (!held_.active) return write_raw(buffer, n);
  comments_.append(buffer, n);
  comments_.push_back('\n');
}

void KrlProgram::write_comments() {
  std::size_t at = 0;
  while (at < comments_.size()) {
    const std::size_t end = comments_.find('\n', at);
    write_raw(comments_.data() + at, end - at);
    at = end + 1;
  }
  comments_.clear();
}

// $VEL.CP outside a spline block; inside one the next segment carries it (WITH $VEL.CP=).
void KrlProgram::velocity(double v) {
  // The message only for a value out of range: formatting it for every motion cost 5 % of a post.
  if (!(v >= kMinCpVelocity && v <= kMaxCpVelocity)) {
    check_krl_value("$VEL.CP", v, kMinCpVelocity, kMaxCpVelocity, "m/s",
                    "feed " + format_number(v * 60000.0) + " mm/min; the controller's $VEL_MA.CP");
  }
  velocity_now_ = v;
  if (in_spline_ || held_.active) return;
  if (v == last_velocity_) return;
  last_velocity_ = v;
  char buffer[8 + kFixedChars];
  std::memcpy(buffer, "$VEL.CP=", 8);
  char* end = format_fixed(buffer + 8, v, 6);
  write_raw(buffer, static_cast<std::size_t>(end - buffer));
}

void KrlProgram::ptp(const E6Axis& axes, const E6Pos* pos) {
  static const char* const kNames[] = {"PTP A1", "PTP A2", "PTP A3", "PTP A4", "PTP A5", "PTP A6"};
  for (std::size_t i = 0; i < 6; ++i) check_coordinate(kNames[i], axes.a[i], "deg");
  check_coordinate("PTP E1", axes.e1, "mm");
  check_coordinate("PTP E2", axes.e2, "deg");
  release(nullptr, !spline_);  // a LIN may blend into a PTP; a spline block may not
  end_spline(false);
  if (file_ != nullptr) mark();
  last_cut_ = false;
  char buffer[kMotionChars];
  char* end = format_ptp(buffer, axes);
  write_raw(buffer, static_cast<std::size_t>(end - buffer));
  last_axes_ = axes;          // after the line: a part opened for it starts where the previous one ended
  has_xyz_ = pos != nullptr;  // else the next motion's direction is unknown here
  if (pos != nullptr) last_xyz_ = xyz(*pos);
}

void KrlProgram::lin(const E6Pos& pos, const E6Axis& axes, bool cut) {
  static const char* const kNames[] = {"LIN X", "LIN Y", "LIN Z", "LIN A", "LIN B", "LIN C", "LIN E1", "LIN E2"};
  check_pos(pos, kNames);
  Held m;
  m.end = pos;
  m.axes = axes;
  m.cut = cut;
  m.velocity = velocity_now_ > 0.0 ? velocity_now_ : last_velocity_;
  hold(m);
}

void KrlProgram::circ(const E6Pos& aux, const E6Pos& end, const E6Axis& axes, bool cut) {
  static const char* const kNames[] = {"CIRC X", "CIRC Y", "CIRC Z",  "CIRC A",
                                       "CIRC B", "CIRC C", "CIRC E1", "CIRC E2"};
  check_pos(aux, kNames);
  check_pos(end, kNames);
  Held m;
  m.circ = true;
  m.aux = aux;
  m.end = end;
  m.axes = axes;
  m.cut = cut;
  m.velocity = velocity_now_ > 0.0 ? velocity_now_ : last_velocity_;
  hold(m);
}

}  // namespace millcell
