// Numbers as text (core/format.hpp).
#include "millcell/core/format.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace millcell {

std::string format_number(double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%.7g", value);
  return std::string(buffer, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buffer) - 1)));
}

namespace {

// "00" .. "99": two digits at a time.
constexpr char kPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839404142434445464748495051525354"
    "555657585960616263646566676869707172737475767778798081828384858687888990919293949596979899";

// 10^(i + 1) for i = 0 .. 15 (a number's length by comparisons).
constexpr std::array<std::uint64_t, 16> kTens = [] {
  std::array<std::uint64_t, 16> t{};
  std::uint64_t p = 1;
  for (std::uint64_t& x : t) x = p *= 10;
  return t;
}();

// n / 10^D, '.', the D digits of n % 10^D (D a template argument: constant divisors, unrolled digits).
template <int D>
char* put_fixed(char* out, std::uint64_t n) {
  std::uint64_t scale = 1;
  for (int i = 0; i < D; ++i) scale *= 10;
  std::uint64_t int_part = n / scale;
  std::uint64_t frac_part = n % scale;
  // The integer part's digits, written from its last one back (no copy through a buffer); its length by
  // comparisons (n < 9e15, so at most 16 digits).
  int count = 1;
  while (count < 17 && int_part >= kTens[static_cast<std::size_t>(count - 1)]) ++count;
  char* d = out + count;
  out = d;
  while (int_part >= 100) {
    const char* pair = kPairs + 2 * (int_part % 100);
    int_part /= 100;
    *--d = pair[1];
    *--d = pair[0];
  }
  if (int_part >= 10) {
    *--d = kPairs[2 * int_part + 1];
    *--d = kPairs[2 * int_part];
  } else {
    *--d = static_cast<char>('0' + int_part);
  }
  if (D > 0) {
    *out++ = '.';
    int i = D;
    for (; i >= 2; i -= 2) {
      const char* pair = kPairs + 2 * (frac_part % 100);
      frac_part /= 100;
      out[i - 1] = pair[1];
      out[i - 2] = pair[0];
    }
    if (i == 1) out[0] = static_cast<char>('0' + frac_part);
    out += D;
  }
  return out;
}

}  // namespace

char* format_fixed(char* out, double value, int decimals) {
  static constexpr double kPow10[] = {1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  const double scaled = std::fabs(value) * kPow10[decimals];
  if (!std::isfinite(value) || !(scaled < 9e15)) {
    // Outside the integer fast path: fixed notation if it fits into kFixedChars, else the shortest
    // round-trip form ("1e+60", "inf"; at most 24 characters). Never more than kFixedChars bytes.
    const auto fixed = std::to_chars(out, out + kFixedChars, value, std::chars_format::fixed, decimals);
    if (fixed.ec == std::errc()) return fixed.ptr;
    return std::to_chars(out, out + kFixedChars, value).ptr;
  }
  // std::round(scaled) (halves away from zero) in integers: the fraction scaled - n is exact.
  auto n = static_cast<std::uint64_t>(scaled);
  if (scaled - static_cast<double>(n) >= 0.5) ++n;
  if (n != 0 && value < 0.0) *out++ = '-';
  switch (decimals) {
    case 0: return put_fixed<0>(out, n);
    case 1: return put_fixed<1>(out, n);
    case 2: return put_fixed<2>(out, n);
    case 3: return put_fixed<3>(out, n);
    case 4: return put_fixed<4>(out, n);
    case 5: return put_fixed<5>(out, n);
    case 6: return put_fixed<6>(out, n);
    case 7: return put_fixed<7>(out, n);
    case 8: return put_fixed<8>(out, n);
    default: return put_fixed<9>(out, n);
  }
}

std::string format_fixed(double value, int decimals) {
  char buffer[kFixedChars];
  return std::string(buffer, format_fixed(buffer, value, decimals));
}

}  // namespace millcell
