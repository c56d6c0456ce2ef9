// The record rules of the CLSF reader (clsf.hpp): the check of each record kind and the table that maps
// a major word to its kind and check. Internal to the io layer (clsf.cpp and clsf_rules.cpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "millcell/core/error.hpp"
#include "millcell/io/clsf.hpp"

namespace millcell::clsf_detail {

/// `word` equals the upper-case `what`, ignoring the case of `word`.
bool equals_upper(const std::string& word, const char* what);
/// %g: a number in a message.
std::string short_number(double v);

/// The checks of one record: each fails with "FILE:LINE: RECORD: why".
struct Checker {
  const ClsfReader& reader;
  const ClsfRecord& rec;
  double unit_tolerance;

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(reader.path() + ":" + std::to_string(rec.line) + ": " + excerpt(rec.major) + ": " + why);
  }
  std::string arg_name(std::size_t i) const { return "argument " + std::to_string(i + 1); }
  double number(std::size_t i) const {
    if (i >= rec.args.size()) fail(arg_name(i) + " is missing");
    const ClsfArg& a = rec.args[i];
    if (!a.is_number) fail(arg_name(i) + ": expected a number, got '" + excerpt(a.word) + "'");
    if (!std::isfinite(a.number)) fail(arg_name(i) + ": not a finite number: '" + excerpt(a.word) + "'");
    return a.number;
  }
  const std::string& word(std::size_t i) const {
    if (i >= rec.args.size()) fail(arg_name(i) + " is missing");
    const ClsfArg& a = rec.args[i];
    if (a.is_number) fail(arg_name(i) + ": expected a word, got '" + excerpt(a.word) + "'");
    return a.word;
  }
  double coordinate(std::size_t i) const {
    const double v = number(i);
    if (std::abs(v) > kMaxClsfCoordinate) {
      fail(arg_name(i) + ": " + excerpt(rec.args[i].word) + " is beyond " + short_number(kMaxClsfCoordinate) +
           " mm, not a machining position");
    }
    return v;
  }
  Eigen::Vector3d point(std::size_t i) const { return {coordinate(i), coordinate(i + 1), coordinate(i + 2)}; }
  Eigen::Vector3d unit(std::size_t i, const char* what) const {
    const Eigen::Vector3d v{number(i), number(i + 1), number(i + 2)};
    const double n = v.norm();
    if (n < 1e-9) fail(std::string(what) + " is the zero vector");
    if (std::abs(n - 1.0) > unit_tolerance) {
      fail(std::string(what) + " is not a unit vector (norm " + std::to_string(n) + ")");
    }
    return v / n;
  }
  void count(std::size_t lo, std::size_t hi) const {
    const std::size_t n = rec.args.size();
    if (n < lo || n > hi) {
      const std::string expected = lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi);
      fail("expected " + expected + " arguments, got " + std::to_string(n));
    }
  }
  void one_of(std::size_t i, std::initializer_list<const char*> words) const {
    const std::string& w = word(i);
    for (const char* c : words) {
      if (equals_upper(w, c)) return;
    }
    std::string list;
    for (const char* c : words) list += (list.empty() ? "" : "|") + std::string(c);
    fail(arg_name(i) + ": expected " + list + ", got '" + excerpt(w) + "'");
  }
  void all_numbers() const {
    for (std::size_t i = 0; i < rec.args.size(); ++i) {
      if (rec.args[i].is_number) number(i);
    }
  }
  // Words of records other than PPRINT/INSERT are names and keywords: bounded.
  void short_words() const {
    for (std::size_t i = 0; i < rec.args.size(); ++i) {
      if (rec.args[i].word.size() > kMaxClsfWord) {
        fail(arg_name(i) + ": '" + excerpt(rec.args[i].word) + "' is longer than " + std::to_string(kMaxClsfWord) +
             " bytes");
      }
    }
  }
};

struct RecordRule {
  std::string_view major;
  ClsfKind kind;
  void (*check)(const Checker&);  // nullptr: the reader's own step (motions, NURBS)
};

/// The rule of a major word; nullptr for an unknown one.
const RecordRule* find_rule(const std::string& major);
/// PPRINT, INSERT, OPERATOR MESSAGE: the text's length.
void check_text(const Checker& c);
/// GOTO, FROM, GOHOME: the point, the modal tool axis, the distance moved.
void interpret_motion(const Checker& c, ClsfRecord& rec, Eigen::Vector3d& position, Eigen::Vector3d& axis);

}  // namespace millcell::clsf_detail
