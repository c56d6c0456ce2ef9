// Streaming CLSF reader (see clsf.hpp). A fixed 1 MiB read buffer, statements assembled in reused
// strings, arguments parsed with std::from_chars (plain decimals by an exact fast path): no heap allocation per GOTO
// once warmed up. The record rules (arity, numbers, words of each record kind) are in clsf_rules.cpp, the NURBS/ record
// and its B-spline in clsf_nurbs.cpp.
#include "millcell/io/clsf.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <utility>

#include "clsf_rules.hpp"
#include "millcell/core/error.hpp"
#include "millcell/io/atomic_file.hpp"

namespace millcell {
namespace {

constexpr std::size_t kBufferSize = std::size_t{1} << 20;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Trimmed [b, e) of s.
void trim_range(const std::string& s, std::size_t& b, std::size_t& e) {
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
}

// A plain decimal number ("-12.345": a sign, digits and at most one point, no exponent), scanned from
// `first` up to the first character that is not part of one (returned). `v` is set, and true returned in
// `exact`, when it has 1 to 19 digits whose digits m fit a double exactly (m <= 2^53) with at most 22 after
// the point: m / 10^k is one correctly rounded division of two exact doubles (Clinger's fast path), so v is
// the double std::from_chars gives, at a fraction of its cost. Else (std::from_chars decides) `exact` is
// false. The integer and the fraction digits are two loops, so a digit costs one test of its range.
const char* scan_plain_decimal(const char* first, const char* last, double& v, bool& exact) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const auto digit = [](char c) { return static_cast<unsigned>(c - '0'); };  // >= 10: not a digit
  const bool negative = first != last && *first == '-';
  if (negative) ++first;
  std::uint64_t m = 0;  // wraps past 19 digits, which are refused below
  const char* p = first;
  for (; p != last && digit(*p) < 10; ++p) m = 10 * m + digit(*p);
  std::ptrdiff_t digits = p - first;
  std::ptrdiff_t after_point = 0;
  if (p != last && *p == '.') {
    const char* fraction = ++p;
    for (; p != last && digit(*p) < 10; ++p) m = 10 * m + digit(*p);
    after_point = p - fraction;
    digits += after_point;
  }
  exact = digits > 0 && digits <= 19 && m <= (std::uint64_t{1} << 53) && after_point <= 22;
  if (exact)
    v = negative ? -(static_cast<double>(m) / kPow10[after_point]) : static_cast<double>(m) / kPow10[after_point];
  return p;
}

}  // namespace

const char* to_string(ClsfKind kind) {
  switch (kind) {
    case ClsfKind::kToolPath: return "TOOL PATH";
    case ClsfKind::kTldata: return "TLDATA";
    case ClsfKind::kMsys: return "MSYS";
    case ClsfKind::kLoadTool: return "LOAD";
    case ClsfKind::kSelectTool: return "SELECT";
    case ClsfKind::kSpindle: return "SPINDL";
    case ClsfKind::kFeedrate: return "FEDRAT";
    case ClsfKind::kRapid: return "RAPID";
    case ClsfKind::kGoto: return "GOTO";
    case ClsfKind::kCircle: return "CIRCLE";
    case ClsfKind::kCutcom: return "CUTCOM";
    case ClsfKind::kCoolant: return "COOLNT";
    case ClsfKind::kFrom: return "FROM";
    case ClsfKind::kGohome: return "GOHOME";
    case ClsfKind::kNurbs: return "NURBS";
    case ClsfKind::kEndOfPath: return "END-OF-PATH";
    case ClsfKind::kOpstop: return "OPSTOP";
    case ClsfKind::kStop: return "STOP";
    case ClsfKind::kDelay: return "DELAY";
    case ClsfKind::kPprint: return "PPRINT";
    case ClsfKind::kInsert: return "INSERT";
    case ClsfKind::kUnits: return "UNITS";
    case ClsfKind::kCycle: return "CYCLE";
    case ClsfKind::kAuxfun: return "AUXFUN";
    case ClsfKind::kPrefun: return "PREFUN";
    case ClsfKind::kOperatorMessage: return "OPERATOR MESSAGE";
    case ClsfKind::kOpskip: return "OPSKIP";
    case ClsfKind::kSeqno: return "SEQNO";
    case ClsfKind::kSet: return "SET";
    case ClsfKind::kClamp: return "CLAMP";
    case ClsfKind::kOrigin: return "ORIGIN";
    case ClsfKind::kRotate: return "ROTATE";
    case ClsfKind::kTurret: return "TURRET";
    case ClsfKind::kUde: return "UDE";
    case ClsfKind::kFini: return "FINI";
  }
  return "?";
}

// ---- reader ----------------------------------------------------------------------------------------

ClsfReader::ClsfReader(const std::string& path, ClsfOptions options) : path_(path), options_(std::move(options)) {
  // UTF-8 path (Tcl, command line): wide on Windows, so non-ASCII names open there too.
  const std::filesystem::path native = path_from_utf8(path);
  file_ = open_file(native, "rb");
  if (file_ == nullptr) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(native, ec);
  if (!ec) size_ = static_cast<std::uint64_t>(size);
  if (!(options_.nurbs_tolerance >= 1e-6 && options_.nurbs_tolerance <= 100.0)) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path + ": NURBS tolerance " + clsf_detail::short_number(options_.nurbs_tolerance) +
                     " mm: outside 1e-06 .. 100 mm");
  }
  buffer_.reset(new char[kBufferSize]);
  scratch_.args.reserve(16);
  dialect_ = options_.dialect;
  if (dialect_ == ClDialect::kAuto) dialect_ = detect_dialect(path, dialect_line_);
  if (dialect_ != ClDialect::kNx) translator_ = std::make_unique<AptTranslator>(dialect_, path_);
}

ClsfReader::~ClsfReader() {
  if (file_ != nullptr) std::fclose(file_);
}

void ClsfReader::fail(long line, const std::string& what, const std::string& why) const {
  throw InputError(path_ + ":" + std::to_string(line) + ": " + what + ": " + why);
}

bool ClsfReader::read_physical_line(std::string& out) {
  out.clear();
  for (;;) {
    if (begin_ == end_) {
      if (eof_) {
        if (out.empty()) return false;
        ++line_;
        return true;
      }
      end_ = std::fread(buffer_.get(), 1, kBufferSize, file_);
      begin_ = 0;
      if (end_ == 0) {
        if (std::ferror(file_)) throw InputError(path_ + ": read error: " + std::strerror(errno));
        eof_ = true;
        continue;
      }
    }
    const char* start = buffer_.get() + begin_;
    const void* nl = std::memchr(start, '\n', end_ - begin_);
    const std::size_t n =
        nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : end_ - begin_;
    if (out.size() + n > kMaxClsfStatement) {
      out.append(start, std::min<std::size_t>(n, 64));
      fail(line_ + 1, "CLSF",
           "line longer than " + std::to_string(kMaxClsfStatement) + " bytes: '" + excerpt(out) + "'");
    }
    out.append(start, n);
    if (nl != nullptr) {
      begin_ += n + 1;
      consumed_ += n + 1;
      ++line_;
      return true;
    }
    consumed_ += n;
    begin_ = end_;
  }
}

// A statement that opens with PPRINT/ or INSERT/: the rest of its line is text, so a '$' that ends it is
// part of the text, never a continuation (which would swallow the next statement, a GOTO say).
bool opens_text_record(const std::string& line, std::size_t b, std::size_t e) {
  const std::size_t slash = line.find('/', b);
  if (slash == std::string::npos || slash >= e) return false;
  std::size_t end = slash;
  while (end > b && (line[end - 1] == ' ' || line[end - 1] == '\t')) --end;
  const std::string major = line.substr(b, end - b);
  return clsf_detail::equals_upper(major, "PPRINT") || clsf_detail::equals_upper(major, "INSERT");
}

bool ClsfReader::read_statement(std::string& statement, long& first_line) {
  if (has_pending_) {
    statement.swap(pending_);
    first_line = pending_line_;
    has_pending_ = false;
    return true;
  }
  statement.clear();
  bool continuing = false;
  while (read_physical_line(physical_)) {
    std::size_t b = 0, e = physical_.size();
    if (line_ == 1 && physical_.compare(0, 3, "\xEF\xBB\xBF") == 0) b = 3;  // a UTF-8 byte order mark
    const std::size_t comment = physical_.find("$$");
    if (comment != std::string::npos) e = comment;
    trim_range(physical_, b, e);
    if (!continuing) first_line = line_;
    if (b >= e) continue;  // a comment or blank line (also inside a continued statement)
    const bool continued = physical_[e - 1] == '$' && (continuing || !opens_text_record(physical_, b, e));
    if (continued) --e;
    if (statement.size() + (e - b) > kMaxClsfStatement) {
      fail(first_line, "CLSF",
           "statement longer than " + std::to_string(kMaxClsfStatement) + " bytes: '" +
               excerpt(statement.empty() ? physical_.substr(b, 64) : statement) + "'");
    }
    statement.append(physical_, b, e - b);
    if (continued) {
      continuing = true;
      continue;
    }
    return true;
  }
  if (continuing) {
    fail(std::max(line_, 1L), "CLSF",
         "the file ends inside the statement continued ('$') from line " + std::to_string(first_line) + ": truncated?");
  }
  return false;
}

// The next NX statement: the file's own, or (APT dialects) the next of its rewrite.
bool ClsfReader::next_statement(std::string& statement, long& first_line) {
  if (!translator_) return read_statement(statement, first_line);
  while (rewritten_next_ == rewritten_.size()) {
    rewritten_.clear();
    rewritten_next_ = 0;
    if (!read_statement(statement, first_line)) {
      translator_->finish(std::max(line_, 1L));
      return false;
    }
    translator_->translate(statement, first_line, rewritten_);
  }
  NxStatement& s = rewritten_[rewritten_next_++];
  statement.swap(s.text);
  first_line = s.line;
  return true;
}

namespace {

// to = s[b, e): clear and append, cheaper than the general assign (which must allow overlap).
void set_text(std::string& to, const std::string& s, std::size_t b, std::size_t e) {
  to.clear();
  to.append(s.data() + b, e - b);
}

// One argument from `pos` (its text trimmed, its number if it is one): the common case, a plain decimal
// that ends at a comma or the statement's end (spaces around it), in one scan; anything else as
// std::from_chars reads the trimmed text. Returns the comma after it, or `end`.
const char* read_argument(const char* pos, const char* end, ClsfArg& arg) {
  const char* ab = pos;
  while (ab != end && is_space(*ab)) ++ab;
  const char* first = ab != end && *ab == '+' ? ab + 1 : ab;
  double v = 0.0;
  bool is_number = false;  // the fast path's exact decimal, else what std::from_chars accepts
  const char* ae = scan_plain_decimal(first, end, v, is_number);
  const char* after = ae;
  while (after != end && is_space(*after)) ++after;
  if (!is_number || (after != end && *after != ',')) {
    const void* comma = std::memchr(ab, ',', static_cast<std::size_t>(end - ab));
    after = comma != nullptr ? static_cast<const char*>(comma) : end;
    ae = after;
    while (ae != ab && is_space(ae[-1])) --ae;
    const auto res = std::from_chars(first, ae, v);
    is_number = ab != ae && res.ptr == ae && (res.ec == std::errc() || res.ec == std::errc::result_out_of_range);
    if (is_number && res.ec == std::errc::result_out_of_range) {
      v = std::strtod(std::string(ab, ae).c_str(), nullptr);  // +-inf on overflow (rejected later), 0 on underflow
    }
  }
  arg.word.clear();
  arg.word.append(ab, static_cast<std::size_t>(ae - ab));
  arg.is_number = is_number;
  arg.number = is_number ? v : 0.0;
  return after;
}

}  // namespace

void ClsfReader::parse(const std::string& statement, long line, ClsfRecord& rec) {
  rec.line = line;
  rec.axis_given = false;
  const std::size_t slash = statement.find('/');
  std::size_t b = 0, e = slash == std::string::npos ? statement.size() : slash;
  trim_range(statement, b, e);
  // The major word in upper case (CLSF is upper case; be lenient). Most records repeat the last one's:
  // then only its case is normalised again.
  if (std::string_view(statement).substr(b, e - b) != rec.major) set_text(rec.major, statement, b, e);
  for (char& c : rec.major) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  std::size_t used = 0;
  rec.text.clear();
  if (slash != std::string::npos) {
    std::size_t tb = slash + 1, te = statement.size();
    trim_range(statement, tb, te);
    set_text(rec.text, statement, tb, te);
    const char* const end = statement.data() + statement.size();
    const char* pos = statement.data() + slash + 1;
    if (tb != te) {
      for (;;) {
        if (used == kMaxClsfArgs)
          fail(line, excerpt(rec.major), "more than " + std::to_string(kMaxClsfArgs) + " arguments");
        if (used == rec.args.size()) rec.args.emplace_back();
        ClsfArg& arg = rec.args[used++];
        const char* comma = read_argument(pos, end, arg);
        if (comma == end) break;
        pos = comma + 1;
      }
    }
  }
  rec.args.resize(used);
}

using clsf_detail::Checker;

void ClsfReader::interpret(ClsfRecord& rec) {
  const clsf_detail::RecordRule* rule = clsf_detail::find_rule(rec.major);
  if (rule == nullptr) {
    if (rec.major.empty()) fail(rec.line, "CLSF", "empty record name");
    const std::vector<std::string>& udes = options_.ude_events;
    if (!options_.any_ude && std::find(udes.begin(), udes.end(), rec.major) == udes.end()) {
      fail(rec.line, excerpt(rec.major),
           std::string("unknown CLSF record (dialect ") + to_string(dialect_) + (translator_ ? ", rewritten)" : ")"));
    }
    rec.kind = ClsfKind::kUde;
    if (rec.text.size() > kMaxClsfText)
      fail(rec.line, excerpt(rec.major), "longer than " + std::to_string(kMaxClsfText) + " bytes");
    const std::string why = split_ude_parameters(rec.text, rec.args);
    if (!why.empty()) fail(rec.line, excerpt(rec.major), why);
    return;
  }
  rec.kind = rule->kind;
  const Checker c{*this, rec, options_.unit_tolerance};
  if (rule->check == clsf_detail::check_text) return clsf_detail::check_text(c);
  c.short_words();
  if (rule->check != nullptr) {
    rule->check(c);
    if (rec.kind == ClsfKind::kCircle) {
      rec.point = c.point(0);
      rec.axis = c.unit(3, "circle axis");
    } else if (rec.kind == ClsfKind::kToolPath) {
      rec.text = rec.args[0].word;
    }
    return;
  }
  if (rec.kind == ClsfKind::kNurbs) return read_nurbs(rec);
  clsf_detail::interpret_motion(c, rec, position_, axis_);
}

// TOOL PATH ... END-OF-PATH, as NX always writes it; at least one motion in the file.
void ClsfReader::check_structure(const ClsfRecord& rec) {
  if (finished_) fail(rec.line, excerpt(rec.major), "record after FINI (line " + std::to_string(fini_line_) + ")");
  switch (rec.kind) {
    case ClsfKind::kToolPath:
      if (path_line_ != 0)
        fail(rec.line, "TOOL PATH",
             "TOOL PATH/" + excerpt(path_name_) + " (line " + std::to_string(path_line_) + ") has no END-OF-PATH");
      path_name_ = rec.text;
      path_line_ = rec.line;
      break;
    case ClsfKind::kEndOfPath:
      if (path_line_ == 0) fail(rec.line, "END-OF-PATH", "outside a TOOL PATH");
      path_line_ = 0;
      break;
    case ClsfKind::kFini:
      if (path_line_ != 0)
        fail(rec.line, "FINI",
             "inside TOOL PATH/" + excerpt(path_name_) + " (line " + std::to_string(path_line_) +
                 "): END-OF-PATH is missing");
      finished_ = true;
      fini_line_ = rec.line;
      break;
    case ClsfKind::kGoto:
    case ClsfKind::kGohome:
    case ClsfKind::kNurbs:
    case ClsfKind::kCircle: ++motions_; break;
    default: break;
  }
}

void ClsfReader::check_complete() const {
  const long last = std::max(line_, 1L);
  if (path_line_ != 0) {
    fail(last, "CLSF",
         "the file ends inside TOOL PATH/" + excerpt(path_name_) + " (line " + std::to_string(path_line_) +
             "), without END-OF-PATH: truncated?");
  }
  if (motions_ == 0) fail(last, "CLSF", "no motion in the file (empty, or no GOTO in any TOOL PATH)");
}

bool ClsfReader::next(ClsfRecord& rec) {
  long line = 0;
  while (next_statement(statement_, line)) {
    parse(statement_, line, rec);
    if (rec.major == "PAINT") continue;
    interpret(rec);
    check_structure(rec);
    return true;
  }
  check_complete();
  return false;
}

}  // namespace millcell
