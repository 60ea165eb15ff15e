#include "sfd/error_dynamics.hpp"

#include <catch2/catch.hpp>

#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/stability.hpp"
#include "test_support.hpp"

namespace {

using sfd::MatrixXd;
using sfd::VectorXd;

struct Recorded {
  MatrixXd d_star, f;
  std::vector<MatrixXd> r;  // one per observer
};

/// Simulates the nonlinear paper example (or the plant given, of the paper's sizes) with
/// uncertainty, all three disturbances and one fault type; runs both observers on u, y.
template <typename Plant>
Recorded simulate_paper(const Plant& plant, int fault_type, std::uint64_t seed) {
  namespace paper = sfd::paper;
  using Dims = typename Plant::Dims;
  const auto model = sfd::nominal_model(plant);
  sfd::PlantSimulator<double, Dims, typename Plant::Nonlinearity> sim(plant);
  constexpr int M = Dims::N == sfd::Dynamic ? sfd::Dynamic : 4;
  constexpr int M0 = Dims::N == sfd::Dynamic ? sfd::Dynamic : 0;
  sfd::ObserverFor<double, Dims, M> robust(model, paper::gains<double, Dims::N, Dims::P, M>());
  sfd::ObserverFor<double, Dims, M0> conventional(model, paper::conventional_gains<double, Dims::N, Dims::P, M0>());
  auto step = sim.make_step();
  sfd::UniformNoise noise(seed);
  Recorded rec;
  rec.d_star.resize(paper::samples, 4 + 1 + 3);
  rec.f.resize(paper::samples, 2);
  rec.r.assign(2, MatrixXd(paper::samples, 1));
  sfd::Vector<double, Dims::NU> u(1);
  sfd::Vector<double, Dims::Q> d(3);
  sfd::Vector<double, Dims::NF> f(2);
  for (int k = 0; k < paper::samples; ++k) {
    u << paper::input(k);
    d << paper::d1(k), paper::d2(k), noise(-0.01, 0.01);
    if (fault_type == 1)
      f << paper::fault1_actuator(k), paper::fault1_sensor(k);
    else
      f << paper::fault2_actuator(k), paper::fault2_sensor(k);
    sim.step(u, d, f, step);
    rec.d_star.row(k) = step.d_star.transpose();
    rec.f.row(k) = f.transpose();
    rec.r[0].row(k) = robust.step(u, step.y).transpose();
    rec.r[1].row(k) = conventional.step(u, step.y).transpose();
  }
  return rec;
}

}  // namespace

TEMPLATE_TEST_CASE("error dynamics: the LTI replay of d*, f reproduces the observer residual (paper example)",
                   "[error_dynamics][exactness]", sfd::paper::Dims, sfd::DynamicDims) {
  using Dims = TestType;
  const auto plant = sfd::paper::plant<double, Dims>();
  const auto model = sfd::nominal_model(plant);
  const auto robust = sfd::error_dynamics(model, sfd::paper::gains());
  const auto conventional = sfd::error_dynamics(model, sfd::paper::conventional_gains());
  for (int type : {1, 2}) {
    CAPTURE(type);
    const Recorded rec = simulate_paper(plant, type, 42);
    const MatrixXd r_robust = sfd::test::replay_error_dynamics(robust, rec.d_star, rec.f);
    const MatrixXd r_conv = sfd::test::replay_error_dynamics(conventional, rec.d_star, rec.f);
    const double err_robust = (r_robust - rec.r[0]).cwiseAbs().maxCoeff();
    const double err_conv = (r_conv - rec.r[1]).cwiseAbs().maxCoeff();
    CAPTURE(err_robust, err_conv);
    CHECK(err_robust <= 1e-12);
    CHECK(err_conv <= 1e-12);
    // The residuals are not trivially small: the check compares real signals.
    CHECK(rec.r[0].cwiseAbs().maxCoeff() > 0.1);
    CHECK(rec.r[1].cwiseAbs().maxCoeff() > 0.1);
    // The backlash really switches: δ = v − μl x is not constant.
    CHECK(rec.d_star.col(4).maxCoeff() - rec.d_star.col(4).minCoeff() > 0.1);
  }
}

TEST_CASE("error dynamics: exactness on random systems of other sizes (n1 = 3, n2 = 2, nu = p = 2, m = 2)",
          "[error_dynamics][exactness]") {
  int tested = 0;
  for (std::uint64_t seed = 1; tested < 10; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto plant = sfd::test::random_plant(rng, 3, 2, 2, 2, 2, 2);
    const auto model = sfd::nominal_model(plant);
    sfd::ObserverGains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic> g;
    g.K1 = sfd::test::random_stable(rng, 2, 0.9);
    g.K2 = sfd::test::random_matrix(rng, 2, 2, 0.3);
    g.K3 = sfd::test::random_matrix(rng, 5, 2, 0.3);
    g.K4 = sfd::test::random_matrix(rng, 5, 2, 0.3);
    const auto sys = sfd::error_dynamics(model, g);
    if (sfd::spectral_radius(sys.A) >= 0.98) continue;  // keep the residual bounded over the horizon
    ++tested;

    sfd::PlantSimulator<double, sfd::DynamicDims> sim(plant);
    sfd::DynamicObserver<> obs(model, g);
    auto step = sim.make_step();
    const int N = 1000;
    MatrixXd d_star(N, 5 + 1 + 2), f(N, 2), r(N, 2);
    VectorXd u(2), d(2), fk(2);
    for (int k = 0; k < N; ++k) {
      u << 3 * std::sin(0.05 * k), std::cos(0.031 * k);
      d << 0.2 * std::sin(0.4 * k), sfd::test::random_matrix(rng, 1, 1, 0.05)(0);
      fk << (k > 300 && k < 500 ? 0.5 : 0.0), (k > 700 ? -0.2 : 0.0);
      sim.step(u, d, fk, step);
      d_star.row(k) = step.d_star.transpose();
      f.row(k) = fk.transpose();
      r.row(k) = obs.step(u, step.y).transpose();
    }
    const double err = (sfd::test::replay_error_dynamics(sys, d_star, f) - r).cwiseAbs().maxCoeff();
    CAPTURE(err);
    CHECK(err <= 1e-12);
    CHECK(r.cwiseAbs().maxCoeff() > 1e-2);
  }
}

namespace {

/// Parameters of each nonlinearity type that make it act on inputs of amplitude `a`.
template <typename N>
typename N::Params acting_on(double a) {
  if constexpr (std::is_same_v<N, sfd::Backlash<double>>) {
    return {0.8, 0.7, 0.1 * a, 0.05 * a, 0.0};
  } else if constexpr (std::is_same_v<N, sfd::DeadZone<double>>) {
    return {0.2 * a, 0.1 * a, 0.9, 0.7};
  } else if constexpr (std::is_same_v<N, sfd::Saturation<double>>) {
    return {-0.4 * a, 0.5 * a, 0.8};
  } else if constexpr (std::is_same_v<N, sfd::TanhSaturation<double>>) {
    return {-0.4 * a, 0.5 * a, 0.8};
  } else {
    sfd::PrandtlIshlinskiiParams<double> h;
    h.p0 = 0.1;
    h.radii = a * Eigen::Vector3d(0.05, 0.15, 0.3);
    h.weights = Eigen::Vector3d(0.3, 0.25, 0.15);
    h.initial = Eigen::Vector3d::Zero();
    return h;
  }
}

/// The largest |x| the backlash plant's nonlinearity input reaches on the paper's inputs.
double paper_input_amplitude() {
  sfd::PlantSimulator<double, sfd::paper::Dims> sim(sfd::paper::plant());
  auto step = sim.make_step();
  double a = 0;
  for (int k = 0; k < sfd::paper::samples; ++k) {
    sim.step(sfd::Vector<double, 1>(sfd::paper::input(k)), Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(), step);
    a = std::max(a, std::abs(step.x));
  }
  return a;
}

}  // namespace

TEMPLATE_TEST_CASE("error dynamics: exactness for every nonlinearity type (paper sizes, fixed and dynamic)",
                   "[error_dynamics][exactness][nonlinearity]", sfd::Backlash<double>, sfd::DeadZone<double>,
                   sfd::Saturation<double>, sfd::TanhSaturation<double>, sfd::PrandtlIshlinskii<double>) {
  using N = TestType;
  const double a = paper_input_amplitude();
  REQUIRE(a > 0.1);
  const auto fixed = sfd::test::with_nonlinearity<N>(sfd::paper::plant(), acting_on<N>(a));
  const auto dynamic = sfd::test::with_nonlinearity<N>(sfd::paper::plant<double, sfd::DynamicDims>(), acting_on<N>(a));
  for (int type : {1, 2}) {
    CAPTURE(type);
    const Recorded rec = simulate_paper(fixed, type, 7);
    const Recorded rec_dynamic = simulate_paper(dynamic, type, 7);
    const auto model = sfd::nominal_model(fixed);
    const MatrixXd r_robust =
        sfd::test::replay_error_dynamics(sfd::error_dynamics(model, sfd::paper::gains()), rec.d_star, rec.f);
    const MatrixXd r_conv =
        sfd::test::replay_error_dynamics(sfd::error_dynamics(model, sfd::paper::conventional_gains()), rec.d_star, rec.f);
    const double err_robust = (r_robust - rec.r[0]).cwiseAbs().maxCoeff();
    const double err_conv = (r_conv - rec.r[1]).cwiseAbs().maxCoeff();
    const double err_dynamic = (rec_dynamic.r[0] - rec.r[0]).cwiseAbs().maxCoeff();
    CAPTURE(err_robust, err_conv, err_dynamic);
    CHECK(err_robust <= 1e-12);
    CHECK(err_conv <= 1e-12);
    CHECK(err_dynamic <= 1e-12);
    CHECK(rec.r[0].cwiseAbs().maxCoeff() > 0.05);
    // The nonlinearity really acts: δ = v − μl x varies by a good part of x's range.
    CHECK(rec.d_star.col(4).maxCoeff() - rec.d_star.col(4).minCoeff() > 0.1 * a);
  }
}

TEMPLATE_TEST_CASE("error dynamics: exactness for every nonlinearity type on random sizes",
                   "[error_dynamics][exactness][nonlinearity]", sfd::Backlash<double>, sfd::DeadZone<double>,
                   sfd::Saturation<double>, sfd::TanhSaturation<double>, sfd::PrandtlIshlinskii<double>) {
  using N = TestType;
  int tested = 0;
  for (std::uint64_t seed = 1; tested < 6; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const Eigen::Index n1 = 1 + Eigen::Index(rng() % 3), n2 = 1 + Eigen::Index(rng() % 3);
    const Eigen::Index nu = 1 + Eigen::Index(rng() % 2), p = 1 + Eigen::Index(rng() % 2), m = 1 + Eigen::Index(rng() % 3);
    const auto base = sfd::test::random_plant(rng, n1, n2, nu, p, 2, 2);
    sfd::ObserverGains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic> g;
    g.K1 = sfd::test::random_stable(rng, m, 0.9);
    g.K2 = sfd::test::random_matrix(rng, m, p, 0.3);
    g.K3 = sfd::test::random_matrix(rng, n1 + n2, m, 0.3);
    g.K4 = sfd::test::random_matrix(rng, n1 + n2, p, 0.3);
    // The input x of the nonlinearity: first find its amplitude with the plain backlash plant.
    const int N_samples = 1000;
    auto drive = [&](auto& sim, auto& obs, MatrixXd* d_star, MatrixXd* f, MatrixXd* r) {
      auto step = sim.make_step();
      std::mt19937_64 noise(seed);
      VectorXd u(nu), d(2), fk(2);
      double amplitude = 0;
      for (int k = 0; k < N_samples; ++k) {
        for (Eigen::Index i = 0; i < nu; ++i) u(i) = (2 + double(i)) * std::sin(0.05 * k / (1 + double(i)));
        d << 0.2 * std::sin(0.4 * k), sfd::test::random_matrix(noise, 1, 1, 0.05)(0);
        fk << (k > 300 && k < 500 ? 0.5 : 0.0), (k > 700 ? -0.2 : 0.0);
        sim.step(u, d, fk, step);
        amplitude = std::max(amplitude, std::abs(step.x));
        if (d_star) {
          d_star->row(k) = step.d_star.transpose();
          f->row(k) = fk.transpose();
          r->row(k) = obs.step(u, step.y).transpose();
        }
      }
      return amplitude;
    };
    sfd::PlantSimulator<double, sfd::DynamicDims> probe(base);
    sfd::DynamicObserver<> unused(sfd::nominal_model(base), g);
    const double a = drive(probe, unused, nullptr, nullptr, nullptr);
    const auto plant = sfd::test::with_nonlinearity<N>(base, acting_on<N>(a));
    const auto model = sfd::nominal_model(plant);
    const auto sys = sfd::error_dynamics(model, g);
    if (sfd::spectral_radius(sys.A) >= 0.98) continue;  // keep the residual bounded over the horizon
    ++tested;
    sfd::PlantSimulator<double, sfd::DynamicDims, N> sim(plant);
    sfd::DynamicObserver<> obs(model, g);
    MatrixXd d_star(N_samples, n1 + n2 + 1 + 2), f(N_samples, 2), r(N_samples, p);
    drive(sim, obs, &d_star, &f, &r);
    const double err = (sfd::test::replay_error_dynamics(sys, d_star, f) - r).cwiseAbs().maxCoeff();
    CAPTURE(n1, n2, nu, p, m, err);
    CHECK(err <= 1e-12 * std::max(1.0, r.cwiseAbs().maxCoeff()));
    CHECK(r.cwiseAbs().maxCoeff() > 1e-3);
    CHECK(d_star.col(n1 + n2).maxCoeff() - d_star.col(n1 + n2).minCoeff() > 0.05 * a);
  }
}

TEST_CASE("error dynamics: block structure of docs/method.md §3", "[error_dynamics]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains();
  const auto s = sfd::error_dynamics(model, g);
  REQUIRE(s.A.rows() == 8);
  REQUIRE(s.Bd.cols() == 8);
  REQUIRE(s.Bf.cols() == 2);
  CHECK(s.A.topLeftCorner(4, 4).isApprox(model.Al - g.K4 * model.C));
  CHECK(s.A.topRightCorner(4, 4).isApprox(-g.K3));
  CHECK(s.A.bottomLeftCorner(4, 4).isApprox(g.K2 * model.C));
  CHECK(s.A.bottomRightCorner(4, 4).isApprox(g.K1));
  CHECK(s.C.rightCols(4).isZero());
  CHECK(s.Dd.isApprox(model.Dd));
}

TEST_CASE("error dynamics: spectral radius of the paper's gains and of the conventional observer",
          "[error_dynamics][stability]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  CHECK(sfd::spectral_radius(sfd::error_dynamics(model, sfd::paper::gains()).A) == Approx(0.985466).margin(5e-7));
  CHECK(sfd::spectral_radius(sfd::error_dynamics(model, sfd::paper::conventional_gains()).A) ==
        Approx(0.812404).margin(5e-7));
}

TEST_CASE("error dynamics: gains of the wrong size are rejected", "[error_dynamics][errors]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  g.K3.resize(3, 4);
  g.K3.setZero();
  CHECK_THROWS_WITH(sfd::error_dynamics(model, g), "K3: expected a 4x4 matrix, got 3x4");
}
