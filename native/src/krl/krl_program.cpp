// KrlProgram: streams a KRL program into temporary files, split by lines and bytes, and moves the
// .src/.dat pairs into place on commit (KRL.md "Files and structure", "Large programs").
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "millcell/core/error.hpp"
#include "millcell/io/atomic_file.hpp"
#include "millcell/io/program_parts.hpp"
#include "millcell/krl/krl_pose.hpp"
#include "millcell/krl/krl_program.hpp"
#include "millcell/krl/krl_text.hpp"

namespace millcell {
namespace {

constexpr std::size_t kFileBuffer = 1 << 16;

std::string join_path(const std::string& dir, const std::string& file) {
  if (dir.empty()) return file;
  return dir.back() == '/' ? dir + file : dir + "/" + file;
}

std::FILE* open_for_writing(const std::filesystem::path& path, const std::string& shown) {
  std::FILE* f = open_file(path, "wb");
  if (f == nullptr) throw OutputError(shown + ": cannot write: " + std::strerror(errno));
  std::setvbuf(f, nullptr, _IOFBF, kFileBuffer);
  return f;
}

void write_text(std::FILE* f, const std::string& text, const std::string& shown) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) {
    throw OutputError(shown + ": write failed: " + std::strerror(errno));
  }
}

void close_file(std::FILE* f, const std::string& shown) {
  const bool bad = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || bad) throw OutputError(shown + ": write failed: " + std::strerror(errno));
}

std::string chunk_name(const std::string& name, std::size_t index) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "_%03zu", index);
  return name + digits;
}

std::string file_header() { return "&ACCESS RVP\r\n&REL 1\r\n"; }

// The most the final HOME adds to a part (its comment and the PTP).
constexpr std::size_t kHomeBytes = 64 + kMotionChars;

}  // namespace

// KRL files use CR LF line ends (as the controller writes them); every line below ends with "\r\n".

std::size_t max_lines_for(ControllerGeneration generation) {
  return generation == ControllerGeneration::kKrc2 ? 2500 : 1400;
}

KrlProgram::KrlProgram(std::shared_ptr<const Workcell> wc, KrlOptions options)
    : wc_(std::move(wc)), options_(std::move(options)), outputs_(path_from_utf8(options_.directory), options_.name) {
  if (wc_ == nullptr) throw InputError("KrlProgram: no workcell");
  check_module_name(options_.name);
  const ControllerModel& controller = wc_->controller();
  if (!controller.generation && !options_.generation) {
    throw InputError(wc_->source() +
                     ": controller: missing (controller = \"krc4\" or \"krc2\": selects the EK form "
                     "and the program size limits)");
  }
  generation_ = options_.generation ? *options_.generation : *controller.generation;
  if (!options_.X_WFl && !controller.X_WFl) {
    throw InputError(wc_->source() +
                     ": flange_frame: missing (the controller's flange frame in the DH wrist frame, "
                     "[x, y, z, a, b, c] mm, deg; the tool frame follows from it)");
  }
  X_FlT_ = tool_frame(*wc_, options_.X_WFl ? *options_.X_WFl : *controller.X_WFl);
  if (options_.tool_direction == 'X') X_FlT_ = X_FlT_ * x_along_tool();
  check_frame(options_.X_WFl ? "flange_frame: the tool frame $TOOL"
                             : wc_->source() + ": flange_frame and the links: the tool frame $TOOL",
              X_FlT_);
  check_frame("table_offset ($BASE's offset)", options_.X_TableFlB);
  home_ = e6axis_from_joints(*wc_, wc_->home());
  last_axes_ = home_;
  if (options_.max_lines == 0) options_.max_lines = max_lines_for(generation_);
  std::error_code ec;
  if (!std::filesystem::is_directory(path_from_utf8(options_.directory), ec)) {
    throw InputError(options_.directory + ": no such directory");
  }
  check_options();
}

KrlProgram::~KrlProgram() { discard(); }

std::FILE* KrlProgram::stage(const std::string& file, bool entry) {
  final_paths_.push_back(join_path(options_.directory, file));
  const std::filesystem::path staged = outputs_.add(path_from_utf8(final_paths_.back()), entry);
  if (final_paths_.size() == 1) {  // the set's lock is held from here: what is on the disk is decided now
    first_staged_ = staged;
    const std::filesystem::path dir = path_from_utf8(options_.directory);
    check_not_a_part(dir, options_.name);
    old_parts_ = parts_called_by(dir, options_.name);
  }
  return open_for_writing(staged, final_paths_.back());
}

void KrlProgram::open_chunk(bool continued) {
  const std::string name = chunk_name(options_.name, chunks_);
  file_ = stage(name + ".src", false);
  open_path_ = final_paths_.back();
  // Every part restates the settings so that it can be selected and run alone, but one that continues a
  // cut: its settings are the previous part's, and restating them would stop the advance run.
  const std::string header = file_header() + "DEF " + name + "( )\r\n" +
                             (continued ? continued_note() : settings_fold(options_.tool_number, options_.cdis));
  write_text(file_, header, open_path_);
  chunk_lines_ = static_cast<std::size_t>(std::count(header.begin(), header.end(), '\n')) + 1;
  chunk_bytes_ = header.size() + 5;  // + "END\r\n"
  flushed_body_lines_ = 0;
  has_mark_ = false;
  if (chunks_ == 0) first_part_prologue_ = header.size();
  total_bytes_ += chunk_bytes_;
  ++chunks_;
  if (!continued) open_part_settings();
}

// The start of a part: the first one goes HOME; a later one restates $VEL.CP and goes by PTP to the
// posture where the previous part ended (block selection of a part needs a PTP first).
void KrlProgram::open_part_settings() {
  static constexpr char kStart[] = ";PART START: PTP to where the previous part ended";
  if (chunks_ == 1) {
    const std::string home = home_lines(false);
    write_direct(home.data(), home.size() - 2);
    return;
  }
  write_direct(kStart, sizeof kStart - 1);
  char buffer[kMotionChars];
  write_direct(buffer, static_cast<std::size_t>(format_ptp(buffer, mark_axes_) - buffer));
  if (mark_velocity_ > 0.0) {
    char v[8 + kFixedChars];
    std::memcpy(v, "$VEL.CP=", 8);
    write_direct(v, static_cast<std::size_t>(format_fixed(v + 8, mark_velocity_, 6) - v));
  }
}

void KrlProgram::close_chunk() {
  if (file_ == nullptr) return;
  flush_tail();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fputs(("END\r\n" + interrupt_routines()).c_str(), f) < 0) {
    std::fclose(f);
    throw OutputError(open_path_ + ": write failed: " + std::strerror(errno));
  }
  close_file(f, open_path_);
}

// Whether `lines` more lines of `bytes` would overfill the part. Room is kept for the final HOME (three
// lines), END and the ENDSPLINE C_SPL of an open spline block.
bool KrlProgram::full(std::size_t lines, std::size_t bytes) const {
  const std::size_t block = in_spline_ ? 1 : 0;
  return chunk_lines_ + lines + 4 + block > options_.max_lines ||
         chunk_bytes_ + bytes + 2 * lines + kHomeBytes + 17 * block > options_.max_bytes;
}

// A place to split at: what was written so far goes into the file, the state there is kept.
void KrlProgram::mark() {
  flush_tail();
  has_mark_ = flushed_body_lines_ >= 4;
  mark_in_spline_ = in_spline_;
  mark_axes_ = last_axes_;
  mark_velocity_ = last_velocity_;
}

// The next part. At the last mark where there is one: the part ends there (a spline block open there
// ends exactly), the next one starts with a PTP to the mark's posture and takes the lines after it.
// Without a mark the part ends mid-cut and the next one continues it without a stop.
void KrlProgram::split() {
  if (options_.name.size() > 20) {
    throw InputError("name '" + options_.name +
                     "': a program that is split into NAME_000 ... needs a name of at most "
                     "20 characters (KRL allows 24)");
  }
  // The main calls every part (EXT NAME_nnn( ), NAME_nnn( )) within the same limits; beyond them (or 999) no load.
  // The header without its EXT lines (counted with the calls: building them each split was quadratic).
  const std::string head = main_header(false);
  const auto base = static_cast<std::size_t>(std::count(head.begin(), head.end(), '\n')) + 1;
  const std::size_t per_part = 2 * (options_.name.size() + 4) + 14;
  const std::size_t bytes = head.size() + 5 + per_part * (chunks_ + 1);
  if (chunks_ + 1 > 999 || base + 2 * (chunks_ + 1) > options_.max_lines || bytes > options_.max_bytes) {
    throw InputError(
        "name '" + options_.name + "': the program needs more than " + std::to_string(chunks_) +
        " parts, more than its main can call within " + std::to_string(options_.max_lines) + " lines (max_lines) and " +
        std::to_string(options_.max_bytes) +
        " bytes (max_bytes) or NAME_nnn can number (999): raise max_lines or max_bytes, or split the job in NX");
  }
  static constexpr char kSpline[] = "SPLINE";
  // The next part's start (header, settings, PTP, $VEL.CP, SPLINE) and the lines after the mark must fit.
  const std::string fold = settings_fold(options_.tool_number, options_.cdis);
  const std::size_t start = static_cast<std::size_t>(std::count(fold.begin(), fold.end(), '\n')) + 8;
  if (has_mark_ && start + tail_lines_ + 4 < options_.max_lines &&
      fold.size() + tail_.size() + 2 * kMotionChars + kHomeBytes < options_.max_bytes) {
    std::string tail = std::move(tail_);
    const std::size_t lines = tail_lines_;
    tail_.clear();
    tail_lines_ = 0;
    if (mark_in_spline_) write_direct("ENDSPLINE", 9);
    close_chunk();
    open_chunk(false);
    if (mark_in_spline_) write_direct(kSpline, sizeof kSpline - 1);
    tail_ = std::move(tail);
    tail_lines_ = lines;
    chunk_lines_ += lines;
    chunk_bytes_ += tail_.size();
    ++exact_stops_;
    return;
  }
  flush_tail();
  if (in_spline_) write_direct("ENDSPLINE C_SPL", 15);
  close_chunk();
  open_chunk(true);
  ++continued_parts_;
  if (in_spline_) write_direct(kSpline, sizeof kSpline - 1);
}

void KrlProgram::write_raw(const char* text, std::size_t size) {
  if (committed_) throw InputError(options_.name + ": program already committed");
  if (discarded_) throw InputError(options_.name + ": program discarded");
  if (file_ == nullptr) {
    open_chunk(false);  // the first line: no file exists before it
  } else if (full(1, size)) {
    split();
  }
  tail_.append(text, size);
  tail_.append("\r\n", 2);
  ++tail_lines_;
  ++chunk_lines_;
  chunk_bytes_ += size + 2;
  total_bytes_ += size + 2;
  ++body_lines_;
}

void KrlProgram::flush_tail() {
  if (tail_.empty() || file_ == nullptr) return;
  if (std::fwrite(tail_.data(), 1, tail_.size(), file_) != tail_.size()) {
    throw OutputError(open_path_ + ": write failed: " + std::strerror(errno));
  }
  flushed_body_lines_ += tail_lines_;
  tail_.clear();
  tail_lines_ = 0;
}

// A line straight into the part file (its start and end statements), after what is pending.
void KrlProgram::write_direct(const char* text, std::size_t size) {
  flush_tail();
  if (std::fwrite(text, 1, size, file_) != size || std::fwrite("\r\n", 1, 2, file_) != 2) {
    throw OutputError(open_path_ + ": write failed: " + std::strerror(errno));
  }
  const auto lines = static_cast<std::size_t>(std::count(text, text + size, '\n')) + 1;
  chunk_lines_ += lines;
  chunk_bytes_ += size + 2;
  total_bytes_ += size + 2;
  body_lines_ += lines;
}

// The main .src: the header, then the calls of the parts, or, when the body fitted into one file, that
// body inline (copied in blocks without the part's header and END; the part file is dropped).
void KrlProgram::write_main() {
  const std::string& name = options_.name;
  const std::filesystem::path chunk0 = first_staged_;
  std::FILE* f = stage(name + ".src", true);
  const std::string main_src = final_paths_.back();
  try {
    write_text(f, main_header(), main_src);
    if (chunks_ > 1) {
      for (std::size_t i = 0; i < chunks_; ++i) write_text(f, chunk_name(name, i) + "( )\r\n", main_src);
    } else if (chunks_ == 1) {
      // chunk_bytes_ counts the part's header, body and "END\r\n": the body alone goes into the main.
      append_file_part(chunk0, first_part_prologue_, chunk_bytes_ - first_part_prologue_ - 5, f, main_src);
      outputs_.drop(path_from_utf8(final_paths_.front()));
      final_paths_.erase(final_paths_.begin());
    }
    write_text(f, "END\r\n" + interrupt_routines(), main_src);
  } catch (...) {
    std::fclose(f);
    throw;
  }
  close_file(f, main_src);
}

// The .dat files: the main one holds the frames, each part gets an empty one.
void KrlProgram::write_dats() {
  auto write_dat = [&](const std::string& module, const std::string& body) {
    std::FILE* d = stage(module + ".dat", false);
    const std::string& dat = final_paths_.back();
    try {
      write_text(d, file_header() + "DEFDAT " + module + "\r\n" + body + "ENDDAT\r\n", dat);
    } catch (...) {
      std::fclose(d);
      throw;
    }
    close_file(d, dat);
  };
  const std::string frames;  // every frame is inline: a part run alone sees no other module's data
  write_dat(options_.name, frames);
  if (chunks_ > 1) {
    for (std::size_t i = 0; i < chunks_; ++i) write_dat(chunk_name(options_.name, i), "");
  }
}

// The parts of the earlier program that the new one lacks go with the commit (program_parts.hpp).
void KrlProgram::settle_parts() {
  std::vector<std::string> parts;
  for (std::size_t i = 0; chunks_ > 1 && i < chunks_; ++i) parts.push_back(chunk_name(options_.name, i));
  for (const std::string& path : stale_part_files(options_.directory, options_.name, parts, old_parts_)) {
    outputs_.remove_on_commit(path_from_utf8(path));
  }
}

KrlFiles KrlProgram::commit() {
  if (committed_) throw InputError(options_.name + ": program already committed");
  if (discarded_) throw InputError(options_.name + ": program discarded");
  try {
    release(nullptr, false);
    end_spline(false);
    if (file_ == nullptr) {
      open_chunk(false);
    } else if (full(3, kHomeBytes)) {
      split();
    }
    const std::string home = home_lines(true);
    write_direct(home.data(), home.size() - 2);
    close_chunk();
    write_main();
    write_dats();
    settle_parts();
    outputs_.commit();
  } catch (...) {
    discard();
    throw;
  }
  committed_ = true;
  KrlFiles files;
  const std::string main_src = join_path(options_.directory, options_.name + ".src");
  files.paths.push_back(main_src);
  for (const std::string& p : final_paths_) {
    if (p != main_src) files.paths.push_back(p);
  }
  files.modules = chunks_ > 1 ? chunks_ + 1 : 1;
  files.body_lines = body_lines_;
  files.bytes = total_bytes_;
  return files;
}

void KrlProgram::discard() {
  if (std::FILE* f = std::exchange(file_, nullptr)) std::fclose(f);
  outputs_.discard();
  if (!committed_) {
    final_paths_.clear();
    discarded_ = true;
  }
}

}  // namespace millcell
