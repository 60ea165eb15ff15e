#include "sfd/observer.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/recentred_observer.hpp"
#include "test_support.hpp"

// A counting global operator new: catches allocations that Eigen's own
// malloc guard cannot see.
namespace {
std::atomic<long> allocations{0};
}
// Every form is replaced, so that all allocations pair malloc with free
// (a partial replacement mixes allocators, which AddressSanitizer reports).
// GCC's -Wmismatched-new-delete cannot tell these are the allocation functions themselves.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace {

using sfd::MatrixXd;
using sfd::VectorXd;

/// Runs `body` with heap allocation forbidden: Eigen asserts on its own
/// allocations (EIGEN_RUNTIME_NO_MALLOC), and the counter sees any other.
template <typename F>
long allocations_during(F&& body) {
  const long before = allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  body();
  Eigen::internal::set_is_malloc_allowed(true);
  return allocations.load() - before;
}

/// The observer equations written out with fresh temporaries at every step:
/// the slow, obvious implementation.
MatrixXd obvious_observer(const MatrixXd& Al, const MatrixXd& B, const MatrixXd& C,
                          const sfd::ObserverGains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>& g,
                          const MatrixXd& u, const MatrixXd& y) {
  VectorXd xhat = VectorXd::Zero(Al.rows()), z = VectorXd::Zero(g.K1.rows());
  MatrixXd r(y.rows(), y.cols());
  for (Eigen::Index k = 0; k < y.rows(); ++k) {
    const VectorXd rk = y.row(k).transpose() - C * xhat;
    const VectorXd z_next = g.K1 * z + g.K2 * rk;
    const VectorXd x_next = Al * xhat + B * u.row(k).transpose() + g.K3 * z + g.K4 * rk;
    r.row(k) = rk.transpose();
    xhat = x_next;
    z = z_next;
  }
  return r;
}

}  // namespace

TEST_CASE("observer: step() does not allocate, fixed sizes", "[observer][alloc]") {
  using Dims = sfd::paper::Dims;
  const auto model = sfd::nominal_model(sfd::paper::plant<double, Dims>());
  sfd::ObserverFor<double, Dims, 4> robust(model, sfd::paper::gains());
  sfd::ObserverFor<double, Dims, 0> conventional(model, sfd::paper::conventional_gains());
  sfd::PlantSimulator<double, Dims> sim(sfd::paper::plant<double, Dims>());
  auto step = sim.make_step();
  double sum = 0;
  const long n = allocations_during([&] {
    for (int k = 0; k < 500; ++k) {
      const sfd::Vector<double, 1> u(sfd::paper::input(k));
      const sfd::Vector<double, 3> d(sfd::paper::d1(k), sfd::paper::d2(k), 0.0);
      const sfd::Vector<double, 2> f(sfd::paper::fault1_actuator(k), 0.0);
      sim.step(u, d, f, step);
      sum += robust.step(u, step.y)(0) + conventional.step(u, step.y)(0);
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
  // The counter works: an operator new outside the guard is seen. (Eigen's own
  // allocations go through malloc and are caught by EIGEN_RUNTIME_NO_MALLOC.)
  const long before = allocations.load();
  std::vector<double> v(100, 1.0);
  CHECK(allocations.load() > before);
  CHECK(v.size() == 100);
}

TEST_CASE("observer: step() does not allocate once constructed, dynamic sizes", "[observer][alloc]") {
  const auto plant = sfd::paper::plant<double, sfd::DynamicDims>();
  const auto model = sfd::nominal_model(plant);
  sfd::DynamicObserver<> obs(
      model, sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>());
  sfd::PlantSimulator<double, sfd::DynamicDims> sim(plant);
  auto step = sim.make_step();
  VectorXd u(1), d(3), f(2);
  double sum = 0;
  const long n = allocations_during([&] {
    for (int k = 0; k < 500; ++k) {
      u(0) = sfd::paper::input(k);
      d << sfd::paper::d1(k), sfd::paper::d2(k), 0.0;
      f << 0.0, sfd::paper::fault1_sensor(k);
      sim.step(u, d, f, step);
      sum += obs.step(u, step.y)(0);
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("observer: the re-centred form's step() does not allocate either", "[observer][alloc][recentred]") {
  using Dims = sfd::paper::Dims;
  auto model = sfd::nominal_model(sfd::paper::plant<double, Dims>());
  model.Al.col(3) << 0, 0, 0, 1;  // the output integrates: e_4 is a free direction
  const sfd::Vector<double, 4> v(0, 0, 0, 1);
  using R = sfd::RecentredObserver<float, sfd::ObserverDims<4, 1, 1, 4>, 1>;
  auto obs = R::create(model.Al.cast<float>(), model.B.cast<float>(), model.C.cast<float>(),
                       sfd::paper::gains<float>(), v.cast<float>(), v.transpose().cast<float>());
  REQUIRE(obs);
  float sum = 0;
  const long n = allocations_during([&] {
    for (int k = 0; k < 500; ++k) {
      const sfd::Vector<float, 1> u(float(sfd::paper::input(k))), y(0.01f * float(k));
      sum += obs->step(u, y)(0);
    }
  });
  CHECK(n == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("observer: fast step equals the obvious implementation, fixed equals dynamic", "[observer]") {
  using Dims = sfd::paper::Dims;
  const auto plant = sfd::paper::plant<double, Dims>();
  const auto model = sfd::nominal_model(plant);
  const auto gd = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  sfd::ObserverFor<double, Dims, 4> fixed(model, sfd::paper::gains());
  sfd::DynamicObserver<> dynamic(model.Al, model.B,
                                                                                         model.C, gd);
  const int N = 800;
  MatrixXd u(N, 1), y(N, 1), r_fixed(N, 1), r_dyn(N, 1);
  std::mt19937_64 rng(3);
  for (int k = 0; k < N; ++k) {
    u(k, 0) = sfd::paper::input(k);
    y(k, 0) = std::sin(0.02 * k) + sfd::test::random_matrix(rng, 1, 1, 0.1)(0);
    r_fixed(k, 0) = fixed.step(sfd::Vector<double, 1>(u(k, 0)), sfd::Vector<double, 1>(y(k, 0)))(0);
    VectorXd uk = u.row(k).transpose(), yk = y.row(k).transpose();
    r_dyn(k, 0) = dynamic.step(uk, yk)(0);
  }
  const MatrixXd r_ref = obvious_observer(model.Al, model.B, model.C, gd, u, y);
  CHECK((r_fixed - r_ref).cwiseAbs().maxCoeff() <= 1e-12);
  CHECK((r_dyn - r_ref).cwiseAbs().maxCoeff() <= 1e-12);
  CHECK(r_ref.cwiseAbs().maxCoeff() > 0.1);
}

TEST_CASE("observer: m = 0 is the conventional observer x̂+ = Al x̂ + B u + L r", "[observer]") {
  MatrixXd Al(2, 2), B(2, 1), C(1, 2), L(2, 1);
  Al << 0.5, 0.1, 0.0, 0.7;
  B << 1, 0;
  C << 0, 1;
  L << 0.2, 0.3;
  using G = sfd::ObserverGains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>;
  sfd::DynamicObserver<> obs(Al, B, C, G::conventional(L));
  CHECK(obs.m() == 0);
  VectorXd xhat = VectorXd::Zero(2), u(1), y(1);
  for (int k = 0; k < 50; ++k) {
    u << std::cos(0.3 * k);
    y << std::sin(0.1 * k);
    const double r = (y - C * xhat)(0);
    CHECK(obs.step(u, y)(0) == Approx(r).margin(1e-14));
    xhat = Al * xhat + B * u + L * r;
  }
}

TEST_CASE("observer: reset returns to zero state", "[observer]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  sfd::ObserverFor<double, sfd::paper::Dims, 4> obs(model, sfd::paper::gains());
  const sfd::Vector<double, 1> u(1.0), y(0.5);
  const double r0 = obs.step(u, y)(0);
  obs.step(u, y);
  obs.reset();
  CHECK(obs.state_estimate().isZero());
  CHECK(obs.internal_state().isZero());
  CHECK(obs.step(u, y)(0) == r0);
}

TEST_CASE("observer: bad sizes and non-finite gains are rejected", "[observer][errors]") {
  const auto model = sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>());
  using Obs = sfd::DynamicObserver<>;
  auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  g.K2.resize(3, 1);
  g.K2.setZero();
  CHECK_THROWS_WITH(Obs(model, g), "K2: expected a 4x1 matrix, got 3x1");
  g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  g.K4(2, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(Obs(model, g), Catch::StartsWith("K4: entry (2,0) is not finite"));
  g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  MatrixXd C(1, 3);
  C.setZero();
  CHECK_THROWS_WITH(Obs(model.Al, model.B, C, g), "C: expected a 1x4 matrix, got 1x3");
  // The non-throwing way in reports the same problem and builds nothing.
  sfd::Problem why;
  CHECK_FALSE(Obs::create(model.Al, model.B, C, g, &why).has_value());
  CHECK(why.kind == sfd::Problem::Kind::Shape);
  CHECK(std::string(why.field) == "C");
  CHECK(why.rows == 1);
  CHECK(why.cols == 4);
  CHECK(why.got_cols == 3);
  auto made = Obs::create(model.Al, model.B, model.C, g, &why);
  REQUIRE(made.has_value());
  CHECK_FALSE(why);
  CHECK(made->n() == 4);
}

TEST_CASE("observer: fixed sizes reject run-time matrices of another size before copying them",
          "[observer][errors]") {
  using Fixed = sfd::Observer<double, sfd::ObserverDims<4, 1, 1, 4>>;
  const auto model = sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>());
  const auto g = sfd::paper::gains<double, 4, 1, 4>();
  const MatrixXd Al3 = MatrixXd::Identity(3, 3);
  CHECK_THROWS_WITH(Fixed(Al3, model.B, model.C, g), "Al: expected a 4x4 matrix, got 3x3");
  sfd::Problem why;
  CHECK_FALSE(Fixed::create(model.Al, MatrixXd::Zero(4, 2), model.C, g, &why).has_value());
  CHECK(sfd::describe(why) == "expected a 4x1 matrix, got 4x2");
  const auto ok = Fixed::create(model.Al, model.B, model.C, g);
  REQUIRE(ok.has_value());
  // Same residuals as the throwing constructor.
  Fixed direct(model.Al, model.B, model.C, g);
  auto copy = *ok;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Matrix<double, 1, 1> u{sfd::paper::input(k)}, y{0.01 * k};
    CHECK(copy.step(u, y)(0) == direct.step(u, y)(0));
  }
}

TEST_CASE("observer: float instantiation runs", "[observer]") {
  using Dims = sfd::paper::Dims;
  const auto plant = sfd::paper::plant<float, Dims>();
  const auto model = sfd::nominal_model(plant);
  sfd::ObserverFor<float, Dims, 4> obs(model, sfd::paper::gains<float>());
  sfd::ObserverFor<double, Dims, 4> ref(sfd::nominal_model(sfd::paper::plant()), sfd::paper::gains());
  for (int k = 0; k < 200; ++k) {
    const double u = sfd::paper::input(k), y = std::sin(0.05 * k);
    const float rf = obs.step(sfd::Vector<float, 1>(float(u)), sfd::Vector<float, 1>(float(y)))(0);
    const double rd = ref.step(sfd::Vector<double, 1>(u), sfd::Vector<double, 1>(y))(0);
    CHECK(rf == Approx(rd).margin(1e-4));
  }
}

// Every member of the class templates compiles, for fixed and dynamic sizes.
template class sfd::Observer<double, sfd::ObserverDims<4, 1, 1, 4>>;
template class sfd::Observer<float, sfd::ObserverDims<4, 1, 1, 0>>;
template class sfd::Observer<double, sfd::DynamicObserverDims>;
template class sfd::PlantSimulator<double, sfd::paper::Dims>;
template class sfd::PlantSimulator<float, sfd::DynamicDims>;
