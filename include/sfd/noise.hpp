#pragma once
/// \file noise.hpp
/// Seeded uniform noise that gives the same numbers on every platform.
/// std::mt19937_64's output is fixed by the C++ standard, but
/// std::uniform_real_distribution's mapping is not, so we map the bits here.

#include <cstdint>
#include <random>

namespace sfd {

/// Uniform draws on [low, high) from mt19937_64, 53 random bits per draw.
class UniformNoise {
 public:
  explicit UniformNoise(std::uint64_t seed) : engine_(seed) {}

  /// A double uniform on [0, 1): the top 53 bits of one engine output.
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// A double uniform on [low, high).
  double operator()(double low, double high) { return low + (high - low) * unit(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace sfd
