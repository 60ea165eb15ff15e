#include "sfd/plant.hpp"

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;

TEST_CASE("plant: nominal model of the paper example (docs/method.md §1.2, §1.4)", "[plant]") {
  const auto m = sfd::nominal_model(sfd::paper::plant());
  MatrixXd Al(4, 4);
  Al << 0.8, 0, 0, 0,  //
      0.1, 0.45, 0, 0,  //
      0, 0.25, 0.8, 0,  // B22 μl C1 = [0.25; 0] · [0 1]
      0, 0, 0.2, 0.9;
  CHECK(m.Al.isApprox(Al, 1e-15));
  CHECK(m.B.isApprox((MatrixXd(4, 1) << 0.4, 0, 0, 0).finished()));
  CHECK(m.C.isApprox((MatrixXd(1, 4) << 0, 0, 0, 1).finished()));
  REQUIRE(m.Bd.cols() == 8);
  CHECK(m.Bd.leftCols(4).isIdentity());
  CHECK(m.Bd.col(4).isApprox((VectorXd(4) << 0, 0, 0.25, 0).finished()));
  CHECK(m.Bd.rightCols(3).isApprox(sfd::paper::plant().E));
  CHECK(m.Dd.leftCols(5).isZero());
  CHECK(m.Dd(0, 7) == 1.0);
}

TEST_CASE("plant: the simulated state obeys the exact base-zone form X+ = Al X + B u + Bd* d* + Bf f",
          "[plant][exactness]") {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto plant = sfd::test::random_plant(rng, 1 + seed % 3, 1 + (seed / 3) % 3, 1 + seed % 2, 1 + seed % 2, 2, 1);
    const auto m = sfd::nominal_model(plant);
    sfd::PlantSimulator<double, sfd::DynamicDims> sim(plant);
    auto step = sim.make_step();
    VectorXd u(plant.nu()), d(2), f(1);
    int zones[4] = {0, 0, 0, 0};
    for (int k = 0; k < 400; ++k) {
      u = sfd::test::random_matrix(rng, plant.nu(), 1, 2.0);
      d = sfd::test::random_matrix(rng, 2, 1, 0.1);
      f << (k % 100 < 20 ? 0.3 : 0.0);
      const VectorXd X = sim.state();
      sim.step(u, d, f, step);
      ++zones[step.branch];
      const VectorXd X_lin = m.Al * X + m.B * u + m.Bd * step.d_star + m.Bf * f;
      const VectorXd y_lin = m.C * X + m.Dd * step.d_star + m.Df * f;
      REQUIRE((sim.state() - X_lin).cwiseAbs().maxCoeff() <= 1e-12 * (1 + X.cwiseAbs().maxCoeff()));
      REQUIRE((step.y - y_lin).cwiseAbs().maxCoeff() <= 1e-12 * (1 + X.cwiseAbs().maxCoeff()));
      REQUIRE(step.x == Approx(plant.C1.dot(X.head(plant.n1()).transpose())).margin(1e-14));
    }
    CHECK(zones[1] + zones[3] > 0);  // the backlash is driven, not idle
  }
}

TEST_CASE("plant: first steps of the paper plant by hand", "[plant]") {
  sfd::PlantSimulator<double, sfd::paper::Dims> sim(sfd::paper::plant());
  auto s = sim.make_step();
  const sfd::Vector<double, 3> d(0.0, 0.0, 0.0);
  const sfd::Vector<double, 2> f(0.0, 0.0);
  sim.step(sfd::Vector<double, 1>(1.0), d, f, s);  // X(0) = 0: y(0) = 0, x1(1) = [0.4; 0]
  CHECK(s.y(0) == 0.0);
  CHECK(s.branch == int(sfd::BacklashZone::Memory));
  CHECK(sim.state().isApprox((VectorXd(4) << 0.4, 0, 0, 0).finished()));
  sim.step(sfd::Vector<double, 1>(0.0), d, f, s);
  // x(1) = x12 = 0: still memory. With ΔA11 = −0.05: x1(2) = [0.75·0.4; 0.1·0.4] = [0.3; 0.04].
  CHECK(s.x == 0.0);
  CHECK(sim.state()(0) == Approx(0.3));
  CHECK(sim.state()(1) == Approx(0.04));
  sim.step(sfd::Vector<double, 1>(0.0), d, f, s);
  // x(2) = 0.04 < v/m1 + D1 = 0.05: memory; v = 0.
  CHECK(s.x == Approx(0.04));
  CHECK(s.branch == int(sfd::BacklashZone::Memory));
  CHECK(s.v == 0.0);
}

TEST_CASE("plant: bad sizes and values name the field", "[plant][errors]") {
  auto p = sfd::paper::plant<double, sfd::DynamicDims>();
  auto check = [](const sfd::SandwichPlant<double, sfd::DynamicDims>& bad, const std::string& msg) {
    CHECK_THROWS_WITH(sfd::nominal_model(bad), msg);
    using Sim = sfd::PlantSimulator<double, sfd::DynamicDims>;
    CHECK_THROWS_AS(Sim(bad), sfd::Error);
    // The non-throwing path finds the same problem.
    const sfd::Problem found = bad.check();
    CHECK(found);
    CHECK(sfd::field_name(found) + ": " + sfd::describe(found) == msg);
    sfd::Problem why;
    CHECK_FALSE(Sim::create(bad, &why).has_value());
    CHECK(sfd::field_name(why) == sfd::field_name(found));
  };
  auto q = p;
  q.B11.resize(3, 1);
  q.B11.setZero();
  check(q, "B11: expected a 2x1 matrix, got 3x1");
  q = p;
  q.mu_l = 0;
  check(q, "mu_l: must be > 0 (the base-zone gain of the nonlinearity), got 0");
  // An error keeps its message apart from its field, so a caller can place it in a scope.
  try {
    q.validate();
    FAIL("no error");
  } catch (const sfd::Error& e) {
    CHECK(e.field() == "mu_l");
    CHECK(e.message() == "must be > 0 (the base-zone gain of the nonlinearity), got 0");
    CHECK(std::string(e.within("plant").what()) == "plant.mu_l: must be > 0 (the base-zone gain of the nonlinearity), got 0");
    CHECK(e.within("plant").field() == "plant.mu_l");
    CHECK(std::string(e.within("").what()) == e.what());
    CHECK(std::string(sfd::Error("", "bare").within("scope").what()) == "scope: bare");
  }
  q = p;
  q.E.resize(4, 2);
  q.E.setZero();
  check(q, "Dd: expected a 1x2 matrix, got 1x3");
  q = p;
  q.A22(1, 1) = std::numeric_limits<double>::infinity();
  check(q, "A22: entry (1,1) is not finite (inf)");
  q = p;
  q.nonlinearity.m1 = -1;
  check(q, "backlash.m1: must be > 0, got -1");
  q = p;
  q.nonlinearity.D2 = -0.5;
  check(q, "backlash.D2: must be >= 0, got -0.5");
  q = p;
  q.C1.resize(1, 3);
  q.C1.setZero();
  check(q, "C1: expected a 1x2 matrix, got 1x3");
}
