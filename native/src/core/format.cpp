// Numbers as text (core/format.hpp).
#include "millcell/core/format.hpp"

#include <algorithm>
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

char* format_fixed(char* out, double value, int decimals) {
  static constexpr double kPow10[] = {1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  static constexpr std::uint64_t kIntPow10[] = {1u,      10u,      100u,      1000u,      10000u,
                                                100000u, 1000000u, 10000000u, 100000000u, 1000000000u};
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
  std::uint64_t int_part = n / kIntPow10[decimals];
  std::uint64_t frac_part = n % kIntPow10[decimals];
  char digits[24];
  int count = 0;
  do {
    digits[count++] = static_cast<char>('0' + int_part % 10);
    int_part /= 10;
  } while (int_part != 0);
  while (count > 0) *out++ = digits[--count];
  if (decimals > 0) {
    *out++ = '.';
    for (int i = decimals - 1; i >= 0; --i) {
      out[i] = static_cast<char>('0' + frac_part % 10);
      frac_part /= 10;
    }
    out += decimals;
  }
  return out;
}

std::string format_fixed(double value, int decimals) {
  char buffer[kFixedChars];
  return std::string(buffer, format_fixed(buffer, value, decimals));
}

}  // namespace millcell
