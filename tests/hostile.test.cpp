// Numerically hostile systems (issue 7): each case has one defined outcome,
// checked against an independent truth (closed forms, exact similarity
// identities, the well-scaled twin of a badly scaled system).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>

#include "sfd/balance.hpp"
#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "hamiltonian_hinf.hpp"
#include "sfd/indices.hpp"
#include "sfd/observer_synthesis.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"
#include "test_support.hpp"

using sfd::FrequencyBand;
using sfd::MatrixXd;
using sfd::StateSpace;
using sfd::VectorXd;
using Complex = std::complex<double>;

namespace {

const double T = 0.01;

/// r·R(θ) with input and output on the first state: G(z) = (z − r cos θ) / ((z − r e^{jθ})(z − r e^{−jθ})).
StateSpace<double> damped_rotation(double r, double theta) {
  MatrixXd A(2, 2);
  A << r * std::cos(theta), -r * std::sin(theta), r * std::sin(theta), r * std::cos(theta);
  return {A, (MatrixXd(2, 1) << 1, 0).finished(), (MatrixXd(1, 2) << 1, 0).finished(), MatrixXd::Zero(1, 1), T};
}

double damped_rotation_gain(double r, double theta, double omega) {
  const Complex z = std::polar(1.0, omega * T);
  return std::abs((z - r * std::cos(theta)) / ((z - std::polar(r, theta)) * (z - std::polar(r, -theta))));
}

sfd::design::DesignOptions paper_options() {
  sfd::design::DesignOptions o;
  o.frequencies = {20.0, 6.0};
  o.fault_band = {0.0, 1.0};
  o.starts = 1;
  return o;
}

/// The paper's plant with Bf, Df chosen so that Gyf(e^{jω0 T}) = 0: Bf ⊥ Im h,
/// Df = −Re h·Bf with h = C (z0 I − Al)⁻¹, so Df + h Bf = 0 exactly (to rounding).
sfd::SandwichPlant<double, sfd::DynamicDims> plant_with_fault_zero(double omega0) {
  auto P = sfd::paper::plant<double, sfd::DynamicDims>();
  const auto model = sfd::nominal_model(P);
  const Complex z0 = std::polar(1.0, omega0 * T);
  const Eigen::MatrixXcd M = z0 * Eigen::MatrixXcd::Identity(4, 4) - model.Al.cast<Complex>();
  const Eigen::RowVectorXcd h = model.C.cast<Complex>() * M.inverse();
  const VectorXd im = h.imag().transpose();
  VectorXd bf = VectorXd::Ones(4);
  bf -= im * (im.dot(bf) / im.squaredNorm());
  P.Bf = bf;
  P.Df = MatrixXd::Constant(1, 1, -h.real().dot(bf.transpose()));
  return P;
}

}  // namespace

TEST_CASE("hostile: rho within 1e-9 of 1 gives the closed-form peak, nearer than 1e-10 counts as on the circle",
          "[hostile]") {
  const double theta = 0.7;
  for (double gap : {1e-6, 1e-9}) {
    CAPTURE(gap);
    const double r = 1 - gap;
    const auto s = damped_rotation(r, theta);
    const sfd::Poles poles(s.A);
    CHECK(std::abs(poles.spectral_radius - r) <= 1e-15);
    CHECK(sfd::strictly_stable(poles.spectral_radius));
    const auto h = sfd::hinf_f(s, FrequencyBand::full(T), poles);
    CHECK(h.status == sfd::ExtremumStatus::Converged);
    // The value belongs to its ω (closed form), and no ω within ten resonance
    // half-widths of θ/T does better.
    CHECK(h.value == Approx(damped_rotation_gain(r, theta, h.omega)).epsilon(1e-9));
    double best = 0;
    for (int i = -1000; i <= 1000; ++i)
      best = std::max(best, damped_rotation_gain(r, theta, (theta + gap * i / 100.0) / T));
    CHECK(h.value >= best * (1 - 1e-9));
    CHECK(h.value == Approx(1 / (2 * gap)).epsilon(1e-4));  // |G| ≈ 1/(2(1 − r)) at the resonance
    // The level-set algorithm, independent of the sweep, agrees.
    const auto ls = sfd::test::hinf_norm_hamiltonian(s, 1e-10);
    CHECK(ls.value == Approx(h.value).epsilon(1e-8));
  }
  for (double gap : {1e-11, 0.0, -1e-9}) {
    CAPTURE(gap);
    const auto s = damped_rotation(1 - gap, theta);
    const auto h = sfd::hinf_f(s, FrequencyBand::full(T));
    CHECK(h.status == sfd::ExtremumStatus::Unstable);
    CHECK(std::isinf(h.value));
    CHECK(sfd::hminus_f(s, FrequencyBand::full(T)).status == sfd::ExtremumStatus::Unstable);
    CHECK(sfd::test::hinf_norm_hamiltonian(s).status == sfd::ExtremumStatus::Unstable);
  }
  // A design may ask for a margin of 1e-9, not for one rounding cannot see.
  auto o = paper_options();
  o.rho_max = 1 - 1e-9;
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto d = sfd::design::design_observer(model, T, o);
  CHECK(d.spectral_radius <= o.rho_max);
  CHECK(std::isfinite(d.index.J));
  CHECK(d.ratio <= 1.001);
  o.rho_max = 1 - 1e-11;
  CHECK_THROWS_WITH(sfd::design::design_observer(model, T, o),
                    "rho_max: must be <= 1 - 1e-10 (nearer to 1, stability cannot be told from rounding), got 1 - 1e-11");
}

TEST_CASE("hostile: poles exactly on the circle are unstable, whatever rounding does to the eigenvalues",
          "[hostile]") {
  std::mt19937_64 rng(11);
  double worst = 0;
  int rounded_inside = 0;
  for (int k = 1; k < 200; ++k) {
    const double theta = sfd::pi * k / 200;
    MatrixXd A = MatrixXd::Zero(4, 4);
    A.topLeftCorner(2, 2) = damped_rotation(1, theta).A;
    A(2, 2) = 0.5;
    A(2, 3) = 1;
    A(3, 3) = -0.3;
    const MatrixXd V = MatrixXd::Identity(4, 4) + 0.5 * sfd::test::random_matrix(rng, 4, 4);
    for (const MatrixXd& M : {MatrixXd(A.topLeftCorner(2, 2)), MatrixXd(V * A * V.inverse())}) {
      const sfd::Poles poles(M);
      worst = std::max(worst, std::abs(poles.spectral_radius - 1));
      rounded_inside += poles.spectral_radius < 1;
      const StateSpace<double> s{M, MatrixXd::Ones(M.rows(), 1), MatrixXd::Ones(1, M.rows()), MatrixXd::Zero(1, 1), T};
      const auto h = sfd::hinf_f(s, FrequencyBand::full(T), poles);
      CHECK(h.status == sfd::ExtremumStatus::Unstable);
      CHECK(std::isinf(h.value));
      // At the pole the response is huge or +∞, never NaN.
      sfd::FrequencyResponse fr(s);
      CHECK(!std::isnan(fr.frobenius_norm(theta / T)));
    }
  }
  // The tolerance covers the rounding with a wide margin, and the test meets
  // eigenvalues that rounding put inside the circle (else it proves nothing).
  CHECK(worst < 1e-2 * sfd::circle_tolerance);
  CHECK(rounded_inside > 0);
  // An integrator and a pole at −1 (ω = 0 and π/T).
  for (double a : {1.0, -1.0}) {
    const StateSpace<double> s{MatrixXd::Constant(1, 1, a), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                               MatrixXd::Zero(1, 1), T};
    CHECK(sfd::hinf_f(s, FrequencyBand::full(T)).status == sfd::ExtremumStatus::Unstable);
    CHECK(sfd::FrequencyResponse(s).frobenius_norm(a > 0 ? 0.0 : sfd::pi / T) >= 1e15);  // or +∞
  }
}

TEST_CASE("hostile: a zero of Gyf in the fault band is an error naming it, off the band the design proceeds",
          "[hostile]") {
  for (double w0 : {0.6, 2.3456}) {
    CAPTURE(w0);
    const auto model = sfd::nominal_model(plant_with_fault_zero(w0));
    // The construction is right: the plant's fault transfer vanishes at ω0.
    sfd::FrequencyResponse gyf(sfd::plant_fault_channel(model, T));
    CHECK(gyf.frobenius_norm(w0) <= 1e-13);
    CHECK(gyf.frobenius_norm(0) >= 1e-3);
    // The band minimum finds it, where it is.
    const auto low = sfd::hminus_f(sfd::plant_fault_channel(model, T), FrequencyBand{0, 5});
    CHECK(low.omega == Approx(w0).margin(1e-6));
    CHECK(low.value <= 1e-10);
    auto o = paper_options();
    o.fault_band = {0, 5};
    CHECK_THROWS_WITH(sfd::design::design_observer(model, T, o),
                      Catch::StartsWith("fault_band: the plant's fault transfer Gyf vanishes at ") &&
                          Catch::Contains("no observer can detect it"));
    o.fault_band = {1.5 * w0, 2 * w0};
    const auto d = sfd::design::design_observer(model, T, o);
    CHECK(d.gains.K4.size() > 0);
    CHECK(std::isfinite(d.index.J));
    CHECK(d.index.hminus.value > 1e-6);
  }
  auto P = sfd::paper::plant<double, sfd::DynamicDims>();
  P.Bf.setZero();
  P.Df.setZero();
  CHECK_THROWS_WITH(sfd::design::design_observer(sfd::nominal_model(P), T, paper_options()),
                    Catch::StartsWith("faults: no fault reaches y"));
}

TEST_CASE("hostile: an integrator in the plant (a position output) is no zero of Gyf in the fault band", "[hostile]") {
  auto P = sfd::paper::plant<double, sfd::DynamicDims>();
  P.A22 << 1.0, T, 0.0, 0.9;  // the first output state integrates the second: a pole at z = 1
  const auto model = sfd::nominal_model(P);
  sfd::FrequencyResponse gyf(sfd::plant_fault_channel(model, T));
  // The response at 0 is rounding's idea of infinity, and ~1 in the band's upper part.
  CHECK(!(gyf.frobenius_norm(0) < 1e12));
  CHECK(gyf.frobenius_norm(0.5) > 1e-3);
  CHECK_NOTHROW(sfd::check_fault_reaches_output(model, FrequencyBand{0, 0.5}, T));
  // A fault channel that is zero indeed is still refused.
  P.Bf.setZero();
  P.Df.setZero();
  CHECK_THROWS_WITH(sfd::check_fault_reaches_output(sfd::nominal_model(P), FrequencyBand{0, 0.5}, T),
                    Catch::StartsWith("faults: no fault reaches y"));
}

TEST_CASE("hostile: balancing is exact and puts row and column norms within a factor of 4", "[hostile]") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = 2 + trial % 7;
    VectorXd s(n);
    for (Eigen::Index i = 0; i < n; ++i) s(i) = std::pow(10.0, -8 + 16.0 * double(i) / double(n - 1));
    const MatrixXd A = s.cwiseInverse().asDiagonal() * sfd::test::random_matrix(rng, n, n) * s.asDiagonal();
    const auto bal = sfd::balance<double>(A);
    const VectorXd& d = bal.d;
    for (Eigen::Index i = 0; i < n; ++i) CHECK(std::exp2(std::round(std::log2(d(i)))) == d(i));  // powers of two
    const MatrixXd& B = bal.A;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double row = B.row(i).cwiseAbs().sum() - std::abs(B(i, i)), col = B.col(i).cwiseAbs().sum() - std::abs(B(i, i));
      CHECK(row <= 4 * col);
      CHECK(col <= 4 * row);
    }
    // Exact: every entry is the original times a power of two.
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) CHECK(B(i, j) == A(i, j) * d(j) / d(i));
    // With input and output matrices: D⁻¹B and CD, exactly, on the system's own scaling.
    const MatrixXd Bm = sfd::test::random_matrix(rng, n, 2), Cm = sfd::test::random_matrix(rng, 1, n);
    const auto sys = sfd::balance<double>(A, Bm, Cm);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) CHECK(sys.A(i, j) == A(i, j) * sys.d(j) / sys.d(i));
      for (Eigen::Index c = 0; c < 2; ++c) CHECK(sys.B(i, c) == Bm(i, c) / sys.d(i));
      CHECK(sys.C(0, i) == Cm(0, i) * sys.d(i));
    }
  }
}

TEST_CASE("hostile: entries from 1e-8 to 1e8 give the response, poles and indices of the well-scaled twin",
          "[hostile]") {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    CAPTURE(trial);
    const Eigen::Index n = 3 + trial % 5;
    const StateSpace<double> well{sfd::test::random_stable(rng, n, 0.95), sfd::test::random_matrix(rng, n, 2),
                                  sfd::test::random_matrix(rng, 1, n), sfd::test::random_matrix(rng, 1, 2, 0.1), T};
    VectorXd s(n);
    for (Eigen::Index i = 0; i < n; ++i) s(i) = std::pow(10.0, -4 + 8.0 * double(i) / double(n - 1));
    const StateSpace<double> bad{s.cwiseInverse().asDiagonal() * well.A * s.asDiagonal(),
                                 s.cwiseInverse().asDiagonal() * well.B, well.C * s.asDiagonal(), well.D, T};
    const double top = bad.A.cwiseAbs().maxCoeff(), bottom = bad.A.cwiseAbs().minCoeff();
    CHECK(top >= 1e6);  // the case is as hostile as it says
    CHECK(bottom <= 1e-6);
    sfd::FrequencyResponse f_well(well), f_bad(bad);
    for (int i = 0; i <= 200; ++i) {
      const double w = sfd::pi / T * i / 200;
      CHECK(f_bad.frobenius_norm(w) == Approx(f_well.frobenius_norm(w)).epsilon(1e-11));
    }
    auto sorted = [](Eigen::VectorXcd v) {
      std::sort(v.data(), v.data() + v.size(),
                [](Complex a, Complex b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
      return v;
    };
    CHECK((sorted(sfd::Poles(bad.A).values) - sorted(sfd::Poles(well.A).values)).cwiseAbs().maxCoeff() <= 1e-12);
    const auto band = FrequencyBand::full(T);
    CHECK(sfd::hinf_f(bad, band).value == Approx(sfd::hinf_f(well, band).value).epsilon(1e-10));
    CHECK(sfd::hminus_f(bad, band).value == Approx(sfd::hminus_f(well, band).value).epsilon(1e-10));
    CHECK(sfd::is_observable(bad.A, bad.C) == sfd::is_observable(well.A, well.C));
  }
}

TEST_CASE("hostile: the paper's plant in badly scaled state coordinates designs to the same bound", "[hostile]") {
  // x1 → S1 x1, x2 → S2 x2: y, u and the backlash input are unchanged; d* is
  // measured in the new coordinates, so J* is that of the twin whose first n
  // disturbance columns are S instead of I (the independent truth).
  auto P = sfd::paper::plant<double, sfd::DynamicDims>();
  const VectorXd s1 = (VectorXd(2) << 1e-4, 1e4).finished(), s2 = (VectorXd(2) << 1e4, 1e-4).finished();
  VectorXd s(4);
  s << s1, s2;
  auto Q = P;
  Q.A11 = s1.cwiseInverse().asDiagonal() * P.A11 * s1.asDiagonal();
  Q.B11 = s1.cwiseInverse().asDiagonal() * P.B11;
  Q.C1 = P.C1 * s1.asDiagonal();
  Q.A22 = s2.cwiseInverse().asDiagonal() * P.A22 * s2.asDiagonal();
  Q.B22 = s2.cwiseInverse().asDiagonal() * P.B22;
  Q.C2 = P.C2 * s2.asDiagonal();
  Q.dA = s.cwiseInverse().asDiagonal() * P.dA * s.asDiagonal();
  Q.dB = s.cwiseInverse().asDiagonal() * P.dB;
  Q.E = s.cwiseInverse().asDiagonal() * P.E;
  Q.Bf = s.cwiseInverse().asDiagonal() * P.Bf;
  const auto bad = sfd::nominal_model(Q);
  CHECK(bad.Al.cwiseAbs().maxCoeff() >= 1e7);
  auto twin = sfd::nominal_model(P);
  twin.Bd.leftCols(4) = MatrixXd(s.asDiagonal());
  const FrequencyBand fault{0, 1};
  const double Jstar = sfd::design_limit(twin, fault, T).value;
  CHECK(sfd::design_limit(bad, fault, T).value == Approx(Jstar).epsilon(1e-9));
  const auto d = sfd::design::design_observer(bad, T, paper_options());
  CAPTURE(d.ratio, d.message);
  REQUIRE(d.gains.K4.size() > 0);
  CHECK(d.ratio <= 1.001);
  CHECK(d.ratio >= 1 - 1e-9);
  // Its gains, checked on the error dynamics of the badly scaled model by the
  // well-scaled twin: K4 and K3 map back by S (x̂ = S x̂_twin), K1, K2 are unchanged.
  sfd::DynamicGains g = d.gains;
  g.K3 = s.asDiagonal() * d.gains.K3;
  g.K4 = s.asDiagonal() * d.gains.K4;
  const auto check = sfd::performance_index(twin, g, FrequencyBand::full(T), fault, T);
  CHECK(check.J == Approx(d.index.J).epsilon(1e-8));
}

TEST_CASE("hostile: an unobservable (Al, C) is an error from every design, in any scaling", "[hostile]") {
  auto P = sfd::paper::plant<double, sfd::DynamicDims>();
  P.B22.setZero();  // L1 never reaches y
  const auto model = sfd::nominal_model(P);
  CHECK_FALSE(sfd::is_observable(model.Al, model.C));
  CHECK_THROWS_WITH(sfd::design::design_observer(model, T, paper_options()),
                    Catch::StartsWith("plant: (Al, C) is not observable"));
  CHECK_THROWS_WITH(sfd::choose_K3(model, sfd::zero_assignment_K1({20.0, 6.0}, T), 1),
                    Catch::StartsWith("plant: (Al, C) is not observable"));
  sfd::DetectionRecord rec;
  rec.u = MatrixXd::Zero(400, 1);
  rec.y = VectorXd::Zero(400);
  rec.faulty.assign(400, 0);
  std::fill(rec.faulty.begin() + 200, rec.faulty.end(), 1);
  rec.threshold = 0.1;
  sfd::design::DetectionOptions o;
  o.frequencies = {20.0, 6.0};
  o.fault_band = {0, 1};
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, T, {rec}, o),
                    Catch::StartsWith("plant: (Al, C) is not observable"));
  // Observable but badly scaled stays observable: a weak coupling is not a missing one.
  MatrixXd A(2, 2), C(1, 2);
  A << 0.5, 0, 1e-7, 0.3;
  C << 0, 1e7;
  CHECK(sfd::is_observable(A, C));
  A(1, 0) = 0;
  CHECK_FALSE(sfd::is_observable(A, C));
}

TEST_CASE("hostile: a tiny T is the same design in other units, pi/T below a frequency or overflowing is an error",
          "[hostile]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains();
  const auto ref = sfd::performance_index(model, g, FrequencyBand::full(T), FrequencyBand{0, 1}, T);
  for (double Tk : {1e-9, 1e-300}) {
    CAPTURE(Tk);
    const double k = T / Tk;  // ω scales by 1/T: the same points on the circle
    const auto idx = sfd::performance_index(model, g, FrequencyBand::full(Tk), FrequencyBand{0, k}, Tk);
    CHECK(idx.J == Approx(ref.J).epsilon(1e-9));
    CHECK(idx.hinf.omega == Approx(ref.hinf.omega * k).epsilon(1e-6));
    CHECK(sfd::zero_assignment_K1({20.0 * k, 6.0 * k}, Tk).isApprox(g.K1, 1e-12));
  }
  CHECK_THROWS_WITH(sfd::zero_assignment_K1({20.0, 400.0}, T),
                    Catch::StartsWith("K1_frequencies[1]: must lie in [0, pi/T] = [0, 314.159"));
  auto o = paper_options();
  o.frequencies = {20.0, 400.0};
  CHECK_THROWS_WITH(sfd::design::design_observer(model, T, o), Catch::StartsWith("K1_frequencies[1]: must lie in"));
  CHECK_THROWS_WITH(sfd::zero_assignment_K1({0.0}, 1e-310), "sample_time: 1e-310 s is so small that pi/T overflows");
  CHECK_THROWS_WITH(FrequencyBand::full(1.0).validate(1e-310), "sample_time: 1e-310 s is so small that pi/T overflows");
}
