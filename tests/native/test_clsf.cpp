// Tests of the streaming CLSF reader (native/src/io/clsf.cpp): every record type, the modal tool axis,
// comments and continuation, exact error messages, the NURBS curve against an independent B-spline
// evaluation, and the four real NX samples in ../shared/data/clsf.
#include "millcell/io/clsf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "millcell/core/error.hpp"

namespace millcell {
namespace {

namespace fs = std::filesystem;

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("millcell_test_clsf_" + name);
  std::ofstream(path) << text;
  return path.string();
}

// The InputError message of reading the whole file.
std::string read_error(const std::string& name, const std::string& text) {
  const std::string path = write_temp(name, text);
  try {
    ClsfReader reader(path);
    ClsfRecord rec;
    while (reader.next(rec)) {
    }
  } catch (const InputError& e) {
    std::string msg = e.what();
    const std::size_t at = msg.find(path);
    if (at == 0) msg.replace(0, path.size(), "FILE");
    return msg;
  }
  return "no error";
}

// Cox-de Boor recursion: an evaluation independent of the reader's de Boor triangle.
double basis(int i, int p, double u, const std::vector<double>& t) {
  if (p == 0) {
    const bool last = u == t.back() && t[i] < t[i + 1] && t[i + 1] == t.back();
    return (t[i] <= u && u < t[i + 1]) || last ? 1.0 : 0.0;
  }
  double a = 0.0, b = 0.0;
  if (t[i + p] > t[i]) a = (u - t[i]) / (t[i + p] - t[i]) * basis(i, p - 1, u, t);
  if (t[i + p + 1] > t[i + 1]) b = (t[i + p + 1] - u) / (t[i + p + 1] - t[i + 1]) * basis(i + 1, p - 1, u, t);
  return a + b;
}

Eigen::Vector3d cox_de_boor(int order, const std::vector<double>& t, const std::vector<Eigen::Vector3d>& P, double u) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i) s += basis(static_cast<int>(i), order - 1, u, t) * P[i];
  return s;
}

double distance_to_polyline(const Eigen::Vector3d& p, const Eigen::Vector3d& start,
                            const std::vector<Eigen::Vector3d>& pts) {
  double best = 1e300;
  Eigen::Vector3d a = start;
  for (const Eigen::Vector3d& b : pts) {
    const Eigen::Vector3d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + t * ab)).norm());
    a = b;
  }
  return best;
}

// Every record type of NX_POST.md's table, with comments, PAINT and a continued statement.
TEST(Clsf, ReadsEveryRecordType) {
  const std::string path = write_temp("all.cls",
                                      "TOOL PATH/OP1,TOOL,T1\n"
                                      "TLDATA/MILL,10.0000,1.0000,75.0000,0.0000,0.0000\n"
                                      "MSYS/1.0,2.0,3.0,1.0000000,0.0000000,0.0000000,0.0000000,1.0000000,0.0000000\n"
                                      "$$ centerline data\n"
                                      "PAINT/COLOR,186\n"
                                      "LOAD/TOOL,2,ADJUST,2 \n"
                                      "SELECT/TOOL,3\n"
                                      "SPINDL/RPM,12000.0000,CLW\n"
                                      "COOLNT/FLOOD\n"
                                      "FROM/0.0,0.0,100.0,0.0000000,0.0000000,1.0000000\n"
                                      "RAPID\n"
                                      "GOTO/1.0,2.0,3.0,0.0000000,0.6000000,0.8000000   $$ axis written\n"
                                      "FEDRAT/MMPM,250.0000\n"
                                      "GOTO/4.0,5.0,$\n"
                                      "6.0\n"
                                      "CUTCOM/LEFT,XYPLAN\n"
                                      "CIRCLE/0.0,0.0,6.0,0.0,0.0,-1.0,6.4031,0.0100,0.5000,10.0000,1.0000\n"
                                      "GOTO/5.0,-4.0,6.0\n"
                                      "CUTCOM/OFF\n"
                                      "OPSTOP\n"
                                      "STOP\n"
                                      "DELAY/2.5\n"
                                      "PPRINT/HELLO, WORLD\n"
                                      "INSERT/M00\n"
                                      "UNITS/MM\n"
                                      "SPINDL/OFF\n"
                                      "COOLNT/OFF\n"
                                      "GOHOME/0.0,0.0,100.0\n"
                                      "END-OF-PATH\n"
                                      "FINI\n");
  ClsfReader reader(path);
  ClsfRecord r;
  std::vector<std::pair<ClsfKind, long>> seen;
  std::vector<ClsfRecord> gotos;
  while (reader.next(r)) {
    seen.emplace_back(r.kind, r.line);
    if (r.kind == ClsfKind::kGoto) gotos.push_back(r);
    if (r.kind == ClsfKind::kPprint) {
      EXPECT_EQ(r.text, "HELLO, WORLD");
    }
    if (r.kind == ClsfKind::kCircle) {
      EXPECT_EQ(r.point, Eigen::Vector3d(0, 0, 6));
      EXPECT_EQ(r.axis, Eigen::Vector3d(0, 0, -1));
      EXPECT_DOUBLE_EQ(r.args[6].number, 6.4031);
    }
    if (r.kind == ClsfKind::kLoadTool) {
      ASSERT_EQ(r.args.size(), 4u);
      EXPECT_EQ(r.args[3].word, "2");
    }
  }
  const std::vector<std::pair<ClsfKind, long>> expected = {
      {ClsfKind::kToolPath, 1},   {ClsfKind::kTldata, 2},     {ClsfKind::kMsys, 3},      {ClsfKind::kLoadTool, 6},
      {ClsfKind::kSelectTool, 7}, {ClsfKind::kSpindle, 8},    {ClsfKind::kCoolant, 9},   {ClsfKind::kFrom, 10},
      {ClsfKind::kRapid, 11},     {ClsfKind::kGoto, 12},      {ClsfKind::kFeedrate, 13}, {ClsfKind::kGoto, 14},
      {ClsfKind::kCutcom, 16},    {ClsfKind::kCircle, 17},    {ClsfKind::kGoto, 18},     {ClsfKind::kCutcom, 19},
      {ClsfKind::kOpstop, 20},    {ClsfKind::kStop, 21},      {ClsfKind::kDelay, 22},    {ClsfKind::kPprint, 23},
      {ClsfKind::kInsert, 24},    {ClsfKind::kUnits, 25},     {ClsfKind::kSpindle, 26},  {ClsfKind::kCoolant, 27},
      {ClsfKind::kGohome, 28},    {ClsfKind::kEndOfPath, 29}, {ClsfKind::kFini, 30}};
  EXPECT_EQ(seen, expected);
  // The tool axis is modal: the continued GOTO (no i,j,k) keeps the one written before.
  ASSERT_EQ(gotos.size(), 3u);
  EXPECT_TRUE(gotos[0].axis_given);
  EXPECT_FALSE(gotos[1].axis_given);
  EXPECT_EQ(gotos[1].point, Eigen::Vector3d(4, 5, 6));
  EXPECT_NEAR((gotos[1].axis - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((gotos[2].axis - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(gotos[1].distance, std::sqrt(27.0));                     // from the GOTO before it
  EXPECT_DOUBLE_EQ(gotos[0].distance, std::sqrt(1.0 + 4.0 + 97.0 * 97.0));  // from the FROM point
  EXPECT_EQ(reader.bytes_read(), reader.file_size());
}

// NX's post commands (the ude.cdl events NX writes into a CLSF) are read with their arguments, and
// checked: AUXFUN/PREFUN need a whole number >= 0 (ude.cdl: TYPE i), OPSKIP ON or OFF, ORIGIN x,y,z.
TEST(Clsf, ReadsNxPostCommands) {
  const std::string head = "TOOL PATH/OP1,TOOL,T1\nGOTO/0,0,10\n";
  const std::string path = write_temp("commands.cls", head +
                                                          "AUXFUN/23\n"
                                                          "PREFUN/54,WORK OFFSET\n"
                                                          "OPERATOR MESSAGE/CHECK THE CLAMPS, THEN START\n"
                                                          "OPSKIP/ON\n"
                                                          "OPSKIP/OFF\n"
                                                          "SEQNO/100,10\n"
                                                          "SET/MODE,INCR\n"
                                                          "CLAMP/AAXIS,ON\n"
                                                          "ORIGIN/1.5,2,3\n"
                                                          "ROTATE/CAXIS,ABSOL,90,CLW\n"
                                                          "TURRET/1,FRONT\n"
                                                          "CIRCLE/0,0,0,0,0,1,5,0.01,0.5,10,0,TIMES,2\n"
                                                          "GOTO/5,0,0\n"
                                                          "END-OF-PATH\n");
  ClsfReader reader(path);
  ClsfRecord r;
  std::vector<ClsfKind> kinds;
  while (reader.next(r)) {
    kinds.push_back(r.kind);
    if (r.kind == ClsfKind::kOperatorMessage) {
      EXPECT_EQ(r.text, "CHECK THE CLAMPS, THEN START");
    }
    if (r.kind == ClsfKind::kPrefun) {
      ASSERT_EQ(r.args.size(), 2u);
      EXPECT_EQ(r.args[0].number, 54.0);
      EXPECT_EQ(r.args[1].word, "WORK OFFSET");
    }
    if (r.kind == ClsfKind::kOrigin) {
      EXPECT_EQ(r.args[0].number, 1.5);
    }
    if (r.kind == ClsfKind::kCircle) {
      EXPECT_EQ(r.args.back().number, 2.0);
    }
  }
  const std::vector<ClsfKind> expected = {
      ClsfKind::kToolPath, ClsfKind::kGoto,   ClsfKind::kAuxfun, ClsfKind::kPrefun, ClsfKind::kOperatorMessage,
      ClsfKind::kOpskip,   ClsfKind::kOpskip, ClsfKind::kSeqno,  ClsfKind::kSet,    ClsfKind::kClamp,
      ClsfKind::kOrigin,   ClsfKind::kRotate, ClsfKind::kTurret, ClsfKind::kCircle, ClsfKind::kGoto,
      ClsfKind::kEndOfPath};
  EXPECT_EQ(kinds, expected);
  EXPECT_STREQ(to_string(ClsfKind::kOperatorMessage), "OPERATOR MESSAGE");
  const std::string tail = "\nEND-OF-PATH\n";
  EXPECT_EQ(read_error("pc1", head + "AUXFUN/2.5" + tail), "FILE:3: AUXFUN: '2.5' is not a whole number >= 0");
  EXPECT_EQ(read_error("pc2", head + "PREFUN/-54" + tail), "FILE:3: PREFUN: '-54' is not a whole number >= 0");
  EXPECT_EQ(read_error("pc3", head + "PREFUN/G54" + tail), "FILE:3: PREFUN: argument 1: expected a number, got 'G54'");
  EXPECT_EQ(read_error("pc4", head + "OPSKIP/MAYBE" + tail),
            "FILE:3: OPSKIP: argument 1: expected ON|OFF, got 'MAYBE'");
  EXPECT_EQ(read_error("pc5", head + "ORIGIN/1,2" + tail), "FILE:3: ORIGIN: expected x,y,z");
  EXPECT_EQ(read_error("pc6", head + "SET/1" + tail), "FILE:3: SET: argument 1: expected a word, got '1'");
  EXPECT_EQ(read_error("pc7", head + "AUXFUN" + tail), "FILE:3: AUXFUN: the function number is missing");
  EXPECT_EQ(read_error("pc8", head + "OPERATOR MESSAGE/" + std::string(5000, 'M') + tail),
            "FILE:3: OPERATOR MESSAGE: text longer than 4096 bytes: "
            "'MMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMM... (5000 bytes)'");
}

// Bad input ends the read with "FILE:LINE: RECORD: why".
TEST(Clsf, ErrorsNameFileLineAndWhy) {
  const std::string head = "TOOL PATH/OP,TOOL,T\n";
  EXPECT_EQ(read_error("e1", head + "GOTO/1,2,3,4\n"), "FILE:2: GOTO: expected 3 or 6 numbers, got 4");
  EXPECT_EQ(read_error("e2", head + "FOO/1\n"), "FILE:2: FOO: unknown CLSF record (dialect nx)");
  EXPECT_EQ(read_error("e3", head + "GOTO/1,nan,3\n"), "FILE:2: GOTO: argument 2: not a finite number: 'nan'");
  EXPECT_EQ(read_error("e4", head + "GOTO/1,2,3,0,0,0\n"), "FILE:2: GOTO: tool axis is the zero vector");
  EXPECT_EQ(read_error("e5", head + "GOTO/1,2,3,0,0,2\n"),
            "FILE:2: GOTO: tool axis is not a unit vector (norm 2.000000)");
  EXPECT_EQ(read_error("e6", head + "GOTO/1,X,3\n"), "FILE:2: GOTO: argument 2: expected a number, got 'X'");
  EXPECT_EQ(read_error("e7", head + "$$ c\n\nKNOT/0.5,1.0\n"), "FILE:4: KNOT: KNOT outside a NURBS/ statement");
  EXPECT_EQ(read_error("e8", head + "FEDRAT/MMPM,-1\n"), "FILE:2: FEDRAT: negative feed rate -1");
  EXPECT_EQ(read_error("e9", head + "CIRCLE/0,0,0,0,0,1,0,0.01\n"), "FILE:2: CIRCLE: radius must be positive, got 0");
  EXPECT_EQ(read_error("e10", head + "MSYS/0,0,0,1,0,0,1,0,0\n"), "FILE:2: MSYS: X and Y axes are not orthogonal");
  EXPECT_EQ(read_error("e11", head + "SPINDL/RPM,100,LEFT\n"),
            "FILE:2: SPINDL: argument 3: expected CLW|CCLW, got 'LEFT'");
  EXPECT_EQ(read_error("e12", head + "GOTO/1,2,3\nNURBS/\nKNOT/0.5,1.0\nCNTRL/1,2,3\nGOTO/0,0,0\n"),
            "FILE:3: NURBS: 2 knot values need 4 CNTRL points, got 1");
  EXPECT_EQ(read_error("e13", head + "RAPID/5\n"), "FILE:2: RAPID: expected 0 arguments, got 1");
  EXPECT_EQ(read_error("e14", head + "CYCLE/DRILL,RAPTO,3.0,MMPM,100\n"),
            "FILE:2: CYCLE: FEDTO (the cycle depth) is missing");
  EXPECT_EQ(read_error("e16", head + "CYCLE/DRILL,RAPTO,FEDTO,1,MMPM,100\n"),
            "FILE:2: CYCLE: argument 2: RAPTO needs a number");
  EXPECT_EQ(read_error("e17", head + "CYCLE/OFF,1\n"), "FILE:2: CYCLE: expected 1 arguments, got 2");
  EXPECT_EQ(read_error("e18", head + "CYCLE/DRILL,DEEP,RAPTO,3.0,FEDTO,0.0,MMPM,250.0,STEP,2\nGOTO/0,0,0\nCYCLE/OFF\n"
                                     "END-OF-PATH\n"),
            "no error");
  EXPECT_EQ(read_error("e15", head + "GOTO/1,1e999,3\n"), "FILE:2: GOTO: argument 2: not a finite number: '1e999'");
  try {
    ClsfReader reader("/nonexistent/x.cls");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.cls: cannot open: No such file or directory");
  }
}

// A CLSF is complete or an error naming its last line: every TOOL PATH ends with END-OF-PATH (NX always
// writes it), the file has a motion, nothing follows FINI. A cut file (the bundled EPS block cut inside
// its first cutting GOTO, where "255.7786" became "2") would otherwise post a plunge.
TEST(Clsf, IncompleteFilesAreErrors) {
  std::ifstream in(std::string(MILLCELL_SOURCE_DIR) + "/examples/toolpaths/eps_block.cls", std::ios::binary);
  std::string eps(477, '\0');
  in.read(eps.data(), 477);
  EXPECT_EQ(eps.substr(eps.size() - 26), "GOTO/-300.0000,-300.0000,2");
  eps.erase(0, eps.find('\n') + 1);  // its UDE record (MILLCELL_PROGRAM): this reader is given no UDE events
  EXPECT_EQ(read_error("c1", eps),
            "FILE:11: CLSF: the file ends inside TOOL PATH/TERRAIN_FINISH (line 1), without END-OF-PATH: truncated?");
  EXPECT_EQ(read_error("c2", ""), "FILE:1: CLSF: no motion in the file (empty, or no GOTO in any TOOL PATH)");
  EXPECT_EQ(read_error("c3", "\n  \n\n"), "FILE:3: CLSF: no motion in the file (empty, or no GOTO in any TOOL PATH)");
  EXPECT_EQ(read_error("c4", "FINI\n"), "FILE:1: CLSF: no motion in the file (empty, or no GOTO in any TOOL PATH)");
  EXPECT_EQ(read_error("c5", "TOOL PATH/A,TOOL,T\nEND-OF-PATH\n"),
            "FILE:2: CLSF: no motion in the file (empty, or no GOTO in any TOOL PATH)");
  EXPECT_EQ(read_error("c6", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nTOOL PATH/B,TOOL,T\nGOTO/1,2,3\nEND-OF-PATH\n"),
            "FILE:3: TOOL PATH: TOOL PATH/A (line 1) has no END-OF-PATH");
  EXPECT_EQ(read_error("c7", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nFINI\n"),
            "FILE:3: FINI: inside TOOL PATH/A (line 1): END-OF-PATH is missing");
  EXPECT_EQ(read_error("c8", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nEND-OF-PATH\nFINI\nGOTO/1,2,3\n"),
            "FILE:5: GOTO: record after FINI (line 4)");
  EXPECT_EQ(read_error("c9", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nEND-OF-PATH\nEND-OF-PATH\n"),
            "FILE:4: END-OF-PATH: outside a TOOL PATH");
  EXPECT_EQ(read_error("c10", "TOOL PATH/A,TOOL,T\nGOTO/1,2,$\n"),
            "FILE:2: CLSF: the file ends inside the statement continued ('$') from line 2: truncated?");
  EXPECT_EQ(read_error("c11", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nEND-OF-PATH\nFINI\n"), "no error");
  EXPECT_EQ(read_error("c12", "TOOL PATH/A,TOOL,T\nGOTO/1,2,3\nEND-OF-PATH"), "no error");  // no final newline
}

// The work per record is bounded: statements, arguments, words, texts, coordinates, NURBS points; what
// is echoed is a short excerpt with the bytes escaped.
TEST(Clsf, LimitsAndExcerpts) {
  const std::string head = "TOOL PATH/OP,TOOL,T\n";
  EXPECT_EQ(read_error("l1", head + "PPRINT/" + std::string(100000, 'A') + "\n"),
            "FILE:2: CLSF: line longer than 65536 bytes: 'PPRINT/AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA... (64 bytes)'");
  EXPECT_EQ(read_error("l2", head + "PPRINT/" + std::string(5000, 'B') + "\n"),
            "FILE:2: PPRINT: text longer than 4096 bytes: 'BBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBBB... (5000 bytes)'");
  EXPECT_EQ(
      read_error("l3", head + "TLDATA/" + std::string(300, 'M') + ",1\n"),
      "FILE:2: TLDATA: argument 1: 'MMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMMM... (300 bytes)' is longer than 256 bytes");
  std::string many = "GOTO/1";
  for (int i = 0; i < 1100; ++i) many += ",1";
  EXPECT_EQ(read_error("l4", head + many + "\n"), "FILE:2: GOTO: more than 1024 arguments");
  EXPECT_EQ(read_error("l5", head + "GOTO/1e20,0,0\n"),
            "FILE:2: GOTO: argument 1: 1e20 is beyond 1e+06 mm, not a machining position");
  // A helix's TIMES counts full turns: a whole number from 0 to kMaxClsfTurns.
  const std::string helix = head + "GOTO/5,0,3\nCIRCLE/0,0,0,0,0,1,5,0.01,0.5,10,0,TIMES,";
  EXPECT_EQ(read_error("l6", helix + "2.5\nGOTO/5,0,0\nEND-OF-PATH\n"),
            "FILE:3: CIRCLE: TIMES,2.5: the number of full turns must be a whole number from 0 to 1000");
  EXPECT_EQ(read_error("l6b", helix + "-1\nGOTO/5,0,0\nEND-OF-PATH\n"),
            "FILE:3: CIRCLE: TIMES,-1: the number of full turns must be a whole number from 0 to 1000");
  EXPECT_EQ(read_error("l6c", helix + "1001\nGOTO/5,0,0\nEND-OF-PATH\n"),
            "FILE:3: CIRCLE: TIMES,1001: the number of full turns must be a whole number from 0 to 1000");
  EXPECT_EQ(read_error("l6d", helix + "MANY\nGOTO/5,0,0\nEND-OF-PATH\n"),
            "FILE:3: CIRCLE: argument 13: expected a number, got 'MANY'");
  EXPECT_EQ(read_error("l6e", helix + "2\nGOTO/5,0,0\nEND-OF-PATH\n"), "no error");
  EXPECT_EQ(read_error("l7", head + "GOTO/1,2,\xFF\xFE\n"),
            "FILE:2: GOTO: argument 3: expected a number, got '\\xFF\\xFE'");
  EXPECT_EQ(read_error("l8", head + std::string("GO\0TO/1,2,3\n", 12)),
            "FILE:2: GO\\x00TO: unknown CLSF record (dialect nx)");
  // A NURBS whose control points are 1e20 apart fails at its first CNTRL, without work.
  std::string wild = head + "GOTO/0,0,0\nNURBS/\nKNOT/0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0\n";
  for (int i = 0; i < 12; ++i) wild += "CNTRL/" + std::string(i % 2 ? "1e20" : "-1e20") + ",1e20,0\n";
  EXPECT_EQ(read_error("l9", wild + "END-OF-PATH\n"),
            "FILE:5: CNTRL: argument 1: -1e20 is beyond 1e+06 mm, not a machining position");
  // One inside the coordinate range that needs more points than the limit: an error, fast.
  std::string zigzag = head + "GOTO/0,0,0\nNURBS/\nKNOT/0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0\n";
  for (int i = 0; i < 12; ++i)
    zigzag += "CNTRL/" + std::string(i % 2 ? "9e5" : "-9e5") + "," + std::to_string(i) + "e4,0\n";
  const std::string path = write_temp("l10", zigzag + "END-OF-PATH\n");
  try {
    ClsfReader reader(path, ClsfOptions{1e-6, 1e-3, {}});
    ClsfRecord r;
    while (reader.next(r)) {
    }
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3: NURBS: the curve cannot be linearised within 1e-06 mm in 200000 points"),
              std::string::npos)
        << e.what();
  }
}

// The reader's de Boor evaluation equals the Cox-de Boor basis sum; the curve is clamped (it starts at
// the first and ends at the last control point); the linearisation stays within its chord tolerance.
TEST(Clsf, NurbsEvaluationAndLinearisation) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coord(-100.0, 100.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int inner = 1 + trial % 7;
    std::vector<double> knots(4, 0.0);
    std::vector<double> u_inner;
    for (int i = 0; i < inner; ++i) u_inner.push_back(std::uniform_real_distribution<double>(0.0, 1.0)(rng));
    std::sort(u_inner.begin(), u_inner.end());
    knots.insert(knots.end(), u_inner.begin(), u_inner.end());
    knots.insert(knots.end(), 4, 1.0);
    std::vector<Eigen::Vector3d> P(knots.size() - 4);
    for (auto& p : P) p = {coord(rng), coord(rng), coord(rng)};
    for (double u = 0.0; u <= 1.0; u += 1.0 / 97.0) {
      EXPECT_NEAR((evaluate_bspline(4, knots, P, u) - cox_de_boor(4, knots, P, u)).norm(), 0.0, 1e-9) << u;
    }
    EXPECT_NEAR((evaluate_bspline(4, knots, P, 0.0) - P.front()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((evaluate_bspline(4, knots, P, 1.0) - P.back()).norm(), 0.0, 1e-12);
    const double tol = 0.01;
    std::vector<Eigen::Vector3d> samples;
    ASSERT_TRUE(linearize_bspline(4, knots, P, tol, samples));
    ASSERT_FALSE(samples.empty());
    EXPECT_EQ(samples.back(), P.back());
    double worst = 0.0;
    for (int s = 0; s <= 4000; ++s) {
      worst = std::max(worst, distance_to_polyline(cox_de_boor(4, knots, P, s / 4000.0), P.front(), samples));
    }
    EXPECT_LT(worst, tol) << "trial " << trial;
  }
}

// A NURBS/ statement as NX writes it starts at the current position, uses [0,0,0,0, KNOT..., 1,1,1] and
// ends at the last CNTRL point; the record after it is still returned.
TEST(Clsf, NurbsRecordFromCurrentPosition) {
  const std::string path = write_temp("nurbs.cls",
                                      "TOOL PATH/OP,TOOL,T\n"
                                      "GOTO/0.0,0.0,0.0\n"
                                      "NURBS/\n"
                                      "KNOT/0.5,1.0\n"
                                      "CNTRL/1.0,1.0,0.0\n"
                                      "CNTRL/2.0,1.0,0.0\n"
                                      "PAINT/COLOR,31\n"
                                      "CNTRL/3.0,0.0,0.0\n"
                                      "CNTRL/4.0,0.0,1.0\n"
                                      "GOTO/5.0,0.0,1.0\n"
                                      "END-OF-PATH\n");
  ClsfReader reader(path, ClsfOptions{0.001, 1e-3, {}});
  ClsfRecord r;
  ASSERT_TRUE(reader.next(r));
  ASSERT_TRUE(reader.next(r));
  ASSERT_TRUE(reader.next(r));
  ASSERT_EQ(r.kind, ClsfKind::kNurbs);
  EXPECT_EQ(r.line, 3);
  EXPECT_EQ(r.nurbs.knots, (std::vector<double>{0, 0, 0, 0, 0.5, 1, 1, 1, 1}));
  ASSERT_EQ(r.nurbs.points.size(), 5u);
  EXPECT_EQ(r.nurbs.points.front(), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.nurbs.samples.back(), Eigen::Vector3d(4, 0, 1));
  EXPECT_GT(r.nurbs.samples.size(), 4u);
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, ClsfKind::kGoto);
  EXPECT_EQ(r.line, 10);
  ASSERT_TRUE(reader.next(r));
  EXPECT_FALSE(reader.next(r));
}

// Statements across the 1 MiB read-buffer boundary come out whole and in order.
TEST(Clsf, StreamsAcrossBufferBoundaries) {
  std::string text = "TOOL PATH/OP,TOOL,T\n";
  const int n = 60000;  // ~1.7 MB
  for (int i = 0; i < n; ++i) text += "GOTO/" + std::to_string(i) + ".0000,1.2345,-6.7890\n";
  text += "END-OF-PATH";  // no final newline
  const std::string path = write_temp("big.cls", text);
  ClsfReader reader(path);
  ClsfRecord r;
  ASSERT_TRUE(reader.next(r));
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(reader.next(r));
    ASSERT_EQ(r.kind, ClsfKind::kGoto);
    ASSERT_EQ(r.point, Eigen::Vector3d(i, 1.2345, -6.789)) << i;
    ASSERT_EQ(r.line, i + 2);
  }
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, ClsfKind::kEndOfPath);
  EXPECT_FALSE(reader.next(r));
}

// Every number reads as the double std::from_chars gives, bit for bit: plain decimals of every length
// (the reader's exact fast path, and past it: more than 19 digits, more than 2^53, more than 22
// decimals), leading zeros, a bare point, signs, and exponents (from_chars itself).
TEST(Clsf, NumbersReadAsFromChars) {
  std::mt19937_64 rng(28);
  auto digits = [&](int n) {
    std::string d;
    for (int i = 0; i < n; ++i) d += static_cast<char>('0' + rng() % 10);
    return d;
  };
  std::vector<std::string> numbers = {"0",
                                      "-0",
                                      "-0.000",
                                      ".5",
                                      "-.5",
                                      "5.",
                                      "9007.199254740992",
                                      "9007.199254740993",
                                      "0.1234567890123456789012",
                                      "1e5",
                                      "-2.5E-3",
                                      "00000000000000000001.25",
                                      "0.30000000000000004",
                                      "12.3456789012345678901"};
  for (int i = 0; i < 20000; ++i) {
    std::string n = rng() % 2 ? "-" : "";
    n += digits(static_cast<int>(rng() % 7));  // within the reader's 1e6 mm
    if (rng() % 4 != 0) n += "." + digits(static_cast<int>(rng() % 26));
    if (n.empty() || n == "-" || n == "." || n == "-.") n += "7";
    if (rng() % 16 == 0) n += "E" + std::to_string(-static_cast<int>(rng() % 20));
    numbers.push_back(n);
  }
  while (numbers.size() % 3 != 0) numbers.emplace_back("1");
  // Some written with a '+', some with spaces or tabs around them (the one-scan path must stop there).
  const char* const pads[] = {"", "", "", " ", "\t", "  "};
  auto written = [&](const std::string& n) {
    const std::string sign = n[0] != '-' && rng() % 8 == 0 ? "+" : "";
    return pads[rng() % 6] + sign + n + pads[rng() % 6];
  };
  std::string text = "TOOL PATH/OP,TOOL,T\n";
  for (std::size_t i = 0; i < numbers.size(); i += 3) {
    text += "GOTO/" + written(numbers[i]) + "," + written(numbers[i + 1]) + "," + written(numbers[i + 2]) + "\n";
  }
  text += "END-OF-PATH\n";
  ClsfReader reader(write_temp("numbers.cls", text));
  ClsfRecord r;
  ASSERT_TRUE(reader.next(r));
  for (std::size_t i = 0; i < numbers.size(); i += 3) {
    ASSERT_TRUE(reader.next(r));
    for (int k = 0; k < 3; ++k) {
      const std::string& n = numbers[i + static_cast<std::size_t>(k)];
      double expected = 0.0;
      std::from_chars(n.data(), n.data() + n.size(), expected);
      ASSERT_EQ(std::memcmp(&expected, &r.point[k], sizeof(double)), 0) << n << " read as " << r.point[k];
    }
  }
}

// Each argument's text is its trimmed text and it is a number exactly when all of it is one: the
// one-scan path for plain decimals and the std::from_chars path for the rest agree.
TEST(Clsf, ArgumentsAreTrimmedWordsAndNumbers) {
  const std::string path = write_temp("args.cls",
                                      "TOOL PATH/OP,TOOL,T\n"
                                      "SET/ MODE ,+4.5\t, 1 2,-.5,,7e1 , X9 ,12.,1.2.3,+, -3 ,12AB\n"
                                      "END-OF-PATH\n");
  ClsfReader reader(path);
  ClsfRecord r;
  ASSERT_TRUE(reader.next(r));
  ASSERT_TRUE(reader.next(r));
  ASSERT_EQ(r.kind, ClsfKind::kSet);
  const std::vector<std::tuple<std::string, bool, double>> expected = {
      {"MODE", false, 0.0},  {"+4.5", true, 4.5}, {"1 2", false, 0.0}, {"-.5", true, -0.5},
      {"", false, 0.0},      {"7e1", true, 70.0}, {"X9", false, 0.0},  {"12.", true, 12.0},
      {"1.2.3", false, 0.0}, {"+", false, 0.0},   {"-3", true, -3.0},  {"12AB", false, 0.0}};
  ASSERT_EQ(r.args.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(r.args[i].word, std::get<0>(expected[i])) << i;
    EXPECT_EQ(r.args[i].is_number, std::get<1>(expected[i])) << i;
    EXPECT_EQ(r.args[i].number, std::get<2>(expected[i])) << i;
  }
}

// A UTF-8 byte order mark, CR LF line ends and blank lines do not disturb the records or line numbers.
TEST(Clsf, ByteOrderMarkAndCrLf) {
  const std::string path =
      write_temp("bom.cls", "\xEF\xBB\xBFTOOL PATH/OP,TOOL,T\r\n\r\nGOTO/1,2,3\r\nEND-OF-PATH\r\n");
  ClsfReader reader(path);
  ClsfRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, ClsfKind::kToolPath);
  EXPECT_EQ(r.text, "OP");
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, ClsfKind::kGoto);
  EXPECT_EQ(r.line, 3);
  EXPECT_EQ(r.point, Eigen::Vector3d(1, 2, 3));
  ASSERT_TRUE(reader.next(r));
  EXPECT_FALSE(reader.next(r));
}

// The real NX samples live beside the repository (not redistributable): absent, a case skips, or fails
// when CI is set (scripts/test counts the skips by this message).
#define MILLCELL_REQUIRE_SAMPLES(dir)                                                                               \
  do {                                                                                                              \
    if (!fs::is_directory(dir)) {                                                                                   \
      if (std::getenv("CI")) FAIL() << "real NX samples absent: " << fs::path(dir).string() << " (required in CI)"; \
      GTEST_SKIP() << "real NX samples absent: " << fs::path(dir).string();                                         \
    }                                                                                                               \
  } while (0)

// The four real NX samples read completely; record counts equal a plain line count of the files.
TEST(Clsf, RealNxSamples) {
  const fs::path dir = MILLCELL_SAMPLES_DIR;
  MILLCELL_REQUIRE_SAMPLES(dir);
  struct Expect {
    const char* file;
    std::map<ClsfKind, int> counts;
  };
  const std::vector<Expect> expected = {
      {"cutcom.clsf",
       {{ClsfKind::kGoto, 566},
        {ClsfKind::kCircle, 140},
        {ClsfKind::kCutcom, 140},
        {ClsfKind::kRapid, 76},
        {ClsfKind::kEndOfPath, 1}}},
      {"nurbs.clsf", {{ClsfKind::kGoto, 78}, {ClsfKind::kNurbs, 70}, {ClsfKind::kEndOfPath, 1}}},
      {"ust_a.cls",
       {{ClsfKind::kGoto, 546}, {ClsfKind::kLoadTool, 1}, {ClsfKind::kSelectTool, 1}, {ClsfKind::kRapid, 38}}},
      {"_4_SVERL_63_N2.cls",
       {{ClsfKind::kGoto, 89}, {ClsfKind::kFrom, 1}, {ClsfKind::kGohome, 1}, {ClsfKind::kRapid, 60}}},
  };
  for (const Expect& e : expected) {
    ClsfReader reader((dir / e.file).string());
    ClsfRecord r;
    std::map<ClsfKind, int> counts;
    std::size_t nurbs_points = 0;
    while (reader.next(r)) {
      ++counts[r.kind];
      if (r.kind == ClsfKind::kNurbs) {
        nurbs_points += r.nurbs.points.size() - 1;
        EXPECT_EQ(r.nurbs.knots.size(), r.nurbs.points.size() + 4);
      }
    }
    for (const auto& [kind, n] : e.counts) EXPECT_EQ(counts[kind], n) << e.file << " " << to_string(kind);
    if (std::string(e.file) == "nurbs.clsf") {
      EXPECT_EQ(nurbs_points, 1413u);  // every CNTRL record
    }
  }
}

// Seeded mutations of a real NX sample (characters replaced, deleted or inserted, lines cut): the reader
// either reads the file or throws InputError "FILE:LINE: ..." with a line inside the file - never a
// crash, a hang or another exception.
TEST(Clsf, MutatedSamplesFailCleanly) {
  MILLCELL_REQUIRE_SAMPLES(fs::path(MILLCELL_SAMPLES_DIR));
  const fs::path sample = fs::path(MILLCELL_SAMPLES_DIR) / "cutcom.clsf";
  std::ifstream in(sample);
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const long lines = static_cast<long>(std::count(original.begin(), original.end(), '\n'));
  std::mt19937 rng(7);
  const std::string alphabet = ",/.-+0123456789eEABCIJKXYZ$ \t\n";
  int failures = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string text = original;
    for (int m = 0; m < 1 + trial % 3; ++m) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
      const char c = alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
      switch (trial % 4) {
        case 0: text[at] = c; break;
        case 1: text.erase(at, 1); break;
        case 2: text.insert(at, 1, c); break;
        default: text.erase(at, std::min<std::size_t>(text.find('\n', at) - at, text.size() - at)); break;
      }
    }
    const std::string path = write_temp("fuzz.cls", text);
    try {
      ClsfReader reader(path);
      ClsfRecord r;
      while (reader.next(r)) {
      }
    } catch (const InputError& e) {
      ++failures;
      const std::string msg = e.what();
      ASSERT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
      const long line = std::stol(msg.substr(path.size() + 1));
      EXPECT_GE(line, 1) << msg;
      EXPECT_LE(line, lines + 3) << msg;
    }
  }
  EXPECT_GT(failures, 50);  // the mutations do break records
}

// A user-defined event's record (a .cdl EVENT named in ClsfOptions::ude_events): name,value pairs, a
// value bare or "quoted" (commas, spaces, backslashes kept); other unknown records stay errors.
TEST(Clsf, UdeRecords) {
  const std::string path =
      write_temp("ude.cls",
                 "MILLCELL_PROGRAM/mc_workcell,\"C:\\cells\\new cell\\a, b.toml\",mc_program_name,P1\n"
                 "TOOL PATH/OP,TOOL,T\nMILLCELL_OPERATION/mc_cdis, 2.5 ,mc_text,\"say \"\"hi\"\"\"\n"
                 "GOTO/0,0,0\nEND-OF-PATH\n");
  ClsfOptions options;
  options.ude_events = {"MILLCELL_PROGRAM", "MILLCELL_OPERATION"};
  ClsfReader reader(path, options);
  ClsfRecord rec;
  ASSERT_TRUE(reader.next(rec));
  EXPECT_EQ(rec.kind, ClsfKind::kUde);
  EXPECT_EQ(rec.major, "MILLCELL_PROGRAM");
  ASSERT_EQ(rec.args.size(), 4u);
  EXPECT_EQ(rec.args[1].word, "C:\\cells\\new cell\\a, b.toml");
  EXPECT_EQ(rec.args[3].word, "P1");
  ASSERT_TRUE(reader.next(rec));
  ASSERT_TRUE(reader.next(rec));
  EXPECT_EQ(rec.kind, ClsfKind::kUde);
  ASSERT_EQ(rec.args.size(), 4u);
  EXPECT_EQ(rec.args[1].word, "2.5");
  EXPECT_EQ(rec.args[3].word, "say \"hi\"");
  // A reader of the geometry only takes every unknown record as a UDE; without it, or the event, it is an error.
  ClsfOptions any;
  any.any_ude = true;
  ClsfReader geometry(path, any);
  ASSERT_TRUE(geometry.next(rec));
  EXPECT_EQ(rec.kind, ClsfKind::kUde);
  try {
    ClsfReader plain(path);
    EXPECT_FALSE(plain.next(rec)) << "an unknown record was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MILLCELL_PROGRAM: unknown CLSF record"), std::string::npos) << e.what();
  }
  std::vector<ClsfArg> args;
  EXPECT_EQ(split_ude_parameters("a,1,b", args), "parameter b has no value (expected name,value pairs)");
  EXPECT_EQ(split_ude_parameters("a,\"open", args), "a \"quoted\" value is not closed, or text follows its quote");
  EXPECT_EQ(split_ude_parameters("1a,2", args), "'1a' is not a parameter name (expected name,value pairs)");
  EXPECT_EQ(split_ude_parameters("", args), "");
  EXPECT_TRUE(args.empty());
  // Without the event in the options the record is unknown.
  EXPECT_EQ(read_error("ude2.cls", "MILLCELL_PROGRAM/mc_x,1\nTOOL PATH/OP,TOOL,T\nGOTO/0,0,0\nEND-OF-PATH\n"),
            "FILE:1: MILLCELL_PROGRAM: unknown CLSF record (dialect nx)");
}

}  // namespace
}  // namespace millcell

namespace millcell {
namespace {

// Regression: values from the CLSF that would move the robot wrongly or make unbounded work are
// errors naming the line; a PPRINT ending in '$' is text, not a continuation that swallows the next GOTO.
TEST(Clsf, HostileValuesAreRangeChecked) {
  const std::string head = "TOOL PATH/OP,TOOL,T\n";
  EXPECT_EQ(read_error("h1", head + "FEDRAT/MMPM,0\n"),
            "FILE:2: FEDRAT: a feed rate of 0: the controller would run the feed motions at whatever $VEL.CP was set "
            "before");
  EXPECT_EQ(read_error("h2", head + "CIRCLE/0,0,0,0,0,1,50,1e-15,0.5,0,0\n"),
            "FILE:2: CIRCLE: tolerance 1e-15: outside 0.0001 .. 100 (0: none; KRL positions have 4 decimals)");
  EXPECT_EQ(
      read_error("h3", head + "CIRCLE/0,0,0,0,0,1,50,1e-12\n").rfind("FILE:2: CIRCLE: tolerance 1e-12: outside", 0),
      0U);
  EXPECT_EQ(read_error("h4", head + "CYCLE/DRILL,DEEP,RAPTO,3.0,FEDTO,-20.0,MMPM,250.0,STEP,1e-6\n"),
            "FILE:2: CYCLE: STEP 1e-06: must be 0 or positive and give at most 10000 pecks over the cycle's 23 mm");
  EXPECT_EQ(read_error("h5", head + "CYCLE/DRILL,RAPTO,3.0,FEDTO,-2.0,MMPM,0\n"),
            "FILE:2: CYCLE: MMPM 0: the feed rate must be positive");

  const std::string path = write_temp("h6", head + "PPRINT/COST 5 $\nGOTO/1,2,3\nPPRINT/ $\nGOTO/4,5,6\nEND-OF-PATH\n");
  ClsfReader reader(path);
  ClsfRecord rec;
  std::vector<std::pair<ClsfKind, long>> seen;
  while (reader.next(rec)) seen.emplace_back(rec.kind, rec.line);
  const std::vector<std::pair<ClsfKind, long>> expected{{ClsfKind::kToolPath, 1}, {ClsfKind::kPprint, 2},
                                                        {ClsfKind::kGoto, 3},     {ClsfKind::kPprint, 4},
                                                        {ClsfKind::kGoto, 5},     {ClsfKind::kEndOfPath, 6}};
  EXPECT_EQ(seen, expected);
  // A continued GOTO still continues.
  EXPECT_EQ(read_error("h7", head + "GOTO/1,$\n2,3\nEND-OF-PATH\n"), "no error");
}

}  // namespace
}  // namespace millcell
