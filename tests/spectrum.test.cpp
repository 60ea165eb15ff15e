#include "sfd/spectrum.hpp"

#include <complex>
#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"

TEST_CASE("spectrum: off-bin sinusoids are recovered to 0.1 %", "[spectrum]") {
  const double T = 0.01;
  const int N = 1800;  // bin 0.349 rad/s
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    sfd::UniformNoise u(seed);
    const double w1 = 4 + 4 * u.unit(), w2 = 15 + 10 * u.unit(), w3 = 40 + 20 * u.unit();
    std::vector<double> x(N);
    for (int k = 0; k < N; ++k)
      x[std::size_t(k)] = 1.0 * std::sin(w1 * T * k) + 0.6 * std::sin(w2 * T * k + 0.3) +
                          0.3 * std::sin(w3 * T * k + 1.1) + u(-0.01, 0.01);
    const auto peaks = sfd::dominant_frequencies(x, T, 3);
    REQUIRE(peaks.size() == 3);
    CAPTURE(peaks[0].omega, peaks[1].omega, peaks[2].omega, w1, w2, w3);
    CHECK(peaks[0].omega == Approx(w1).epsilon(1e-3));
    CHECK(peaks[1].omega == Approx(w2).epsilon(1e-3));
    CHECK(peaks[2].omega == Approx(w3).epsilon(1e-3));
    CHECK(peaks[0].amplitude == Approx(1.0).epsilon(0.02));
  }
}

TEST_CASE("spectrum: amplitude scale and the excluded band", "[spectrum]") {
  const double T = 0.01;
  const int N = 1000;  // bin 2π/(N T) = 0.628 rad/s; put the tones on bins 10 and 50
  std::vector<double> x(N);
  const double b = 2 * sfd::pi / (N * T);
  for (int k = 0; k < N; ++k) x[std::size_t(k)] = 2.0 * std::sin(10 * b * T * k) + 0.5 * std::cos(50 * b * T * k);
  const auto s = sfd::amplitude_spectrum(x, T);
  CHECK(s.amplitude[10] == Approx(2.0).epsilon(1e-12));
  CHECK(s.amplitude[50] == Approx(0.5).epsilon(1e-12));
  const auto p = sfd::dominant_frequencies(x, T, 1, sfd::FrequencyBand{0.0, 12 * b});
  REQUIRE(p.size() == 1);
  CHECK(p[0].omega == Approx(50 * b).epsilon(1e-6));
  CHECK_THROWS_WITH(sfd::amplitude_spectrum({1, 2, 3}, T), "signal: needs at least 8 samples, got 3");
  x[7] = std::nan("");
  CHECK_THROWS_WITH(sfd::amplitude_spectrum(x, T), "signal: sample 7 is not finite");
}

TEST_CASE("spectrum: several outputs: the norm of the amplitude vector, and a tone that one output alone carries",
          "[spectrum]") {
  const double T = 0.01;
  const int N = 1000;
  const double b = 2 * sfd::pi / (N * T);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CAPTURE(seed);
    sfd::UniformNoise u(seed);
    // A tone on bin 20 in both outputs (amplitudes a and c): the bin shows hypot(a, c).
    // An off-bin tone w2, smaller, in the second output only; a larger off-bin one w1 in the first.
    const double a = 0.5 + u.unit(), c = 0.5 + u.unit(), w1 = 60 * b + u.unit() * b, w2 = 120 * b + u.unit() * b;
    std::vector<std::vector<double>> r(2, std::vector<double>(N));
    for (int k = 0; k < N; ++k) {
      const double t = T * k;
      r[0][std::size_t(k)] = a * std::sin(20 * b * t) + 3.0 * std::sin(w1 * t + 0.2);
      r[1][std::size_t(k)] = c * std::cos(20 * b * t) + 0.2 * std::sin(w2 * t + 1.0);
    }
    const auto s = sfd::amplitude_spectrum(r, T);
    REQUIRE(s.amplitude.size() == std::size_t(N / 2 + 1));
    CHECK(s.amplitude[20] == Approx(std::hypot(a, c)).epsilon(1e-3));
    // Outside the band: the two off-bin tones are the only local maxima (a Hann window's
    // leakage falls off monotonically from bin to bin).
    const auto peaks = sfd::dominant_frequencies(r, T, 3, sfd::FrequencyBand{0.0, 25 * b});
    REQUIRE(peaks.size() == 2);
    CAPTURE(peaks[0].omega, peaks[1].omega, w1, w2);
    CHECK(peaks[0].omega == Approx(w1).epsilon(1e-3));
    CHECK(peaks[0].amplitude == Approx(3.0).epsilon(0.02));
    CHECK(peaks[1].omega == Approx(w2).epsilon(1e-3));  // seen by the second output only
    CHECK(peaks[1].amplitude == Approx(0.2).epsilon(0.05));
    // The first output alone does not show it.
    for (const auto& p : sfd::dominant_frequencies(r[0], T, 3, sfd::FrequencyBand{0.0, 25 * b}))
      CHECK(std::abs(p.omega - w2) > b);
  }
  CHECK_THROWS_WITH(sfd::amplitude_spectrum(std::vector<std::vector<double>>{}, 0.01),
                    "signal: needs at least one output");
  CHECK_THROWS_WITH(sfd::amplitude_spectrum(std::vector<std::vector<double>>{std::vector<double>(10, 1.0),
                                                                             std::vector<double>(9, 1.0)},
                                            0.01),
                    "signal: output 1 has 9 samples, output 0 has 10");
}

TEST_CASE("spectrum: the conventional observer's residual on the paper scenario peaks at 6 and 20 rad/s",
          "[spectrum][paper]") {
  namespace paper = sfd::paper;
  const auto plant = paper::plant();
  sfd::PlantSimulator<double, paper::Dims> sim(plant);
  sfd::ObserverFor<double, paper::Dims, 0> obs(sfd::nominal_model(plant), paper::conventional_gains());
  auto s = sim.make_step();
  sfd::UniformNoise noise(1);
  std::vector<double> r;
  for (int k = 0; k < paper::samples; ++k) {
    const sfd::Vector<double, 1> u(paper::input(k));
    const sfd::Vector<double, 3> d(paper::d1(k), paper::d2(k), noise(-0.01, 0.01));
    sim.step(u, d, sfd::Vector<double, 2>::Zero(), s);  // fault-free
    const double rk = obs.step(u, s.y)(0);
    if (k >= paper::transient) r.push_back(rk);
  }
  const auto peaks = sfd::dominant_frequencies(r, paper::sample_time, 2, sfd::FrequencyBand{0.0, 1.0});
  REQUIRE(peaks.size() == 2);
  const double lo = std::min(peaks[0].omega, peaks[1].omega), hi = std::max(peaks[0].omega, peaks[1].omega);
  CAPTURE(lo, hi);
  CHECK(lo == Approx(6.0).epsilon(5e-3));
  CHECK(hi == Approx(20.0).epsilon(5e-3));
}

TEST_CASE("spectrum: the DFT of any length equals the direct sum, and a prime length costs O(N log N)", "[spectrum]") {
  std::mt19937_64 rng(3);
  const sfd::test::Uniform u{-1, 1};
  for (std::size_t N : {8u, 97u, 101u, 210u, 211u, 1009u, 2 * 1009u, 4096u}) {
    std::vector<double> y(N);
    for (auto& v : y) v = u(rng);
    const auto X = sfd::dft(y);
    REQUIRE(X.size() == N);
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < N; ++k) {
      std::complex<double> direct = 0;
      for (std::size_t n = 0; n < N; ++n)  // the definition, with the angle reduced exactly
        direct += y[n] * std::polar(1.0, -2 * sfd::pi * double((n * k) % N) / double(N));
      worst = std::max(worst, std::abs(X[k] - direct));
      scale = std::max(scale, std::abs(direct));
    }
    INFO("N = " << N);
    CHECK(worst <= 1e-12 * scale * std::log2(double(N)));
  }
  CHECK(sfd::dft({}).empty());
  // 100 003 is prime: Bluestein keeps it to FFTs of 2^18 points (the plain
  // mixed-radix route took minutes). A sine on a bin is found on it.
  const std::size_t N = 100003;
  std::vector<double> x(N);
  const double T = 0.01, w = 2 * sfd::pi * 5000.0 / (double(N) * T);
  for (std::size_t n = 0; n < N; ++n) x[n] = std::sin(w * double(n) * T);
  const auto peaks = sfd::dominant_frequencies(x, T, 1);
  REQUIRE(peaks.size() == 1);
  CHECK(peaks[0].omega == Approx(w).epsilon(1e-6));
  CHECK(peaks[0].amplitude == Approx(1.0).epsilon(1e-3));
}
