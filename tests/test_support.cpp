#include "test_support.hpp"

#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/stability.hpp"

namespace sfd::test {

MatrixXd random_stable(std::mt19937_64& rng, Eigen::Index n, double radius) {
  MatrixXd A = random_matrix(rng, n, n);
  const double rho = spectral_radius(A);
  return rho > 0 ? MatrixXd(A * (radius / rho)) : A;
}

MatrixXd with_circle_poles(std::mt19937_64& rng, Eigen::Index n, int kind, double T) {
  const Uniform u{0.0, 1.0};
  MatrixXd J = MatrixXd::Zero(n, n);
  Eigen::Index k = 0;
  if (kind == 0) J(k, k) = 1, k += 1;
  if (kind == 1) J(0, 0) = J(1, 1) = 1, J(0, 1) = T, k += 2;
  if (kind == 2) J(k, k) = -1, k += 1;
  if (kind == 3) {
    const double th = 0.2 + 2.5 * u(rng);
    J(0, 0) = J(1, 1) = std::cos(th), J(0, 1) = std::sin(th), J(1, 0) = -std::sin(th), k += 2;
  }
  J.bottomRightCorner(n - k, n - k) = random_stable(rng, n - k, 0.3 + 0.6 * u(rng));
  J.topRightCorner(k, n - k) = random_matrix(rng, k, n - k, 0.3);
  const MatrixXd V = MatrixXd::Identity(n, n) + 0.4 * random_matrix(rng, n, n);
  return V * J * V.inverse();
}

SandwichPlant<double, DynamicDims> random_plant(std::mt19937_64& rng, Eigen::Index n1, Eigen::Index n2,
                                                Eigen::Index nu, Eigen::Index p, Eigen::Index q, Eigen::Index nf) {
  const sfd::test::Uniform u{0.0, 1.0};
  SandwichPlant<double, DynamicDims> P;
  P.A11 = random_stable(rng, n1, 0.5 + 0.4 * u(rng));
  P.B11 = random_matrix(rng, n1, nu);
  P.C1 = random_matrix(rng, 1, n1);
  P.A22 = random_stable(rng, n2, 0.5 + 0.4 * u(rng));
  P.B22 = random_matrix(rng, n2, 1);
  P.C2 = random_matrix(rng, p, n2);
  P.nonlinearity = {0.5 + u(rng), 0.5 + u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.0};
  P.mu_l = 0.5 + u(rng);
  const Eigen::Index n = n1 + n2;
  P.dA = random_matrix(rng, n, n, 0.02);
  P.dB = random_matrix(rng, n, nu, 0.02);
  P.E = random_matrix(rng, n, q);
  P.Dd = random_matrix(rng, p, q, 0.1);
  P.Bf = random_matrix(rng, n, nf);
  P.Df = random_matrix(rng, p, nf);
  return P;
}

MatrixXd replay_error_dynamics(const ErrorDynamics<double>& s, const MatrixXd& d_star, const MatrixXd& f) {
  VectorXd xi = VectorXd::Zero(s.states());
  MatrixXd r(d_star.rows(), s.C.rows());
  for (Eigen::Index k = 0; k < d_star.rows(); ++k) {
    const VectorXd dk = d_star.row(k).transpose(), fk = f.row(k).transpose();
    r.row(k) = (s.C * xi + s.Dd * dk + s.Df * fk).transpose();
    xi = s.A * xi + s.Bd * dk + s.Bf * fk;
  }
  return r;
}

/// The paper's plant under fault type 1 or 2 (0: none), noise seed `seed`
/// (output noise uniform on ±noise), as a record.
DetectionRecord paper_record(int type, std::uint64_t seed, int samples, double noise_halfwidth) {
  namespace P = sfd::paper;
  sfd::PlantSimulator<double, P::Dims> sim(P::plant());
  auto out = sim.make_step();
  sfd::UniformNoise noise(seed);
  DetectionRecord r;
  r.threshold = type == 1 ? P::threshold_type1 : P::threshold_type2;
  r.transient = P::transient;
  r.u.resize(samples, 1);
  r.y.resize(samples, 1);
  for (int k = 0; k < samples; ++k) {
    const Eigen::Matrix<double, 1, 1> u{P::input(k)};
    const Eigen::Vector3d d{P::d1(k), P::d2(k), noise(-noise_halfwidth, noise_halfwidth)};
    const Eigen::Vector2d f = type == 0   ? Eigen::Vector2d::Zero()
                              : type == 1 ? Eigen::Vector2d{P::fault1_actuator(k), P::fault1_sensor(k)}
                                          : Eigen::Vector2d{P::fault2_actuator(k), P::fault2_sensor(k)};
    sim.step(u, d, f, out);
    r.u(k, 0) = u(0);
    r.y(k) = out.y(0);
    r.faulty.push_back(f(0) != 0 || f(1) != 0);
  }
  return r;
}

/// The slow obvious way: sfd::Observer sample by sample, then sfd::alarm_rates.
AlarmRates observer_rates(const NominalModel<double, paper::Dims>& model, const DynamicGains& g,
                          const DetectionRecord& r) {
  DynamicObserver<> obs(model.Al, model.B, model.C, g);
  std::vector<double> norm;
  std::vector<bool> fault;
  for (Eigen::Index k = 0; k < r.y.size(); ++k) {
    norm.push_back(std::abs(obs.step(r.u.row(k).transpose(), r.y.row(k).transpose())(0)));
    fault.push_back(r.faulty[std::size_t(k)] != 0);
  }
  return sfd::alarm_rates(norm, fault, r.threshold, std::size_t(r.transient));
}

}  // namespace sfd::test
