#pragma once
/// \file zero_assignment.hpp
/// K1 from the dominant disturbance frequencies (docs/method.md §4.2): a rotation block
/// per frequency puts zeros of Gd at e^{±jωT}.

#include <cmath>
#include <vector>

#include "band.hpp"
#include "detail/checks.hpp"
#include "types.hpp"

namespace sfd {

namespace detail {
/// ω = π/T given in decimal is never exact: accept it to 1e-12 relative.
inline bool is_nyquist(double w, double nyquist) { return std::abs(w - nyquist) <= 1e-12 * nyquist; }
}  // namespace detail

/// Dimension m of K1 for these frequencies, each assigned `copies` times: per
/// copy 1 for ω = 0 or ω = π/T, else 2.
inline Eigen::Index zero_assignment_order(const std::vector<double>& omegas, double T, int copies = 1) {
  const double nyquist = pi / T;
  Eigen::Index m = 0;
  for (double w : omegas) m += (w == 0.0 || detail::is_nyquist(w, nyquist)) ? 1 : 2;
  return m * copies;
}

/// One block of K1: zeros of Gd at ρ·e^{±jωT} (a scaled rotation, two
/// states), or one real zero (one state): ρ for ω = 0, −ρ for ω = π/T.
struct ZeroBlock {
  double omega = 0;   ///< [rad/s]
  double radius = 1;  ///< ρ; 1 puts the zeros on the unit circle
  bool real = false;
};

/// K1 = blockdiag(ρ1 R(ω1 T), …) of the blocks, R(θ) = [cos θ −sin θ; sin θ cos θ].
template <typename Scalar = double>
Matrix<Scalar, Dynamic, Dynamic> zero_blocks_K1(const std::vector<ZeroBlock>& blocks, double T) {
  Eigen::Index m = 0;
  for (const auto& b : blocks) m += b.real ? 1 : 2;
  Matrix<Scalar, Dynamic, Dynamic> K1 = Matrix<Scalar, Dynamic, Dynamic>::Zero(m, m);
  Eigen::Index at = 0;
  for (const auto& b : blocks) {
    if (b.real) {
      K1(at, at) = Scalar(b.omega == 0.0 ? b.radius : -b.radius);
      at += 1;
    } else {
      const Scalar c = Scalar(b.radius * std::cos(b.omega * T)), s = Scalar(b.radius * std::sin(b.omega * T));
      K1.template block<2, 2>(at, at) << c, -s, s, c;
      at += 2;
    }
  }
  return K1;
}

/// The blocks with zeros on the unit circle at these frequencies [rad/s], T > 0,
/// each frequency's block `copies` times in a row. With p outputs, p copies
/// null the frequency in every output (docs/method.md §4.2); one copy nulls it
/// in one combination of them. Throws sfd::Error for a non-finite or
/// out-of-range frequency (outside [0, π/T]), a frequency given twice (a block
/// beyond the outputs' count is a mode no gain can move: ρ(Ã) = 1), copies < 1,
/// or a bad T.
inline std::vector<ZeroBlock> zero_blocks(const std::vector<double>& omegas, double T, int copies = 1) {
  check_sample_time(T);
  if (copies < 1) detail::raise("copies", "must be >= 1, got ", copies);
  const double nyquist = pi / T;
  for (std::size_t i = 0; i < omegas.size(); ++i) {
    const double w = omegas[i];
    if (!std::isfinite(w) || w < 0 || (w > nyquist && !detail::is_nyquist(w, nyquist)))
      detail::raise("K1_frequencies[" + std::to_string(i) + "]", "must lie in [0, pi/T] = [0, ", nyquist,
                    "] rad/s, got ", w);
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(w - omegas[j]) <= 1e-9 * nyquist)
        detail::raise("K1_frequencies[" + std::to_string(i) + "]", "repeats K1_frequencies[", j, "] (", omegas[j],
                      " rad/s): a frequency assigned twice leaves a mode on the unit circle that no gain moves");
  }
  std::vector<ZeroBlock> blocks;
  for (double w : omegas)
    for (int c = 0; c < copies; ++c) blocks.push_back({w, 1.0, w == 0.0 || detail::is_nyquist(w, nyquist)});
  return blocks;
}

/// K1 = blockdiag(R(ω1 T), …): [1] for ω = 0, [−1] for ω = π/T, each block
/// `copies` times; as zero_blocks it throws for bad frequencies.
template <typename Scalar = double>
Matrix<Scalar, Dynamic, Dynamic> zero_assignment_K1(const std::vector<double>& omegas, double T, int copies = 1) {
  return zero_blocks_K1<Scalar>(zero_blocks(omegas, T, copies), T);
}

}  // namespace sfd
