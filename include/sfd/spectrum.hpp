#pragma once
/// \file spectrum.hpp
/// Amplitude spectrum of a residual and its dominant peaks (docs/method.md §4.2): Hann
/// window, local maxima outside an excluded band, the h largest, each refined
/// between bins (log-parabolic interpolation, then the maximum of the windowed
/// DTFT, which removes the interpolation's bias). A residual of several outputs is
/// given as one signal per output; its amplitude at ω is the Euclidean norm of the
/// outputs' amplitudes, the length of the sinusoid's amplitude vector, as alarms
/// measure ‖r(k)‖.

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "band.hpp"
#include "error.hpp"
#include "types.hpp"

namespace sfd {

/// One-sided amplitude spectrum: a sinusoid of amplitude a on a bin shows as a.
struct Spectrum {
  std::vector<double> omega;      ///< bin frequencies k·2π/(N T) [rad/s], k = 0 … N/2
  std::vector<double> amplitude;  ///< 2 |X_k| / Σw (DC: |X_0| / Σw)
};

struct SpectralPeak {
  double omega;      ///< refined frequency [rad/s]
  double amplitude;  ///< amplitude at the refined frequency
};

namespace detail {
inline std::vector<double> hann_windowed(const std::vector<double>& x, double& window_sum) {
  const std::size_t N = x.size();
  double mean = 0;
  for (double v : x) mean += v;
  mean /= double(N);
  std::vector<double> y(N);
  window_sum = 0;
  for (std::size_t n = 0; n < N; ++n) {
    const double w = 0.5 - 0.5 * std::cos(2 * pi * double(n) / double(N));  // periodic Hann
    window_sum += w;
    y[n] = w * (x[n] - mean);  // the mean would leak into the low bins
  }
  return y;
}

/// Whether n has no prime factor above 7, the lengths Eigen's FFT does in O(n log n).
inline bool smooth_length(std::size_t n) {
  for (std::size_t p : {2, 3, 5, 7})
    while (n % p == 0) n /= p;
  return n == 1;
}

inline void check_signal(const std::vector<double>& x, double T) {
  if (x.size() < 8) raise("signal", "needs at least 8 samples, got ", x.size());
  check_sample_time(T);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) raise("signal", "sample ", i, " is not finite");
}
}  // namespace detail

/// The DFT X_k = Σ y_n e^{−2πi nk/N} of any length in O(N log N): directly for
/// smooth lengths, else by Bluestein's chirp: nk = (n² + k² − (k − n)²)/2 turns
/// the DFT into a convolution with the chirp w_n = e^{iπn²/N}, done by FFTs of a
/// power-of-two length ≥ 2N − 1. (A prime N would otherwise cost O(N²).) Empty for an empty y.
inline std::vector<std::complex<double>> dft(const std::vector<double>& y) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  const std::size_t N = y.size();
  if (N == 0) return X;
  if (detail::smooth_length(N)) {
    fft.fwd(X, y);
    return X;
  }
  std::size_t M = 1;
  while (M < 2 * N - 1) M *= 2;
  // n² mod 2N keeps the chirp's angle exact for any n (e^{iπn²/N} has period 2N in n²).
  std::vector<std::complex<double>> w(N);
  for (std::size_t n = 0; n < N; ++n) {
    const std::size_t n2 = std::size_t((unsigned long long)(n) * n % (2 * N));
    w[n] = std::polar(1.0, pi * double(n2) / double(N));
  }
  std::vector<std::complex<double>> a(M, 0.0), b(M, 0.0), A, B, c;
  for (std::size_t n = 0; n < N; ++n) a[n] = y[n] * std::conj(w[n]);
  b[0] = w[0];
  for (std::size_t n = 1; n < N; ++n) b[n] = b[M - n] = w[n];
  fft.fwd(A, a);
  fft.fwd(B, b);
  for (std::size_t k = 0; k < M; ++k) A[k] *= B[k];
  fft.inv(c, A);
  X.resize(N);
  for (std::size_t k = 0; k < N; ++k) X[k] = std::conj(w[k]) * c[k];
  return X;
}

namespace detail {
inline void check_channels(const std::vector<std::vector<double>>& channels, double T) {
  if (channels.empty()) raise("signal", "needs at least one output");
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].size() != channels[0].size())
      raise("signal", "output ", i, " has ", channels[i].size(), " samples, output 0 has ", channels[0].size());
    check_signal(channels[i], T);
  }
}
}  // namespace detail

/// Hann-windowed amplitude spectrum of a residual of one signal per output (mean
/// removed), the norm over outputs at each bin. Throws sfd::Error for no output,
/// outputs of different lengths, fewer than 8 samples, non-finite samples or T ≤ 0.
inline Spectrum amplitude_spectrum(const std::vector<std::vector<double>>& channels, double T) {
  detail::check_channels(channels, T);
  const std::size_t N = channels[0].size();
  Spectrum s;
  for (std::size_t k = 0; k <= N / 2; ++k) s.omega.push_back(2 * pi * double(k) / (double(N) * T));
  s.amplitude.assign(N / 2 + 1, 0.0);
  for (const auto& x : channels) {
    double wsum = 0;
    const std::vector<std::complex<double>> X = dft(detail::hann_windowed(x, wsum));
    for (std::size_t k = 0; k <= N / 2; ++k)  // hypot(0, a) is a: one output's spectrum is its own
      s.amplitude[k] = std::hypot(s.amplitude[k], (k == 0 ? 1.0 : 2.0) * std::abs(X[k]) / wsum);
  }
  return s;
}

/// The spectrum of one signal x.
inline Spectrum amplitude_spectrum(const std::vector<double>& x, double T) {
  return amplitude_spectrum(std::vector<std::vector<double>>{x}, T);
}

/// The h largest spectral peaks outside `exclude` (e.g. the fault band) of a
/// residual of one signal per output, largest first, each refined between bins.
/// Fewer than h if the residual has fewer peaks.
inline std::vector<SpectralPeak> dominant_frequencies(const std::vector<std::vector<double>>& channels, double T,
                                                      int h, std::optional<FrequencyBand> exclude = std::nullopt) {
  const Spectrum s = amplitude_spectrum(channels, T);
  if (h < 0) detail::raise("peaks", "must be >= 0, got ", h);
  std::vector<std::size_t> peaks;
  for (std::size_t k = 1; k + 1 < s.amplitude.size(); ++k) {
    if (!(s.amplitude[k] > s.amplitude[k - 1] && s.amplitude[k] >= s.amplitude[k + 1])) continue;
    if (exclude && exclude->contains(s.omega[k])) continue;
    peaks.push_back(k);
  }
  std::sort(peaks.begin(), peaks.end(), [&](std::size_t a, std::size_t b) { return s.amplitude[a] > s.amplitude[b]; });
  if (peaks.size() > std::size_t(h)) peaks.resize(std::size_t(h));

  double wsum = 0;
  std::vector<std::vector<double>> windowed;
  for (const auto& x : channels) windowed.push_back(detail::hann_windowed(x, wsum));
  const std::size_t N = channels[0].size();
  const double bin = 2 * pi / (double(N) * T);
  // The norm over outputs of the windowed DTFT at ω, scaled like the spectrum.
  auto amplitude_at = [&](double omega) {
    double norm = 0;
    for (const auto& y : windowed) {
      std::complex<double> acc = 0, rot = std::polar(1.0, -omega * T), ph = 1;
      for (std::size_t n = 0; n < N; ++n) {
        acc += y[n] * ph;
        ph *= rot;
        if ((n & 255) == 255) ph /= std::abs(ph);  // keep the phasor on the unit circle
      }
      norm = std::hypot(norm, 2 * std::abs(acc) / wsum);
    }
    return norm;
  };
  std::vector<SpectralPeak> out;
  for (std::size_t k : peaks) {
    const double a = std::log(s.amplitude[k - 1]), b = std::log(s.amplitude[k]), c = std::log(s.amplitude[k + 1]);
    const double den = a - 2 * b + c;
    const double delta = den < 0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
    double lo = (double(k) + delta - 0.5) * bin, hi = (double(k) + delta + 0.5) * bin;
    constexpr double g = 0.6180339887498949;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = amplitude_at(x1), f2 = amplitude_at(x2);
    while (hi - lo > 1e-9 * bin) {
      if (f1 >= f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = amplitude_at(x1);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = amplitude_at(x2);
      }
    }
    const double w = 0.5 * (lo + hi);
    out.push_back({w, amplitude_at(w)});
  }
  return out;
}

/// The peaks of one signal x.
inline std::vector<SpectralPeak> dominant_frequencies(const std::vector<double>& x, double T, int h,
                                                      std::optional<FrequencyBand> exclude = std::nullopt) {
  return dominant_frequencies(std::vector<std::vector<double>>{x}, T, h, exclude);
}

}  // namespace sfd
