// OutputSet (output_set.hpp): staging directories, the lock, the checked commit with its undo, the
// recovery of what a killed run left, and the cleanup on exit and on signals.
#include "millcell/io/output_set.hpp"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <system_error>
#include <unordered_map>

#include "millcell/core/error.hpp"
#include "millcell/io/atomic_file.hpp"
#include "output_recovery.hpp"
#include "platform.hpp"

namespace millcell {
namespace fs = std::filesystem;

struct OutputSet::State {
  struct File {
    fs::path target;
    fs::path staged;
    bool entry = false;
  };
  platform::LockFile lock;
  std::string token;
  std::vector<fs::path> stagings;  // DIR/.NAME~mc-TOKEN, the set's directory first
  std::vector<File> files;
  // Each file's target by its directory and name in lower case (twin_key): the case twins of one run,
  // without comparing every pair (a split program of 10^6 points has 800 parts).
  std::unordered_map<std::string, fs::path> by_folded_name;
  std::vector<fs::path> removals;
};

namespace {

constexpr const char* kManifest = "MANIFEST";  // the commit point: its rename
constexpr const char* kDirs = "DIRS";          // the other staging directories, for the cleanup
using recovery::staging_prefix;
using recovery::Step;

// Every live set, for the cleanup at exit and on signals. Every set operation holds the mutex, so a
// signal's cleanup waits for a commit in progress (and the set is then complete, not half moved).
struct Registry {
  std::mutex mutex;
  std::vector<OutputSet::State*> live;
  std::atomic<bool> ended{false};
  bool exit_hook = false;
};

Registry& registry() {
  static auto* r = new Registry;  // never destroyed: the exit hook runs after static destructors
  return *r;
}

void remove_temporaries(OutputSet::State& s) noexcept {
  std::error_code ec;
  for (auto it = s.stagings.rbegin(); it != s.stagings.rend(); ++it) fs::remove_all(*it, ec);
  s.stagings.clear();
  s.files.clear();
  s.by_folded_name.clear();
  s.removals.clear();
  s.lock.unlock();
}

void forget(OutputSet::State* s) {
  auto& live = registry().live;
  for (auto it = live.begin(); it != live.end(); ++it) {
    if (*it == s) {
      live.erase(it);
      return;
    }
  }
}

void clean_at_exit() {
  Registry& r = registry();
  if (r.ended.load()) return;
  const std::lock_guard<std::mutex> guard(r.mutex);
  for (OutputSet::State* s : r.live) remove_temporaries(*s);
}

void clean_on_signal() {
  Registry& r = registry();
  r.mutex.lock();  // kept: the process ends now, no set may move another file
  r.ended.store(true);
  for (OutputSet::State* s : r.live) remove_temporaries(*s);
}

std::string shown(const fs::path& p) { return utf8_from_path(p); }

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

bool read_only(const fs::path& p) {
  std::error_code ec;
  const fs::perms perms = fs::status(p, ec).permissions();
  return !ec &&
         (perms & (fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write)) == fs::perms::none;
}

// A name with ASCII letters in lower case: what Windows and macOS file systems (and the KRL controller, for
// module names) do not tell apart. Non-ASCII letters are left as they are (KRL names are ASCII).
std::string folded(const fs::path& name) {
  std::string text = utf8_from_path(name);
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// A file beside `target` whose name differs from it only in case is in the way: on a case-insensitive
// file system the two are one file (the new set would replace another program), on the controller one
// module. Refused on every platform, so that a run behaves the same on Linux, Windows and macOS.
void check_case_twin(const fs::path& target) {
  const std::string name = utf8_from_path(target.filename());
  const std::string fold = folded(target.filename());
  std::error_code ec;
  for (fs::directory_iterator it(target.parent_path(), ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path other = it->path().filename();
    if (utf8_from_path(other) != name && folded(other) == fold) {
      throw InputError(
          shown(target) + ": " + shown(it->path()) + " is there, a name that differs only in case " +
          "(one file on Windows and macOS, one module on the controller): remove it or choose another name");
    }
  }
}

// A target's directory and its name in lower case: two targets of one run with the same key are one
// file on a case-insensitive file system (and `target` is normal and absolute, so one spelling each).
std::string twin_key(const fs::path& target) {
  return utf8_from_path(target.parent_path()) + '\0' + folded(target.filename());
}

// A target must be a regular file, writable, or nothing yet, and have no twin in another case (checked
// when added and before the commit).
void check_target(const fs::path& target) {
  check_case_twin(target);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target, ec);
  if (!fs::exists(st)) return;
  if (fs::is_directory(st)) throw InputError(shown(target) + ": a directory is in the way of the output file");
  if (!fs::is_regular_file(st) && !fs::is_symlink(st)) throw InputError(shown(target) + ": not a regular file");
  if (read_only(target)) throw InputError(shown(target) + ": the existing file is read-only");
}

void make_staging(const fs::path& staging) {
  std::error_code ec;
  if (!fs::create_directory(staging, ec) || !fs::create_directory(staging / "new", ec) ||
      !fs::create_directory(staging / "old", ec)) {
    throw OutputError(shown(staging.parent_path()) + ": cannot create a temporary directory: " + ec.message());
  }
}

// The existing directory in which the files of `dir` are staged (`dir` itself, or its nearest existing
// ancestor when commit() is to create it).
fs::path existing_base(const fs::path& dir) {
  fs::path base = dir;
  while (!present(base)) {
    if (!base.has_relative_path()) throw InputError(shown(dir) + ": no such directory");
    base = base.parent_path();
  }
  std::error_code ec;
  if (!fs::is_directory(base, ec)) throw InputError(shown(base) + ": not a directory");
  if (read_only(base)) throw InputError(shown(base) + ": the directory is not writable");
  return base;
}

}  // namespace

void write_files_together(const std::vector<std::pair<fs::path, std::string>>& files,
                          const std::vector<fs::path>& inputs) {
  if (files.empty()) return;
  const fs::path first = fs::absolute(files.front().first);
  OutputSet set(first.parent_path(), utf8_from_path(first.filename()));
  for (const fs::path& input : inputs) set.protect(input);
  for (const auto& [path, text] : files) {
    std::FILE* f = open_file(set.add(path), "wb");
    if (f == nullptr) throw OutputError(shown(path) + ": cannot write: " + std::strerror(errno));
    const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !written) throw OutputError(shown(path) + ": write failed: " + std::strerror(errno));
  }
  set.commit();
}

void OutputSet::check_target(const fs::path& target) { millcell::check_target(target); }

void OutputSet::check_not_input(const fs::path& target, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  // A target not there yet (each new part of a split program) is no input: one stat, not two per input.
  if (inputs.empty() || !fs::exists(fs::status(target, ec))) return;
  for (const fs::path& input : inputs) {
    if (fs::equivalent(target, input, ec) && !ec) {
      throw InputError(shown(target) + ": is the input " + shown(input) +
                       " (the same file): an output may not replace an input");
    }
  }
}

void OutputSet::protect(const fs::path& input) {
  std::error_code ec;
  if (fs::exists(input, ec)) inputs_.push_back(fs::absolute(input, ec));
}

void remove_temporaries_on_signals() { platform::on_termination_signal(clean_on_signal); }

OutputSet::OutputSet(fs::path directory, std::string name) : directory_(std::move(directory)), name_(std::move(name)) {}

OutputSet::~OutputSet() { discard(); }

namespace {

// The lock, the recovery of killed runs and the set's own staging directory.
std::unique_ptr<OutputSet::State> start(const fs::path& directory, const std::string& name,
                                        std::vector<std::string>& warnings) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) {
    throw InputError(shown(directory) + (present(directory) ? ": not a directory" : ": no such directory"));
  }
  if (read_only(directory)) throw InputError(shown(directory) + ": the directory is not writable");
  auto s = std::make_unique<OutputSet::State>();
  s->token = unique_token();
  // One lock for the names that differ only in case, so that a clash between them is decided under it.
  const fs::path lock = directory / path_from_utf8("." + folded(path_from_utf8(name)) + "~mc.lock");
  if (!s->lock.try_lock(lock)) {
    throw InputError(shown(directory / path_from_utf8(name)) +
                     ": another run is writing output of the same name or of one differing only in case (lock " +
                     shown(lock) + ")");
  }
  for (std::string& w : recovery::recover(directory, name)) warnings.push_back(std::move(w));
  const fs::path staging = directory / path_from_utf8(staging_prefix(name) + s->token);
  make_staging(staging);
  s->stagings.push_back(staging);
  return s;
}

// The staging directory for files in `dir`, made (and listed in DIRS) on first use.
fs::path staging_for(OutputSet::State& s, const std::string& name, const fs::path& dir) {
  const fs::path base = existing_base(dir);
  for (const fs::path& staging : s.stagings) {
    if (staging.parent_path() == base) return staging;
  }
  fs::path staging = base / path_from_utf8(staging_prefix(name) + s.token);
  std::string list;
  for (std::size_t i = 1; i < s.stagings.size(); ++i) list += shown(s.stagings[i]) + "\n";
  write_file_atomically(s.stagings.front() / kDirs, list + shown(staging) + "\n");
  make_staging(staging);
  s.stagings.push_back(staging);
  return staging;
}

// An absolute, normal directory path without a trailing separator (so that paths compare equal).
fs::path normal_directory(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  return p;
}

fs::path absolute_target(const fs::path& target) {
  const std::string text = shown(target);
  if (text.find_first_of("\t\r\n") != std::string::npos) {
    throw InputError("output file '" + excerpt(text, 200) + "': a tab or line break in the name");
  }
  std::error_code ec;
  fs::path p = fs::absolute(target, ec).lexically_normal();
  if (ec || !p.has_filename()) throw InputError(text + ": not a file name");
  return p;
}

}  // namespace

fs::path OutputSet::add(const fs::path& target, bool entry) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> guard(r.mutex);
  if (r.ended.load()) throw InputError(shown(target) + ": the program is ending");
  const fs::path t = absolute_target(target);
  check_target(t);
  check_not_input(t, inputs_);
  if (!state_) {
    state_ = start(normal_directory(directory_), name_, warnings_);
    r.live.push_back(state_.get());
    if (!r.exit_hook) {
      r.exit_hook = true;
      std::atexit(clean_at_exit);
    }
  }
  const auto [twin, added] = state_->by_folded_name.emplace(twin_key(t), t);
  if (!added) {
    const fs::path& other = twin->second;
    if (other == t) throw InputError(shown(t) + ": written twice by one run");
    throw InputError(shown(t) + ": written by one run beside " + shown(other) + ", a name that differs only in case");
  }
  try {
    fs::path staged = staging_for(*state_, name_, t.parent_path()) / "new" / t.filename();
    state_->files.push_back({t, staged, entry});
    return staged;
  } catch (...) {
    state_->by_folded_name.erase(twin);
    throw;
  }
}

void OutputSet::drop(const fs::path& target) {
  const std::lock_guard<std::mutex> guard(registry().mutex);
  if (!state_) return;
  const fs::path t = absolute_target(target);
  auto& files = state_->files;
  for (auto it = files.begin(); it != files.end(); ++it) {
    if (it->target == t) {
      std::error_code ec;
      fs::remove(it->staged, ec);
      files.erase(it);
      state_->by_folded_name.erase(twin_key(t));
      return;
    }
  }
}

void OutputSet::remove_on_commit(const fs::path& target) {
  const std::lock_guard<std::mutex> guard(registry().mutex);
  if (state_) state_->removals.push_back(absolute_target(target));
}

std::vector<fs::path> OutputSet::targets() const {
  const std::lock_guard<std::mutex> guard(registry().mutex);
  std::vector<fs::path> out;
  if (state_) {
    for (const State::File& f : state_->files) out.push_back(f.target);
  }
  return out;
}

namespace {

// Checks, flushes each staged file to the disk, and lists the steps in their order: the entry files
// aside, every other file into place, the old set's left-overs aside, the entry files into place.
std::vector<Step> plan_commit(OutputSet::State& s, const std::string& name) {
  std::vector<Step> steps;
  std::vector<Step> entries;
  auto backup_of = [&](const fs::path& target) {
    return staging_for(s, name, target.parent_path()) / "old" / target.filename();
  };
  for (const OutputSet::State::File& f : s.files) {
    check_target(f.target);
    std::FILE* staged = open_file(f.staged, "ab");
    const bool synced = staged != nullptr && flush_to_disk(staged);
    if (staged == nullptr || std::fclose(staged) != 0 || !synced) {
      throw OutputError(shown(f.target) + ": the temporary file " + shown(f.staged) +
                        " is missing or cannot be flushed");
    }
    const Step step{true, f.staged, f.target, backup_of(f.target)};
    if (f.entry) {
      steps.insert(steps.begin(), Step{false, {}, f.target, step.backup});
      entries.push_back(step);
    } else {
      steps.push_back(step);
    }
  }
  for (const fs::path& removal : s.removals) {
    check_target(removal);
    if (present(removal)) steps.push_back(Step{false, {}, removal, backup_of(removal)});
  }
  steps.insert(steps.end(), entries.begin(), entries.end());
  return steps;
}

// Runs the steps; on a failure moves everything back in reverse order and removes the MANIFEST. When
// even that fails, the MANIFEST stays for the next run to complete the new set.
void apply_commit(const std::vector<Step>& steps, const fs::path& manifest, const std::string& name) {
  std::vector<std::pair<fs::path, fs::path>> done;  // renames from -> to
  std::vector<fs::path> made;                       // directories created
  auto move = [&done](const fs::path& from, const fs::path& to) {
    replace_file(from, to);
    done.emplace_back(from, to);
  };
  try {
    for (const Step& s : steps) {
      if (present(s.target)) move(s.target, s.backup);
      if (!s.place) continue;
      for (fs::path d = s.target.parent_path(); !present(d); d = d.parent_path()) made.push_back(d);
      fs::create_directories(s.target.parent_path());
      move(s.staged, s.target);
    }
  } catch (const std::exception& e) {
    bool restored = true;
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      try {
        replace_file(it->second, it->first);
      } catch (const std::exception&) {
        restored = false;
      }
    }
    std::error_code ec;
    for (const fs::path& d : made) fs::remove(d, ec);
    if (restored) {
      fs::remove(manifest, ec);
      throw OutputError(e.what());
    }
    throw OutputError(std::string(e.what()) + "; the earlier files could not all be put back: the next run of " + name +
                      " completes the new ones from " + shown(manifest));
  }
}

}  // namespace

void OutputSet::commit() {
  const std::lock_guard<std::mutex> guard(registry().mutex);
  if (!state_) return;
  State& s = *state_;
  const fs::path manifest = s.stagings.front() / kManifest;
  bool keep = false;
  try {
    for (const State::File& f : s.files) check_not_input(f.target, inputs_);
    for (const fs::path& removal : s.removals) check_not_input(removal, inputs_);
    const std::vector<Step> steps = plan_commit(s, name_);
    write_file_atomically(manifest, recovery::manifest_text(s.token, steps));
    try {
      apply_commit(steps, manifest, name_);
    } catch (...) {
      keep = present(manifest);
      throw;
    }
  } catch (...) {
    if (keep) s.stagings.clear();  // left for the next run to complete
    remove_temporaries(s);
    forget(state_.get());
    state_.reset();
    throw;
  }
  remove_temporaries(s);
  forget(state_.get());
  state_.reset();
}

void OutputSet::discard() {
  const std::lock_guard<std::mutex> guard(registry().mutex);
  if (!state_) return;
  remove_temporaries(*state_);
  forget(state_.get());
  state_.reset();
}

}  // namespace millcell
