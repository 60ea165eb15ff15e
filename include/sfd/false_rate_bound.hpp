#pragma once
/// \file false_rate_bound.hpp
/// A threshold whose false-alarm rate is below a target with a stated
/// confidence, from one fault-free record of a correlated statistic
/// (docs/method.md §5.3).
///
/// The samples of a residual are not independent: an exceedance of r_t comes
/// in a cluster as long as the residual's memory. The count of exceedances
/// then varies τ times as much as a binomial count of the same size, τ the
/// integrated correlation time of the exceedance indicator. So the record
/// counts as N/τ independent samples with count/τ exceedances, and the
/// one-sided Clopper–Pearson bound on those says how large the true rate can be.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "error.hpp"

namespace sfd {

namespace detail {
// The continued fraction of the incomplete beta function (modified Lentz's method).
inline double beta_fraction(double a, double b, double x) {
  const double tiny = 1e-300;
  auto guard = [&](double v) { return std::abs(v) < tiny ? tiny : v; };
  double c = 1, d = 1 / guard(1 - (a + b) * x / (a + 1)), h = d;
  for (int m = 1; m <= 100000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1 + m2) * (a + m2));
    d = 1 / guard(1 + aa * d);
    c = guard(1 + aa / c);
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1 + m2));
    d = 1 / guard(1 + aa * d);
    c = guard(1 + aa / c);
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1) < 1e-15) break;
  }
  return h;
}
}  // namespace detail

/// The regularized incomplete beta function I_x(a, b), a, b > 0 (real).
inline double incomplete_beta(double a, double b, double x) {
  if (!(a > 0 && b > 0)) detail::raise("incomplete_beta", "needs a, b > 0, got ", a, ", ", b);
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(a * std::log(x) + b * std::log1p(-x) - std::lgamma(a) - std::lgamma(b) + std::lgamma(a + b));
  if (x < (a + 1) / (a + b + 2)) return front * detail::beta_fraction(a, b, x) / a;
  return 1 - front * detail::beta_fraction(b, a, 1 - x) / b;
}

/// Whether `count` exceedances in `trials` show a rate ≤ `rate` at one-sided
/// confidence `confidence`: the Clopper–Pearson upper bound is ≤ rate, i.e.
/// P(X ≤ count | trials, rate) ≤ 1 − confidence. Real arguments (effective counts).
inline bool rate_bound_holds(double count, double trials, double rate, double confidence) {
  if (count >= trials) return rate >= 1;
  return incomplete_beta(count + 1, trials - count, rate) >= confidence;
}

/// The Clopper–Pearson interval of a rate from `count` in `trials` (real): the
/// lower and upper one-sided bounds, each at confidence `confidence`.
struct RateInterval {
  double low = 0, high = 1;
};

inline RateInterval rate_interval(double count, double trials, double confidence) {
  auto solve = [](auto f) {  // f increasing in p on [0, 1]: the p with f(p) = 0
    double lo = 0, hi = 1;
    for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  RateInterval r;
  if (count < trials) r.high = solve([&](double p) { return incomplete_beta(count + 1, trials - count, p) - confidence; });
  if (count > 0) r.low = solve([&](double p) { return incomplete_beta(count, trials - count + 1, p) - (1 - confidence); });
  return r;
}

/// τ of the exceedance indicator I(k) = [k is one of `at`] of a record of `N`
/// samples (`at` sorted, distinct): τ = 1 + 2 Σ_{t=1}^{M} ρ(t) with Sokal's window
/// (the first M ≥ 5 τ(M)), at least 1, from the exceedances alone: with X of them and p = X/N,
///   Σ_k (I(k) − p)(I(k+t) − p) = pairs(t) − p (X_{<N−t} + X_{≥t}) + (N − t) p²,
/// pairs(t) counting exceedances t apart; at lag 0 it is X (1 − p). The pairs
/// are counted up to the window only, so the cost is that of the clusters.
inline double indicator_correlation_time(const std::vector<std::size_t>& at, std::size_t N) {
  const std::size_t X = at.size();
  if (X == 0 || X == N || N < 2) return 1;
  const double p = double(X) / double(N), c0 = double(X) * (1 - p);
  std::vector<double> pairs;
  double tau = 1;
  std::size_t counted = 0;  // pairs are counted for lags 1 … counted
  for (std::size_t t = 1; t < N; ++t) {
    if (t > counted) {  // count the pairs of the next block of lags
      const std::size_t upto = std::min(N - 1, std::max<std::size_t>(2 * counted, 64));
      pairs.assign(upto + 1, 0.0);
      for (std::size_t i = 0; i < X; ++i)
        for (std::size_t j = i + 1; j < X && at[j] - at[i] <= upto; ++j) pairs[at[j] - at[i]] += 1;
      counted = upto;
    }
    const auto below = std::size_t(std::lower_bound(at.begin(), at.end(), N - t) - at.begin());  // X_{<N−t}
    const auto from = X - std::size_t(std::lower_bound(at.begin(), at.end(), t) - at.begin());   // X_{≥t}
    const double c = pairs[t] - p * double(below + from) + double(N - t) * p * p;
    tau += 2 * c / c0;
    if (double(t) >= 5 * tau) break;
  }
  return std::max(1.0, tau);
}

/// The exceedances of `threshold` in a record: count, correlation time, rate
/// and its interval.
struct ExceedanceCount {
  std::size_t samples = 0, count = 0;
  double correlation_time = 1;
  double rate() const { return samples ? double(count) / double(samples) : 0; }
  double effective_samples() const { return double(samples) / correlation_time; }
  RateInterval interval(double confidence) const {
    return rate_interval(double(count) / correlation_time, effective_samples(), confidence);
  }
};

inline ExceedanceCount exceedances(const std::vector<double>& statistic, double threshold) {
  ExceedanceCount e;
  e.samples = statistic.size();
  std::vector<std::size_t> at;
  for (std::size_t k = 0; k < statistic.size(); ++k)
    if (statistic[k] > threshold) at.push_back(k);
  e.count = at.size();
  e.correlation_time = indicator_correlation_time(at, e.samples);
  return e;
}

/// The result of calibrate_threshold.
struct ConfidentThreshold {
  double threshold = 0;
  ExceedanceCount calibration;  ///< the record's exceedances of it
  double rate_bound = 1;        ///< the upper bound on the true rate, at the confidence asked
};

/// The lowest r_t (a sample of the record) whose false-alarm rate is ≤ `rate`
/// with confidence `confidence` by the bound above; τ is that of r_t's own
/// exceedances (the search repeats until it no longer changes). Throws
/// sfd::Error for non-finite samples, a rate outside (0, 1), a confidence
/// outside (0, 1), or a record too short to show the rate at that confidence
/// (even no exceedance is not enough evidence: the message says how many
/// independent samples it would take).
inline ConfidentThreshold calibrate_threshold(const std::vector<double>& statistic, double rate, double confidence) {
  if (!(rate > 0 && rate < 1)) detail::raise("false_rate", "must lie in (0, 1), got ", rate);
  if (!(confidence > 0 && confidence < 1)) detail::raise("confidence", "must lie in (0, 1), got ", confidence);
  if (statistic.empty()) detail::raise("threshold", "needs fault-free samples");
  for (double v : statistic)
    if (!std::isfinite(v)) detail::raise("threshold", "a fault-free residual sample is not finite");
  const std::size_t N = statistic.size();
  const std::size_t most = std::min(N - 1, std::size_t(std::floor(rate * double(N))));
  // Only the `most + 1` largest samples can be r_t: those, in descending order.
  std::vector<double> sorted = statistic;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(most), sorted.end(), std::greater<double>());
  sorted.resize(most + 1);
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  double tau = exceedances(statistic, sorted[most]).correlation_time;
  std::size_t chosen = most + 1;  // none yet
  for (int pass = 0; pass < 6; ++pass) {
    const double n_eff = double(N) / tau;
    if (!rate_bound_holds(0, n_eff, rate, confidence)) {
      const double needed = std::log(1 - confidence) / std::log1p(-rate);
      detail::raise("threshold", "the fault-free record has ", N, " samples, about ", n_eff,
                    " independent ones (correlation time ", tau, " samples): too few to show a false rate <= ", rate,
                    " at confidence ", confidence, "; that takes at least ", std::ceil(needed),
                    " independent samples (a longer record, or a lower confidence)");
    }
    std::size_t lo = 0, hi = most;  // the largest m in [lo, hi] whose bound holds
    while (lo < hi) {
      const std::size_t mid = (lo + hi + 1) / 2;
      if (rate_bound_holds(double(mid) / tau, n_eff, rate, confidence)) lo = mid;
      else hi = mid - 1;
    }
    if (lo == chosen) break;
    chosen = std::min(chosen, lo);  // an oscillation settles on the lower, more cautious count
    tau = exceedances(statistic, sorted[chosen]).correlation_time;
  }
  // The bound is stated with the chosen r_t's own τ: step down until it holds.
  ConfidentThreshold out;
  for (int step = 0;; ++step) {
    out.threshold = sorted[chosen];
    out.calibration = exceedances(statistic, out.threshold);
    out.rate_bound = out.calibration.interval(confidence).high;
    if (out.rate_bound <= rate) return out;
    if (chosen == 0 || step == 200)
      detail::raise("threshold", "no sample of the record gives a false rate <= ", rate, " at confidence ", confidence,
                    " (correlation time ", out.calibration.correlation_time, " samples): a longer record");
    chosen -= std::max<std::size_t>(1, chosen / 100);
  }
}

}  // namespace sfd
