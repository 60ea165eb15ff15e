#include "test_support.hpp"

#include "sfd/stability.hpp"

namespace sfd::test {

MatrixXd random_stable(std::mt19937_64& rng, Eigen::Index n, double radius) {
  MatrixXd A = random_matrix(rng, n, n);
  const double rho = spectral_radius(A);
  return rho > 0 ? MatrixXd(A * (radius / rho)) : A;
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
  P.backlash = {0.5 + u(rng), 0.5 + u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.0};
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

}  // namespace sfd::test
