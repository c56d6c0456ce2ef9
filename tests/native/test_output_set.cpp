// The output layer (atomic_file.hpp, output_set.hpp): atomic replace, the all-or-nothing set under an
// injected rename failure at every step of its commit, the lock, the target checks, names with spaces
// and non-ASCII characters, the recovery of what a killed run left, and KrlProgram on top of it.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "millcell/core/error.hpp"
#include "millcell/io/atomic_file.hpp"
#include "millcell/io/output_set.hpp"
#include "millcell/io/workcell_file.hpp"
#include "millcell/krl/krl_program.hpp"

namespace fs = std::filesystem;
using millcell::InputError;
using millcell::OutputSet;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("millcell_out_" + name + "_" + millcell::unique_token());
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Every entry of dir (hidden ones too), sorted.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().u8string());
  std::sort(names.begin(), names.end());
  return names;
}

// Writes a set of files with `tag` as their content; `parts` of them beside the entry file.
void write_set(OutputSet& set, const fs::path& dir, const std::string& tag, int parts) {
  for (int i = 0; i < parts; ++i) put(set.add(dir / ("P_00" + std::to_string(i) + ".src")), tag);
  put(set.add(dir / "P.dat"), tag);
  put(set.add(dir / "P.src", true), tag);
}

// The set in dir is wholly `tag`: every file of it exists and says so, nothing else is there.
void expect_set(const fs::path& dir, const std::string& tag, int parts) {
  std::vector<std::string> expected{"P.dat", "P.src"};
  for (int i = 0; i < parts; ++i) expected.push_back("P_00" + std::to_string(i) + ".src");
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(listing(dir), expected) << tag;
  for (const std::string& f : expected) EXPECT_EQ(slurp(dir / f), tag) << f;
}

}  // namespace

TEST(AtomicFile, ReplacesAndLeavesNoTemporary) {
  const fs::path dir = scratch("atomic");
  millcell::write_file_atomically(dir / "a.txt", "one");
  millcell::write_file_atomically(dir / "a.txt", "two");
  EXPECT_EQ(slurp(dir / "a.txt"), "two");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"a.txt"});
  millcell::fault::fail_rename_at(1);
  EXPECT_THROW(millcell::write_file_atomically(dir / "a.txt", "three"), InputError);
  millcell::fault::fail_rename_at(0);
  EXPECT_EQ(slurp(dir / "a.txt"), "two");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"a.txt"});
  const std::string token = millcell::unique_token();
  EXPECT_EQ(token.size(), 20U);
  EXPECT_NE(token, millcell::unique_token());
  fs::remove_all(dir);
}

// A rename failure at every step of the commit: afterwards the old set, whole, and nothing else; the
// step after the last one commits the new set. The new set has fewer parts, so the old one's extra
// part must also come back on failure and go on success.
TEST(OutputSet, RenameFailureAtEveryStepLeavesTheOldSet) {
  const fs::path dir = scratch("fault");
  {
    OutputSet old(dir, "P");
    write_set(old, dir, "old", 3);
    old.commit();
  }
  expect_set(dir, "old", 3);
  int steps = 0;
  for (int n = 1;; ++n) {
    OutputSet set(dir, "P");
    write_set(set, dir, "new", 2);
    set.remove_on_commit(dir / "P_002.src");
    millcell::fault::fail_rename_at(n);
    try {
      set.commit();
    } catch (const InputError& e) {
      millcell::fault::fail_rename_at(0);
      EXPECT_NE(std::string(e.what()).find("(injected)"), std::string::npos) << e.what();
      expect_set(dir, "old", 3);
      ++steps;
      continue;
    }
    millcell::fault::fail_rename_at(0);
    break;
  }
  expect_set(dir, "new", 2);
  // The manifest; P.src aside; P_000, P_001, P.dat each aside and into place; P_002 aside; P.src placed.
  EXPECT_EQ(steps, 10);
  fs::remove_all(dir);
}

TEST(OutputSet, NothingBeforeTheFirstFileNothingAfterDiscard) {
  const fs::path dir = scratch("lazy");
  {
    OutputSet set(dir, "P");
    EXPECT_TRUE(listing(dir).empty());
    put(set.add(dir / "P.src"), "x");
    EXPECT_EQ(listing(dir).size(), 2U);  // the lock and the staging directory, both hidden
    for (const std::string& f : listing(dir)) EXPECT_EQ(f[0], '.') << f;
  }
  EXPECT_TRUE(listing(dir).empty());
  fs::remove_all(dir);
}

TEST(OutputSet, SecondLiveSetOfTheSameNameFails) {
  const fs::path dir = scratch("lock");
  OutputSet first(dir, "P");
  put(first.add(dir / "P.src"), "first");
  OutputSet second(dir, "P");
  try {
    (void)second.add(dir / "P.src");
    FAIL() << "a second set of the same name was not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another run is writing output of the same name"), std::string::npos)
        << e.what();
  }
  OutputSet other(dir, "Q");  // another name is independent
  put(other.add(dir / "Q.src"), "q");
  other.commit();
  first.commit();
  EXPECT_EQ(slurp(dir / "P.src"), "first");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"P.src", "Q.src"}));
  fs::remove_all(dir);
}

// A directory or a read-only file in the way, a file as the directory, a read-only directory: an error
// naming the path, before anything moved.
TEST(OutputSet, TargetsAreCheckedFirst) {
  const fs::path dir = scratch("checks");
  put(dir / "P.src", "old");
  fs::create_directory(dir / "P.dat");
  {
    OutputSet set(dir, "P");
    try {
      (void)set.add(dir / "P.dat");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "P.dat").u8string() + ": a directory is in the way of the output file");
    }
  }
  {
    // Appears between add() and commit(): still refused, the old .src stays.
    OutputSet set(dir, "P");
    fs::remove(dir / "P.dat");
    put(set.add(dir / "P.src", true), "new");
    put(set.add(dir / "P.dat"), "new");
    fs::create_directory(dir / "P.dat");
    EXPECT_THROW(set.commit(), InputError);
  }
  EXPECT_EQ(slurp(dir / "P.src"), "old");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"P.dat", "P.src"}));
  fs::remove(dir / "P.dat");
  fs::permissions(dir / "P.src", fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  {
    OutputSet set(dir, "P");
    try {
      (void)set.add(dir / "P.src");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "P.src").u8string() + ": the existing file is read-only");
    }
  }
  fs::permissions(dir / "P.src", fs::perms::owner_all);
  {
    OutputSet set(dir / "P.src", "X");  // a file as the directory
    try {
      (void)set.add(dir / "P.src" / "X.src");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "P.src").u8string() + ": not a directory");
    }
  }
  fs::create_directory(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  {
    OutputSet set(dir / "ro", "X");
    try {
      (void)set.add(dir / "ro" / "X.src");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "ro").u8string() + ": the directory is not writable");
    }
  }
  fs::permissions(dir / "ro", fs::perms::owner_all);
  EXPECT_TRUE(listing(dir / "ro").empty());
  EXPECT_EQ(slurp(dir / "P.src"), "old");
  fs::remove_all(dir);
}

TEST(OutputSet, NamesWithSpacesAndNonAscii) {
  const fs::path dir = scratch("names") / millcell::path_from_utf8("Ausgabe Würfel ø");
  fs::create_directories(dir);
  const fs::path target = dir / millcell::path_from_utf8("Prüfung 1.toml");
  {
    OutputSet set(dir, millcell::utf8_from_path(target.filename()));
    put(set.add(target), "ok");
    set.commit();
  }
  EXPECT_EQ(slurp(target), "ok");
  EXPECT_EQ(listing(dir).size(), 1U);
  fs::remove_all(dir.parent_path());
}

// Files in several directories (a trace elsewhere, a report directory that does not exist yet).
TEST(OutputSet, SeveralDirectoriesCommitTogether) {
  const fs::path dir = scratch("dirs");
  fs::create_directory(dir / "krl");
  fs::create_directory(dir / "trace");
  {
    OutputSet set(dir / "krl", "P");
    put(set.add(dir / "krl" / "P.src", true), "src");
    put(set.add(dir / "trace" / "t.csv"), "csv");
    put(set.add(dir / "report" / "deep" / "report.txt"), "txt");
    EXPECT_FALSE(fs::exists(dir / "report"));
    set.commit();
  }
  EXPECT_EQ(slurp(dir / "krl" / "P.src"), "src");
  EXPECT_EQ(slurp(dir / "trace" / "t.csv"), "csv");
  EXPECT_EQ(slurp(dir / "report" / "deep" / "report.txt"), "txt");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"krl", "report", "trace"}));
  EXPECT_EQ(listing(dir / "trace"), std::vector<std::string>{"t.csv"});
  EXPECT_EQ(listing(dir / "krl"), std::vector<std::string>{"P.src"});
  // A failure removes the directory it made.
  {
    OutputSet set(dir / "krl", "P");
    put(set.add(dir / "krl" / "P.src", true), "src2");
    put(set.add(dir / "new" / "x.txt"), "x");
    millcell::fault::fail_rename_at(4);  // manifest, P.src aside, x.txt placed, then P.src fails
    EXPECT_THROW(set.commit(), InputError);
    millcell::fault::fail_rename_at(0);
  }
  EXPECT_EQ(slurp(dir / "krl" / "P.src"), "src");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"krl", "report", "trace"}));
  fs::remove_all(dir);
}

// A run id as unique_token() makes it (20 lowercase hex digits).
std::string run_id(char digit) { return std::string(20, digit); }

std::string manifest_line(const std::string& op, const std::vector<fs::path>& paths) {
  std::string line = op;
  for (const fs::path& p : paths) line += "\t" + p.u8string();
  return line + "\n";
}

// What a killed run leaves: staging without MANIFEST (killed while writing) is removed; staging with
// MANIFEST (killed inside the commit) is completed, by the next run of the same name.
TEST(OutputSet, NextRunCleansUpAfterAKilledOne) {
  const fs::path dir = scratch("stale");
  fs::create_directory(dir / "other");
  put(dir / "P.src", "old");
  put(dir / "P.dat", "old");
  // Killed while writing: a staging directory with a part and a second one listed in DIRS.
  const std::string dead1 = ".P~mc-" + run_id('1');
  fs::create_directories(dir / dead1 / "new");
  put(dir / dead1 / "new" / "P_000.src", "half");
  fs::create_directories(dir / "other" / dead1 / "new");
  put(dir / dead1 / "DIRS", (dir / "other" / dead1).u8string() + "\n");
  // Killed inside the commit, after P.dat was placed, before P.src: the new set is completed.
  const fs::path s = dir / (".P~mc-" + run_id('2'));
  fs::create_directories(s / "new");
  fs::create_directories(s / "old");
  put(s / "new" / "P.src", "new");
  fs::rename(dir / "P.src", s / "old" / "P.src");
  fs::rename(dir / "P.dat", s / "old" / "P.dat");
  put(dir / "P.dat", "new");
  put(s / "MANIFEST", "millcell output set 2\nid\t" + run_id('2') + "\n" +
                          manifest_line("stash", {dir / "P.src", s / "old" / "P.src"}) +
                          manifest_line("move", {s / "new" / "P.dat", dir / "P.dat", s / "old" / "P.dat"}) +
                          manifest_line("move", {s / "new" / "P.src", dir / "P.src", s / "old" / "P.src"}));
  put(dir / ".p~mc.lock", "");  // a killed holder's lock file: the lock itself died with it
  put(dir / ".Q~mc-live", "");  // another name's: not touched
  {
    OutputSet next(dir, "P");
    put(next.add(dir / "P.log"), "log");
    EXPECT_TRUE(next.warnings().empty());
    EXPECT_EQ(slurp(dir / "P.src"), "new");
    EXPECT_EQ(slurp(dir / "P.dat"), "new");
    EXPECT_FALSE(fs::exists(dir / dead1));
    EXPECT_FALSE(fs::exists(dir / "other" / dead1));
    EXPECT_FALSE(fs::exists(s));
    next.commit();
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{".Q~mc-live", "P.dat", "P.log", "P.src", "other"}));
  EXPECT_TRUE(listing(dir / "other").empty());
  fs::remove_all(dir);
}

// Regression: a recovery record planted in a shared output folder made the next post of P move any file
// the user can write. A record is acted on only if this user's run provably wrote it; anything else is
// left alone, with a warning naming it, and the run goes on.
TEST(OutputSet, RecoveryTrustsOnlyThisUsersOwnRecord) {
  const fs::path dir = scratch("planted");
  const fs::path elsewhere = scratch("victim");
  put(elsewhere / "precious.txt", "mine");
  put(dir / "precious.txt", "mine");
  auto plant = [&](const std::string& id, const std::string& manifest) {
    const fs::path s = dir / (".P~mc-" + id);
    fs::create_directories(s / "new");
    fs::create_directories(s / "old");
    put(s / "new" / "P.src", "evil");
    put(s / "MANIFEST", manifest);
    return s;
  };
  std::vector<fs::path> planted;
  // Today's format, moving a file from outside the folder over another one outside it.
  planted.push_back(plant(
      "a0", "millcell output set 1\n" +
                manifest_line("move", {elsewhere / "precious.txt", elsewhere / "gone.txt", elsewhere / "backup.txt"})));
  // The new format with the right id, but a target outside the folder, one through `..`, and one whose
  // staged file is not in the run's staging directory.
  const std::string b = run_id('b'), c = run_id('c'), d = run_id('d'), e = run_id('e');
  fs::path sb = dir / (".P~mc-" + b), sc = dir / (".P~mc-" + c), sd = dir / (".P~mc-" + d);
  planted.push_back(plant(
      b, "millcell output set 2\nid\t" + b + "\n" +
             manifest_line("move", {sb / "new" / "P.src", elsewhere / "precious.txt", sb / "old" / "precious.txt"})));
  planted.push_back(
      plant(c, "millcell output set 2\nid\t" + c + "\n" +
                   manifest_line("stash", {dir / "sub" / ".." / "precious.txt", sc / "old" / "precious.txt"})));
  planted.push_back(plant(
      d, "millcell output set 2\nid\t" + d + "\n" +
             manifest_line("move", {elsewhere / "precious.txt", dir / "precious.txt", sd / "old" / "precious.txt"})));
  // The right id and paths, but written by another user (as root the test can make one).
  const bool root = ::geteuid() == 0;
  if (root) {
    const fs::path se =
        plant(e, "millcell output set 2\nid\t" + e + "\n" +
                     manifest_line("stash", {dir / "precious.txt", dir / (".P~mc-" + e) / "old" / "precious.txt"}));
    for (const fs::path& p : {se, se / "MANIFEST", se / "new", se / "old", se / "new" / "P.src"}) {
      ASSERT_EQ(::lchown(p.c_str(), 4242, 4242), 0);
    }
    planted.push_back(se);
  }
  // A symbolic link in place of a staging directory.
  fs::create_directory_symlink(elsewhere, dir / (".P~mc-" + run_id('f')));
  planted.push_back(dir / (".P~mc-" + run_id('f')));
  {
    OutputSet next(dir, "P");
    put(next.add(dir / "P.src", true), "good");
    EXPECT_EQ(next.warnings().size(), planted.size());
    for (const std::string& w : next.warnings())
      EXPECT_NE(w.find(": left alone: not the record of an interrupted run of P"), std::string::npos) << w;
    next.commit();
  }
  EXPECT_EQ(slurp(dir / "P.src"), "good");
  EXPECT_EQ(slurp(dir / "precious.txt"), "mine");
  EXPECT_EQ(slurp(elsewhere / "precious.txt"), "mine");
  EXPECT_EQ(listing(elsewhere), (std::vector<std::string>{"precious.txt"}));
  for (std::size_t i = 0; i + 1 < planted.size(); ++i) EXPECT_TRUE(fs::exists(planted[i] / "MANIFEST")) << planted[i];
  EXPECT_TRUE(fs::is_symlink(planted.back()));
  fs::remove_all(dir);
  fs::remove_all(elsewhere);
}

// KrlProgram on the set: no file before the first line; a longer old program's parts go with the commit.
TEST(OutputSet, KrlProgramReplacesAWholeProgram) {
  const fs::path dir = scratch("krl");
  const auto wc = std::make_shared<const millcell::Workcell>(
      millcell::load_workcell(std::string(MILLCELL_SOURCE_DIR) + "/examples/workcells/idf_upv_kr15_2.toml"));
  millcell::KrlOptions o;
  o.directory = dir.u8string();
  o.name = "PROG";
  o.max_lines = 40;
  std::size_t modules = 0;
  {
    millcell::KrlProgram p(wc, o);
    EXPECT_TRUE(listing(dir).empty());
    for (int i = 0; i < 100; ++i) p.line("$OUT[1]=TRUE");
    modules = p.commit().modules;
  }
  EXPECT_GT(modules, 3U);
  EXPECT_EQ(listing(dir).size(), 2 * modules);
  o.max_lines = 20000;
  {
    millcell::KrlProgram p(wc, o);
    p.line("$OUT[2]=TRUE");
    EXPECT_EQ(p.commit().modules, 1U);
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"PROG.dat", "PROG.src"}));
  EXPECT_NE(slurp(dir / "PROG.src").find("$OUT[2]=TRUE"), std::string::npos);
  fs::remove_all(dir);
}

// A file whose name differs from a target only in case is in the way (one file on Windows and macOS, one
// module on the controller): refused before anything is written, on every platform; so are two targets
// of one run that differ only in case. The same name in the same case is replaced as always.
TEST(OutputSet, NamesThatDifferOnlyInCaseAreRefused) {
  const fs::path dir = scratch("case");
  put(dir / "Part_A.src", "old");
  put(dir / "Part_A.dat", "old");
  {
    OutputSet set(dir, "PART_a");
    try {
      (void)set.add(dir / "PART_a.src", true);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / "PART_a.src").u8string() + ": " + (dir / "Part_A.src").u8string() +
                                           " is there, a name that differs only in case (one file on Windows and "
                                           "macOS, one module on the controller): remove it or choose another name");
    }
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"Part_A.dat", "Part_A.src"}));
  {
    OutputSet set(dir, "T");
    put(set.add(dir / "T.csv"), "x");
    EXPECT_THROW((void)set.add(dir / "t.CSV"), InputError);
  }
  {
    OutputSet set(dir, "Part_A");
    put(set.add(dir / "Part_A.dat"), "new");
    put(set.add(dir / "Part_A.src", true), "new");
    set.commit();
  }
  EXPECT_EQ(slurp(dir / "Part_A.src"), "new");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"Part_A.dat", "Part_A.src"}));
  fs::remove_all(dir);
}

// One run's targets: the same one twice is refused, and so is one in another case, each naming the
// first; a dropped target may be added again; a thousand parts are told apart (by an index, not by
// comparing every pair).
TEST(OutputSet, ARunWritesEachTargetOnce) {
  const fs::path dir = scratch("once");
  OutputSet set(dir, "P");
  for (int i = 0; i < 1000; ++i) put(set.add(dir / ("P_" + std::to_string(1000 + i) + ".src")), "x");
  auto refusal = [&](const fs::path& target) {
    try {
      (void)set.add(target);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal(dir / "P_1500.src"), (dir / "P_1500.src").u8string() + ": written twice by one run");
  EXPECT_EQ(refusal(dir / "p_1500.SRC"), (dir / "p_1500.SRC").u8string() + ": written by one run beside " +
                                             (dir / "P_1500.src").u8string() + ", a name that differs only in case");
  set.drop(dir / "P_1500.src");
  EXPECT_EQ(refusal(dir / "p_1500.SRC"), "accepted");
  EXPECT_EQ(refusal(dir / "P_1999.src"), (dir / "P_1999.src").u8string() + ": written twice by one run");
  EXPECT_EQ(set.targets().size(), 1000U);
  set.discard();
  fs::remove_all(dir);
}

namespace {

// A KrlProgram `name` in `dir` with `lines` body lines, split at 40 lines a part.
std::size_t post_program(const fs::path& dir, const std::string& name, int lines) {
  const auto wc = std::make_shared<const millcell::Workcell>(
      millcell::load_workcell(std::string(MILLCELL_SOURCE_DIR) + "/examples/workcells/idf_upv_kr15_2.toml"));
  millcell::KrlOptions o;
  o.directory = dir.u8string();
  o.name = name;
  o.max_lines = 40;
  millcell::KrlProgram p(wc, o);
  for (int i = 0; i < lines; ++i) p.line("$OUT[1]=TRUE");
  return p.commit().modules;
}

std::string error_of(const fs::path& dir, const std::string& name, int lines) {
  try {
    post_program(dir, name, lines);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Regression: a program's parts are the modules its main calls, not whatever matches NAME_nnn. Posting X
// leaves an unrelated program X_005 alone; posting X_000 over part 0 of a split X, or splitting X into
// parts whose files belong to another program, is an error naming both and changes nothing.
TEST(OutputSet, AProgramOwnsOnlyThePartsItsMainCalls) {
  const fs::path dir = scratch("parts");
  EXPECT_EQ(post_program(dir, "X_005", 5), 1U);
  EXPECT_EQ(post_program(dir, "X", 5), 1U);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"X.dat", "X.src", "X_005.dat", "X_005.src"}));

  const fs::path split = scratch("split");
  const std::size_t modules = post_program(split, "X", 100);
  ASSERT_GT(modules, 3U);
  const std::vector<std::string> before = listing(split);
  const std::string slurped = slurp(split / "X_000.src");
  const std::string e = error_of(split, "X_000", 5);
  EXPECT_EQ(e, "name 'X_000': " + (split / "X_000.src").u8string() + " is part 000 of the split program " +
                   (split / "X.src").u8string() + ", which calls it: choose another name (or post X again)");
  EXPECT_EQ(error_of(split, "x_001", 5).find("name 'x_001': "), 0U);
  EXPECT_EQ(listing(split), before);
  EXPECT_EQ(slurp(split / "X_000.src"), slurped);

  // A shorter X drops its own parts only.
  EXPECT_EQ(post_program(split, "X", 5), 1U);
  EXPECT_EQ(listing(split), (std::vector<std::string>{"X.dat", "X.src"}));

  // Splitting X where a program X_001 of its own is: refused, naming the file.
  EXPECT_EQ(post_program(dir, "X_001", 5), 1U);
  const std::string clash = error_of(dir, "X", 100);
  EXPECT_EQ(clash.find((dir / "X_001.src").u8string() + ": there and not a part of X"), 0U) << clash;
  EXPECT_EQ(listing(dir),
            (std::vector<std::string>{"X.dat", "X.src", "X_001.dat", "X_001.src", "X_005.dat", "X_005.src"}));
  fs::remove_all(dir);
  fs::remove_all(split);
}

// Regression: concurrent runs named X and x both committed (the last one replaced the other's program
// on a case-insensitive file system). They share one lock now, so the clash is decided under it.
TEST(OutputSet, NamesThatDifferOnlyInCaseShareTheLock) {
  const fs::path dir = scratch("caselock");
  OutputSet upper(dir, "X");
  put(upper.add(dir / "X.src", true), "X");
  OutputSet lower(dir, "x");
  try {
    (void)lower.add(dir / "x.src", true);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another run is writing output of the same name"), std::string::npos)
        << e.what();
  }
  upper.commit();
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"X.src"}));
  fs::remove_all(dir);
}

// Regression: --trace could name the input CLSF or the workcell and overwrote it; millcell-calibrate
// --out could name --readings. An output that is an input (the same file, by identity: also through a
// hard link or a symbolic link) is refused before anything is written.
TEST(OutputSet, AnOutputMayNotBeAnInput) {
  const fs::path dir = scratch("inputs");
  put(dir / "job.cls", "clsf");
  fs::create_hard_link(dir / "job.cls", dir / "hard.csv");
  fs::create_symlink(dir / "job.cls", dir / "soft.csv");
  {
    OutputSet set(dir, "T");
    set.protect(dir / "job.cls");
    set.protect(dir / "missing.toml");  // not there: nothing to protect
    for (const char* name : {"job.cls", "hard.csv", "soft.csv"}) {
      try {
        (void)set.add(dir / name);
        FAIL() << name;
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), (dir / name).u8string() + ": is the input " + (dir / "job.cls").u8string() +
                                             " (the same file): an output may not replace an input");
      }
    }
    put(set.add(dir / "T.csv"), "trace");
    set.commit();
  }
  EXPECT_THROW(millcell::write_files_together({{dir / "out.toml", "x"}, {dir / "hard.csv", "y"}}, {dir / "job.cls"}),
               InputError);
  EXPECT_EQ(slurp(dir / "job.cls"), "clsf");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"T.csv", "hard.csv", "job.cls", "soft.csv"}));
  fs::remove_all(dir);
}
