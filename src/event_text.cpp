#include "sfd_app/event_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace sfd::app {
namespace {

constexpr int significant = 12;
constexpr double tens[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                           1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};  // exact doubles

void append_printf(std::string& out, double v) {
  char b[32];
  const int n = std::snprintf(b, sizeof b, "%.12g", v);
  out.append(b, std::size_t(n));
}

}  // namespace

void append_integer(std::string& out, std::uint64_t n) {
  char b[24];
  const auto res = std::to_chars(b, b + sizeof b, n);
  out.append(b, res.ptr);
}

void append_12g(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  const double a = std::fabs(v);
  if (!(a >= 1e-11 && a < 1e12)) {
    append_printf(out, v);  // outside the range a time stamp or a statistic has
    return;
  }
  // The decimal exponent e with 10^e <= a < 10^(e+1). Then a·10^(11-e) is a
  // product of a double and an exact power of ten (11 - e <= 22), held
  // exactly as hi + lo; the first guess of e is corrected against it.
  int e = -11;
  while (e < 11 && a >= (e + 1 < 0 ? 1 / tens[-(e + 1)] : tens[e + 1])) ++e;
  double hi = 0, lo = 0;
  auto below = [&](double x) { return hi < x || (hi == x && lo < 0); };  // hi + lo < x, exactly
  for (int tries = 0; tries < 3; ++tries) {
    const double scale = tens[significant - 1 - e];
    hi = a * scale;
    lo = std::fma(a, scale, -hi);
    if (below(1e11) && e > -11) --e;
    else if (!below(1e12) && e < 11) ++e;
    else break;
  }
  if (below(1e11) || !below(1e12)) return append_printf(out, v);  // at the range's ends
  // The nearest integer to hi + lo, ties to even: hi - m is exact and at most
  // 1/2, and lo (below half a unit of hi) decides only when it is 1/2.
  double m = std::nearbyint(hi);
  const double d = hi - m;
  if (d == 0.5 && lo > 0) m += 1;
  if (d == -0.5 && lo < 0) m -= 1;
  if (m >= 1e12) {  // 999999999999.6 rounds up to the next power of ten
    m /= 10;
    if (++e >= significant) return append_printf(out, v);  // %g's exponent form above
  }
  auto digits = std::uint64_t(m);
  char digit[significant];
  for (int i = significant - 1; i >= 0; --i) digit[i] = char('0' + digits % 10), digits /= 10;
  int last = significant - 1;
  while (last > 0 && digit[last] == '0') --last;  // %g drops trailing zeros
  if (std::signbit(v)) out += '-';
  if (e < -4) {  // %g's exponent form below 1e-4
    out += digit[0];
    if (last > 0) out += '.', out.append(digit + 1, std::size_t(last));
    out += "e-";
    if (-e < 10) out += '0';
    append_integer(out, std::uint64_t(-e));
  } else if (e < 0) {
    out += "0.";
    out.append(std::size_t(-e - 1), '0');
    out.append(digit, std::size_t(last + 1));
  } else {
    out.append(digit, std::size_t(e + 1));
    if (last > e) out += '.', out.append(digit + e + 1, std::size_t(last - e));
  }
}

void append_shortest(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char b[32];
  const auto res = std::to_chars(b, b + sizeof b, v);
  out.append(b, res.ptr);
}

}  // namespace sfd::app
