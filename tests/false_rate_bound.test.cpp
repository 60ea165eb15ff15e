#include "sfd/false_rate_bound.hpp"

#include <cmath>
#include <complex>
#include <random>

#include <unsupported/Eigen/FFT>

#include <catch2/catch.hpp>

namespace {

// The slow obvious truth for the indicator's τ: the autocorrelation of the whole
// series by FFT, summed with the same window.
// The integrated correlation time τ = 1 + 2 Σ_{t=1}^{M} ρ(t) of a series
// (autocorrelations by FFT), with Sokal's window: the first M ≥ 5 τ(M).
// At least 1 (a constant series, or negative correlations, count as independent).
double correlation_time(const std::vector<double>& s) {
  const std::size_t N = s.size();
  if (N < 2) return 1;
  double mean = 0;
  for (double v : s) mean += v;
  mean /= double(N);
  std::size_t L = 1;
  while (L < 2 * N) L *= 2;  // zero padding: no wrap-around
  std::vector<std::complex<double>> c(L, 0.0), X, acov;
  for (std::size_t k = 0; k < N; ++k) c[k] = s[k] - mean;
  Eigen::FFT<double> fft;
  fft.fwd(X, c);
  for (auto& x : X) x = std::norm(x);
  fft.inv(acov, X);
  const double c0 = acov[0].real();
  if (!(c0 > 0)) return 1;
  double tau = 1;
  for (std::size_t t = 1; t < N; ++t) {
    tau += 2 * acov[t].real() / c0;
    if (double(t) >= 5 * tau) break;
  }
  return std::max(1.0, tau);
}


// P(X >= k) for X ~ Binomial(n, p), summed term by term: the slow obvious truth.
double binomial_tail(int n, int k, double p) {
  double sum = 0;
  for (int j = k; j <= n; ++j)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) + j * std::log(p) +
                    (n - j) * std::log1p(-p));
  return sum;
}

// A stationary Gaussian AR(1) record x(k+1) = rho x(k) + e(k), |x| as the statistic, with
// the exact exceedance probability of a level: P(|x| > t) = erfc(t / (s sqrt 2)), s² = 1/(1 − rho²).
struct Ar1 {
  double rho;
  std::vector<double> record(std::mt19937_64& rng, std::size_t n) const {
    std::normal_distribution<double> e(0, 1);
    std::vector<double> out(n);
    double x = e(rng) / std::sqrt(1 - rho * rho);
    for (auto& v : out) {
      v = std::abs(x);
      x = rho * x + e(rng);
    }
    return out;
  }
  double exceedance(double t) const { return std::erfc(t * std::sqrt(1 - rho * rho) / std::sqrt(2.0)); }
};

// The number of failures out of `trials`, each of probability p, that a 99 % one-sided test allows.
int allowed_failures(int trials, double p) {
  int k = 0;
  while (binomial_tail(trials, k + 1, p) > 0.01) ++k;
  return k;
}

}  // namespace

TEST_CASE("incomplete beta: closed forms, symmetry and binomial sums", "[false_rate_bound]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.001, 0.999), par(0.2, 40);
  for (int i = 0; i < 200; ++i) {
    const double x = unit(rng), a = par(rng), b = par(rng);
    CHECK(sfd::incomplete_beta(1, b, x) == Approx(1 - std::pow(1 - x, b)).epsilon(1e-12));
    CHECK(sfd::incomplete_beta(a, 1, x) == Approx(std::pow(x, a)).epsilon(1e-12));
    CHECK(sfd::incomplete_beta(a, b, x) + sfd::incomplete_beta(b, a, 1 - x) == Approx(1).epsilon(1e-12));
  }
  for (int i = 0; i < 200; ++i) {  // I_p(k, n − k + 1) = P(Binomial(n, p) ≥ k)
    const int n = 1 + int(rng() % 60), k = 1 + int(rng() % std::uint64_t(n));
    const double p = unit(rng);
    CHECK(sfd::incomplete_beta(k, n - k + 1, p) == Approx(binomial_tail(n, k, p)).margin(1e-12));
  }
  CHECK_THROWS_AS(sfd::incomplete_beta(0, 1, 0.5), sfd::Error);
}

TEST_CASE("Clopper-Pearson bounds solve their defining equations", "[false_rate_bound]") {
  for (int n : {10, 57, 400}) {
    for (int x : {0, 1, 3, n / 2, n - 1}) {
      const auto ci = sfd::rate_interval(x, n, 0.95);
      // upper: P(X <= x | high) = 0.05; lower: P(X >= x | low) = 0.05
      CHECK(1 - binomial_tail(n, x + 1, ci.high) == Approx(0.05).margin(1e-9));
      if (x > 0) CHECK(binomial_tail(n, x, ci.low) == Approx(0.05).margin(1e-9));
      else CHECK(ci.low == 0);
      CHECK(sfd::rate_bound_holds(x, n, ci.high + 1e-9, 0.95));
      CHECK_FALSE(sfd::rate_bound_holds(x, n, ci.high - 1e-6, 0.95));
    }
    CHECK(sfd::rate_interval(0, n, 0.95).high == Approx(1 - std::pow(0.05, 1.0 / n)).epsilon(1e-9));
  }
}

TEST_CASE("correlation time of AR(1) records is (1 + rho) / (1 - rho)", "[false_rate_bound]") {
  std::mt19937_64 rng(11);
  for (double rho : {0.0, 0.5, 0.9}) {
    std::normal_distribution<double> e(0, 1);
    std::vector<double> x(200000);
    double v = 0;
    for (auto& s : x) s = v = rho * v + e(rng);
    const double tau = correlation_time(x), exact = (1 + rho) / (1 - rho);
    INFO("rho = " << rho << ", tau = " << tau);
    CHECK(std::abs(tau - exact) <= 0.1 * exact + 0.05);
  }
  CHECK(correlation_time(std::vector<double>(100, 3.0)) == 1);
}

TEST_CASE("calibrated thresholds keep the true false rate below the target at the stated confidence",
          "[false_rate_bound]") {
  // 100 seeded records of a correlated residual: the true rate of each r_t is known
  // exactly. At confidence 0.9, at most 10 % of them may exceed the target (99 %
  // binomial allowance). The i.i.d. bound on the same records (tau = 1) must fail
  // this, so the test can tell a bound that ignores correlation.
  const Ar1 process{0.95};
  const double rate = 0.02, confidence = 0.9;
  const int logs = 100, allowed = allowed_failures(logs, 1 - confidence);
  int over = 0, naive_over = 0, held_back_contradicts = 0;
  std::mt19937_64 rng(2024);
  for (int s = 0; s < logs; ++s) {
    const auto x = process.record(rng, 20000);
    const auto t = sfd::calibrate_threshold(x, rate, confidence);
    CHECK(t.rate_bound <= rate);
    CHECK(t.calibration.correlation_time > 3);  // the exceedances cluster
    over += process.exceedance(t.threshold) > rate;
    // The same rule with every sample taken as independent.
    auto sorted = x;
    std::sort(sorted.begin(), sorted.end(), std::greater<double>());
    std::size_t m = 0;
    while (sfd::rate_bound_holds(double(m + 1), double(x.size()), rate, confidence)) ++m;
    naive_over += process.exceedance(sorted[m]) > rate;
    // A held-back record of the same process: its interval's lower bound above the
    // target says "contradicted"; with a true rate below the target that is rare.
    const auto held = sfd::exceedances(process.record(rng, 20000), t.threshold);
    held_back_contradicts += held.interval(confidence).low > rate;
  }
  INFO("over " << over << ", naive " << naive_over << ", allowed " << allowed);
  CHECK(over <= allowed);
  CHECK(naive_over > allowed);
  CHECK(held_back_contradicts <= allowed);
}

TEST_CASE("too short a record is refused with the samples it would take", "[false_rate_bound]") {
  std::mt19937_64 rng(3);
  const auto x = Ar1{0.9}.record(rng, 500);
  CHECK_THROWS_WITH(sfd::calibrate_threshold(x, 0.001, 0.95), Catch::Contains("too few to show a false rate <= 0.001") &&
                                                                  Catch::Contains("independent samples"));
  CHECK_THROWS_AS(sfd::calibrate_threshold(x, 0, 0.95), sfd::Error);
  CHECK_THROWS_AS(sfd::calibrate_threshold(x, 0.01, 1), sfd::Error);
  auto bad = x;
  bad[7] = std::nan("");
  CHECK_THROWS_WITH(sfd::calibrate_threshold(bad, 0.01, 0.9), Catch::Contains("not finite"));
}

TEST_CASE("the exceedances' correlation time from their positions equals the FFT's of the indicator",
          "[false_rate_bound]") {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 30; ++trial) {
    const double rho = 0.1 * double(trial % 10);
    const auto x = Ar1{rho}.record(rng, 2000 + 997 * std::size_t(trial));
    const double level = 1.0 + 0.1 * double(trial % 7);
    std::vector<double> indicator;
    std::vector<std::size_t> at;
    for (std::size_t k = 0; k < x.size(); ++k) {
      indicator.push_back(x[k] > level ? 1.0 : 0.0);
      if (x[k] > level) at.push_back(k);
    }
    INFO("trial " << trial);
    CHECK(sfd::indicator_correlation_time(at, x.size()) == Approx(correlation_time(indicator)).epsilon(1e-9));
    CHECK(sfd::exceedances(x, level).correlation_time == sfd::indicator_correlation_time(at, x.size()));
  }
  CHECK(sfd::indicator_correlation_time({}, 10) == 1);
  CHECK(sfd::indicator_correlation_time({0, 1, 2}, 3) == 1);
}
