// KRL text (docs/KRL.md): field ranges, motion lines, frames, module names.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "millcell/core/error.hpp"
#include "millcell/core/rotation.hpp"
#include "millcell/krl/krl_format.hpp"
#include "millcell/krl/krl_text.hpp"

namespace millcell {

void check_module_name(std::string_view name) {
  const std::string quoted = "name '" + excerpt(name) + "': ";  // no raw CR or control byte in a message
  if (name.empty()) throw InputError(quoted + "empty");
  if (name.size() > 24) {
    throw InputError(quoted + "KRL module names have at most 24 characters (this has " + std::to_string(name.size()) +
                     ")");
  }
  if (std::isdigit(static_cast<unsigned char>(name[0])) != 0) throw InputError(quoted + "starts with a digit");
  for (const char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_') {
      throw InputError(quoted + "only letters, digits and '_' are allowed (found '" + excerpt(std::string(1, c)) +
                       "')");
    }
  }
  check_not_reserved(name);
}

void check_krl_value(std::string_view field, double value, double lo, double hi, std::string_view unit,
                     std::string_view why) {
  if (value >= lo && value <= hi) return;
  std::string message = std::string(field) + "=" + format_number(value) + " " + std::string(unit) + ": outside " +
                        format_number(lo) + " .. " + format_number(hi) + " " + std::string(unit);
  if (!why.empty()) message += " (" + std::string(why) + ")";
  throw InputError(message);
}

void check_frame(std::string_view field, const Pose& X) {
  static const char* const kNames[] = {" X", " Y", " Z", " A", " B", " C"};
  const std::array<double, 6> v = xyzabc_deg_from_pose(X);
  for (std::size_t i = 0; i < 6; ++i) {
    const double limit = i < 3 ? kMaxCoordinate : 180.0;
    check_krl_value(std::string(field) + kNames[i], v[i], -limit, limit, i < 3 ? "mm" : "deg",
                    i < 3 ? "a KRL REAL keeps 0.01 mm up to 100 m" : "");
  }
}

namespace {

// The names and separators put between the numbers are a few bytes each: a byte loop, not strlen and a
// memcpy call per name.
char* put(char* out, const char* text) {
  while (*text != '\0') *out++ = *text++;
  return out;
}

}  // namespace

namespace {

// "{<names[0]>v0,...,<names[5]>v5,E1 e1,E2 e2}" with 4 decimals: the body of an E6POS or E6AXIS.
char* format_aggregate(char* out, const char* const (&names)[6], const std::array<double, 6>& values, double e1,
                       double e2) {
  for (std::size_t i = 0; i < 6; ++i) {
    out = put(out, names[i]);
    out = format_fixed(out, values[i], 4);
  }
  out = put(out, ",E1 ");
  out = format_fixed(out, e1, 4);
  out = put(out, ",E2 ");
  out = format_fixed(out, e2, 4);
  return put(out, "}");
}

}  // namespace

char* format_lin(char* out, const E6Pos& pos) {
  static const char* const kNames[] = {"LIN {X ", ",Y ", ",Z ", ",A ", ",B ", ",C "};
  return put(format_aggregate(out, kNames, pos.xyzabc, pos.e1, pos.e2), " C_DIS");
}

namespace {

const char* const kPosNames[] = {"{X ", ",Y ", ",Z ", ",A ", ",B ", ",C "};

}  // namespace

char* format_circ(char* out, const E6Pos& aux, const E6Pos& end) {
  out = format_aggregate(put(out, "CIRC "), kPosNames, aux.xyzabc, aux.e1, aux.e2);
  out = format_aggregate(put(out, ","), kPosNames, end.xyzabc, end.e1, end.e2);
  return put(out, " C_DIS");
}

char* format_slin(char* out, const E6Pos& pos) {
  return format_aggregate(put(out, "SLIN "), kPosNames, pos.xyzabc, pos.e1, pos.e2);
}

char* format_scirc(char* out, const E6Pos& aux, const E6Pos& end) {
  out = format_aggregate(put(out, "SCIRC "), kPosNames, aux.xyzabc, aux.e1, aux.e2);
  return format_aggregate(put(out, ","), kPosNames, end.xyzabc, end.e1, end.e2);
}

char* format_motion(char* out, const char* keyword, const E6Pos* aux, const E6Pos& end, const char* suffix) {
  out = put(put(out, keyword), " ");
  if (aux != nullptr) out = put(format_aggregate(out, kPosNames, aux->xyzabc, aux->e1, aux->e2), ",");
  return put(format_aggregate(out, kPosNames, end.xyzabc, end.e1, end.e2), suffix);
}

char* format_ptp(char* out, const E6Axis& axes) {
  static const char* const kNames[] = {"PTP {A1 ", ",A2 ", ",A3 ", ",A4 ", ",A5 ", ",A6 "};
  return format_aggregate(out, kNames, axes.a, axes.e1, axes.e2);
}

std::string format_frame(const Pose& X) {
  static const char* const kNames[] = {"{X ", ",Y ", ",Z ", ",A ", ",B ", ",C "};
  const std::array<double, 6> v = xyzabc_deg_from_pose(X);
  char buffer[6 * kFixedChars + 32];
  char* out = buffer;
  for (std::size_t i = 0; i < 6; ++i) {
    out = put(out, kNames[i]);
    out = format_fixed(out, v[i], i < 3 ? kFramePositionDecimals : kFrameAngleDecimals);
  }
  out = put(out, "}");
  return std::string(buffer, out);
}

}  // namespace millcell
