// KRL text: fixed-point numbers, field ranges, LIN/PTP lines, module names (krl/krl_format).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/krl_fixtures.hpp"
#include "../support/reference.hpp"
#include "millcell/core/error.hpp"
#include "millcell/core/kinematics.hpp"
#include "millcell/core/rotation.hpp"
#include "millcell/io/atomic_file.hpp"
#include "millcell/io/workcell_file.hpp"
#include "millcell/krl/krl_format.hpp"
#include "millcell/krl/krl_pose.hpp"
#include "millcell/krl/krl_program.hpp"
#include "millcell/krl/krl_text.hpp"
#include "millcell/post/post.hpp"

namespace fs = std::filesystem;
using namespace millcell;
using namespace millcell::testing;

// Fixed-point formatting rounds to the given decimals, never prints "-0", and handles large values.
TEST(KrlFormat, FixedPoint) {
  EXPECT_EQ(fixed(12.5, 4), "12.5000");
  EXPECT_EQ(fixed(-0.00004, 4), "0.0000");
  EXPECT_EQ(fixed(-0.00005, 4), "-0.0001");
  EXPECT_EQ(fixed(-179.99996, 4), "-180.0000");
  EXPECT_EQ(fixed(1234567.891, 2), "1234567.89");
  EXPECT_EQ(fixed(3.0, 0), "3");
  EXPECT_EQ(fixed(0.123456789, 9), "0.123456789");
  EXPECT_EQ(fixed(1e20, 1), "100000000000000000000.0");
}

// format_fixed against its definition, on a million values: sign, then std::round(|value| 10^decimals)
// split at the point (snprintf of the integers); values at ties (x.5 units of the last decimal), near
// 2^53 and of every magnitude the KRL meets.
TEST(KrlFormat, FixedPointIsRoundedScaledValue) {
  auto reference = [](double v, int d) {
    const double scaled = std::round(std::fabs(v) * std::pow(10.0, d));
    if (scaled >= 9e15) return std::string("slow");
    const auto n = static_cast<unsigned long long>(scaled);
    const auto p = static_cast<unsigned long long>(std::llround(std::pow(10.0, d)));
    char text[64];
    const char* sign = n != 0 && v < 0.0 ? "-" : "";
    if (d == 0) {
      std::snprintf(text, sizeof text, "%s%llu", sign, n);
    } else {
      std::snprintf(text, sizeof text, "%s%llu.%0*llu", sign, n / p, d, n % p);
    }
    return std::string(text);
  };
  std::mt19937_64 rng(28);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 1000000; ++i) {
    const int d = static_cast<int>(rng() % 10);
    const double magnitude = std::pow(10.0, static_cast<int>(rng() % 13) - 3);
    double v = unit(rng) * magnitude;
    if (i % 4 == 0) v = (std::floor(v * std::pow(10.0, d)) + 0.5) / std::pow(10.0, d);  // a tie, or next to one
    const std::string want = reference(v, d);
    if (want == "slow") continue;
    ASSERT_EQ(fixed(v, d), want) << std::hexfloat << v << " " << d;
  }
  for (const double v : {9007199254740991.0, 4503599627370495.5, 8999999999999999.0, 0.5, -0.5, 2.5, 1e15 + 0.5}) {
    if (reference(v, 0) != "slow") {
      EXPECT_EQ(fixed(v, 0), reference(v, 0)) << v;
    }
  }
}

// Whatever the value, format_fixed writes at most kFixedChars bytes (it once returned what snprintf
// wanted, and callers copied stack bytes into the KRL); what does not fit comes out in exponent form.
TEST(KrlFormat, FixedPointNeverOverruns) {
  const double values[] = {1e60,
                           -1e60,
                           1e300,
                           -1.7976931348623157e308,
                           9.1e15,
                           1e22,
                           4.9e-324,
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()};
  for (const double v : values) {
    for (int decimals = 0; decimals <= 9; ++decimals) {
      char buffer[kFixedChars + 16];
      std::memset(buffer, '#', sizeof buffer);
      const char* end = format_fixed(buffer, v, decimals);
      ASSERT_LE(end - buffer, static_cast<std::ptrdiff_t>(kFixedChars)) << v << " " << decimals;
      for (std::size_t i = kFixedChars; i < sizeof buffer; ++i) ASSERT_EQ(buffer[i], '#') << v;
      const std::string text(static_cast<const char*>(buffer), end);
      EXPECT_EQ(text.find('\0'), std::string::npos);
      if (std::isfinite(v)) {
        EXPECT_DOUBLE_EQ(std::stod(text), v) << text;
      }
    }
  }
  EXPECT_EQ(fixed(1e60, 4), "1e+60");
  EXPECT_EQ(fixed(-std::numeric_limits<double>::infinity(), 4), "-inf");
}

// KRL fields outside what the controller accepts are errors naming the field and the value.
TEST(KrlFormat, FieldRanges) {
  const fs::path dir = scratch("ranges");
  KrlOptions o;
  o.name = "RANGES";
  o.directory = dir.string();
  o.cdis = 1e300;
  try {
    KrlProgram program(example_ptr(), o);
    FAIL() << "cdis 1e300 accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cdis ($APO.CDIS)=1e+300 mm: outside 0 .. 1000 mm");
  }
  o.cdis = 1.0;
  o.rapid_velocity = 5.0;
  EXPECT_THROW(KrlProgram(example_ptr(), o), InputError);
  o.rapid_velocity = 0.5;
  KrlProgram program(example_ptr(), o);
  program.velocity(2.0);
  try {
    program.velocity(1e60 / 60000.0);
    FAIL() << "$VEL.CP 1.7e55 accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "$VEL.CP=1.666667e+55 m/s: outside 1e-06 .. 3 m/s (feed 1e+60 mm/min; the controller's "
                 "$VEL_MA.CP)");
  }
  EXPECT_THROW(program.velocity(0.0), InputError);
  EXPECT_THROW(program.velocity(std::numeric_limits<double>::quiet_NaN()), InputError);
  E6Pos p;
  p.xyzabc = {1e6, 0.0, 0.0, 0.0, 0.0, 0.0};
  try {
    program.lin(p, E6Axis{});
    FAIL() << "X 1e6 accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "LIN X=1000000 mm: outside -100000 .. 100000 mm");
  }
  E6Axis a;
  a.e2 = std::numeric_limits<double>::infinity();
  EXPECT_THROW(program.ptp(a), InputError);
  program.discard();
  EXPECT_TRUE(listing(dir).empty());
}

// A LIN line carries the full aggregate X..C, E1, E2 in that order, with C_DIS; PTP the axis aggregate.
TEST(KrlFormat, LinAndPtpLines) {
  E6Pos p;
  p.xyzabc = {1.0, -2.5, 300.0, 90.0, -0.0, 179.99999};
  p.e1 = 750.25;
  p.e2 = -45.0;
  char buffer[kMotionChars];
  EXPECT_EQ(std::string(buffer, format_lin(buffer, p)),
            "LIN {X 1.0000,Y -2.5000,Z 300.0000,A 90.0000,B 0.0000,C 180.0000,E1 750.2500,E2 -45.0000} C_DIS");
  E6Axis a;
  a.a = {0.0, -90.0, 90.0, 0.0, -110.42, 90.0};
  a.e1 = 10.0;
  a.e2 = 720.0;
  EXPECT_EQ(std::string(buffer, format_ptp(buffer, a)),
            "PTP {A1 0.0000,A2 -90.0000,A3 90.0000,A4 0.0000,A5 -110.4200,A6 90.0000,E1 10.0000,E2 720.0000}");
}

// Module names: at most 24 characters, letters, digits and '_', no leading digit.
TEST(KrlFormat, ModuleNames) {
  EXPECT_NO_THROW(check_module_name("EPS_BLOCK"));
  EXPECT_NO_THROW(check_module_name("A23456789012345678901234"));
  try {
    check_module_name("A234567890123456789012345");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "name 'A234567890123456789012345': KRL module names have at most 24 characters (this has 25)");
  }
  EXPECT_THROW(check_module_name("1ABC"), InputError);
  EXPECT_THROW(check_module_name("AB-C"), InputError);
  EXPECT_THROW(check_module_name(""), InputError);
}
