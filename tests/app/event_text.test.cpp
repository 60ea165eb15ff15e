#include "sfd_app/event_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

namespace {

std::string event_text_printf(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

std::string event_text_12g(double v) {
  std::string s;
  sfd::app::append_12g(s, v);
  return s;
}

}  // namespace

TEST_CASE("append_12g prints what printf's %.12g prints", "[event_text]") {
  auto check = [&](double v) {
    INFO(event_text_printf(v) << " vs " << event_text_12g(v));
    REQUIRE(event_text_12g(v) == event_text_printf(v));
  };
  SECTION("time stamps k·T") {
    for (double T : {1e-3, 5e-3, 1.0 / 3000, 2.5e-3, 1e-4, 0.02, 1.0 / 7})
      for (std::uint64_t k = 0; k < 20000000; k = k < 5000 ? k + 1 : std::uint64_t(double(k) * 1.013) + 1) check(double(k) * T);
  }
  SECTION("random magnitudes and signs, 1e-14 to 1e14") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ex(-14, 14);
    for (int i = 0; i < 400000; ++i) check((rng() & 1 ? -1 : 1) * std::pow(10.0, ex(rng)));
  }
  SECTION("powers of ten, their neighbours and exact ties") {
    for (int e = -13; e <= 13; ++e) {
      const double p = std::pow(10.0, e);
      for (double v = p, i = 0; i < 4; ++i) v = std::nextafter(v, 0.0), check(v);
      for (double v = p, i = 0; i < 4; ++i) check(v), v = std::nextafter(v, 1e300);
      check(9.999999999995 * p);  // rounds up to the next power, near its tie
    }
    for (double tie : {123456789012.5, 123456789013.5, 999999999999.5, 99999999999.5, 0.5, 2.5})
      check(tie), check(-tie), check(std::nextafter(tie, 0.0)), check(std::nextafter(tie, 1e300));
  }
  SECTION("zero, subnormal, extremes") {
    for (double v : {0.0, -0.0, 5e-324, 1e-300, 1e300, std::numeric_limits<double>::max()}) check(v);
  }
  CHECK(event_text_12g(std::nan("")) == "null");
  CHECK(event_text_12g(-std::numeric_limits<double>::infinity()) == "null");
}

TEST_CASE("append_shortest reads back to the same double", "[event_text]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ex(-30, 30);
  for (int i = 0; i < 100000; ++i) {
    const double v = std::pow(10.0, ex(rng)) * (rng() & 1 ? -1 : 1);
    std::string s;
    sfd::app::append_shortest(s, v);
    REQUIRE(std::strtod(s.c_str(), nullptr) == v);
  }
  std::string s;
  sfd::app::append_shortest(s, std::nan(""));
  CHECK(s == "null");
}

TEST_CASE("append_integer writes the decimal digits", "[event_text]") {
  for (std::uint64_t n : {std::uint64_t(0), std::uint64_t(7), std::uint64_t(1000), std::numeric_limits<std::uint64_t>::max()}) {
    std::string s = "x";
    sfd::app::append_integer(s, n);
    CHECK(s == "x" + std::to_string(n));
  }
}
