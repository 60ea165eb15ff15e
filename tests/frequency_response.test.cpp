#include "sfd/frequency_response.hpp"

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::StateSpace;

TEST_CASE("frequency response: the Hessenberg path equals the dense path (random systems)", "[frequency]") {
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const Eigen::Index n = 1 + Eigen::Index(seed % 12), nw = 1 + Eigen::Index(seed % 4), ne = 1 + Eigen::Index(seed % 3);
    const double T = 0.01;
    StateSpace<double> sys{sfd::test::random_stable(rng, n, 0.97), sfd::test::random_matrix(rng, n, nw),
                           sfd::test::random_matrix(rng, ne, n), sfd::test::random_matrix(rng, ne, nw), T};
    sfd::FrequencyResponse fr(sys);
    for (int i = 0; i <= 50; ++i) {
      const double w = sfd::pi / T * i / 50.0;
      const Eigen::MatrixXcd ref = sfd::frequency_response_dense(sys, w);
      const Eigen::MatrixXcd fast = fr.response(w);
      REQUIRE(fast.rows() == ref.rows());
      REQUIRE(fast.cols() == ref.cols());
      CHECK((fast - ref).norm() <= 1e-12 * ref.norm());
      CHECK(fr.frobenius_norm(w) == Approx(ref.norm()).epsilon(1e-12));
    }
  }
}

TEST_CASE("frequency response: closed forms", "[frequency]") {
  const double T = 0.1;
  // b/(z − a) at z = e^{jθ}.
  StateSpace<double> first{MatrixXd::Constant(1, 1, 0.6), MatrixXd::Constant(1, 1, 1.0),
                           MatrixXd::Constant(1, 1, 2.0), MatrixXd::Zero(1, 1), T};
  sfd::FrequencyResponse fr(first);
  for (double w : {0.0, 3.0, sfd::pi / T}) {
    const std::complex<double> z = std::polar(1.0, w * T);
    CHECK(std::abs(fr.response(w)(0, 0) - 2.0 / (z - 0.6)) < 1e-14);
  }
  // Pure feedthrough: ‖[3 4]‖_F = 5 at every frequency.
  StateSpace<double> ff{MatrixXd::Constant(1, 1, 0.5), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1),
                        (MatrixXd(1, 2) << 3, 4).finished(), T};
  sfd::FrequencyResponse g(ff);
  CHECK(g.frobenius_norm(0.0) == Approx(5.0));
  CHECK(g.frobenius_norm(17.0) == Approx(5.0));
  // A pole on the circle: +∞ there, not a NaN.
  StateSpace<double> integ{MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 1.0),
                           MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1), T};
  sfd::FrequencyResponse h(integ);
  CHECK(std::isinf(h.frobenius_norm(0.0)));
}

TEST_CASE("frequency response: bad systems are rejected", "[frequency][errors]") {
  StateSpace<double> bad{MatrixXd::Identity(2, 2), MatrixXd::Zero(3, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1), 0.01};
  CHECK_THROWS_WITH(sfd::FrequencyResponse(bad), "B: expected a 2x1 matrix, got 3x1");
  StateSpace<double> ok{MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1), -1};
  CHECK_THROWS_WITH(sfd::FrequencyResponse(ok), "sample_time: must be finite and > 0, got -1");
}
