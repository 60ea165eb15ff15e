#pragma once
/// \file residual_filter.hpp
/// For one output the indices depend on the gains only through the poles of Ã
/// (docs/method.md §4.4–4.5):  ‖Gd‖_F = |R(z)| ‖Gyd*‖_F,  ‖Gf‖_F = |R(z)| ‖Gyf‖_F  with
///   R(z) = det(zI − Al) det(zI − K1) / det(zI − Ã).
/// So J can be evaluated from requested poles, before any gain exists.

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "band.hpp"
#include "band_extremum.hpp"
#include "circle_poles.hpp"
#include "frequency_response.hpp"
#include "indices.hpp"
#include "plant.hpp"
#include "stability.hpp"
#include "state_space.hpp"

namespace sfd {

/// J of a one-output design as a function of its n + m closed-loop poles.
class PoleSpaceIndex {
 public:
  /// Throws sfd::Error for p ≠ 1, bad bands, or an assigned frequency in the fault band.
  template <typename Dims>
  PoleSpaceIndex(const NominalModel<double, Dims>& model, const MatrixXd& K1, const FrequencyBand& disturbance_band,
                 const FrequencyBand& fault_band, double sample_time)
      : PoleSpaceIndex(plant_channels(model, sample_time), model, K1, disturbance_band, fault_band, sample_time) {}

  Eigen::Index order() const { return order_; }

  /// |R(e^{jωT})| for closed-loop poles `poles` (size n + m).
  double filter_gain(const Eigen::VectorXcd& poles, double omega) const {
    const std::complex<double> z = std::polar(1.0, omega * T_);
    double g = 1;
    for (Eigen::Index i = 0; i < zeros_.size(); ++i) g *= std::abs(z - zeros_(i)) / std::abs(z - poles(i));
    for (Eigen::Index i = zeros_.size(); i < poles.size(); ++i) g /= std::abs(z - poles(i));  // cancelled zeros
    return g;
  }

  /// H∞,F, H−,F and J of the design with these closed-loop poles. Unstable
  /// poles (|λ| ≥ 1 − circle_tolerance) give H∞,F = +∞ with status Unstable. Throws sfd::Error
  /// for a wrong number of poles.
  PerformanceIndex evaluate(const Eigen::VectorXcd& poles) {
    if (poles.size() != order_)
      detail::raise("poles", "expected ", order_, " closed-loop poles, got ", poles.size());
    PerformanceIndex p;
    if (poles.size() > 0 && !strictly_stable(poles.cwiseAbs().maxCoeff())) {
      p.hinf.value = p.J = std::numeric_limits<double>::infinity();
      p.hinf.status = ExtremumStatus::Unstable;
      return p;
    }
    const auto critical = Poles::of(poles).frequencies(T_);
    p.hinf = band_extremum([&](double w) { return filter_gain(poles, w) * gd_.frobenius_norm(w); }, band_d_, +1,
                           critical, detail::uniform_points(band_d_, T_));
    p.hminus = band_extremum([&](double w) { return filter_gain(poles, w) * gf_.frobenius_norm(w); }, band_f_, -1,
                             critical, detail::uniform_points(band_f_, T_));
    p.J = p.hminus.value > 0 ? p.hinf.value / p.hminus.value : std::numeric_limits<double>::infinity();
    return p;
  }

 private:
  // Poles on the circle that plant_channels cancelled leave R's numerator with
  // them: |R|·‖G‖ = |R without them|·‖φG‖, finite at the pole.
  template <typename Dims>
  PoleSpaceIndex(const PlantChannels& ch, const NominalModel<double, Dims>& model, const MatrixXd& K1,
                 const FrequencyBand& disturbance_band, const FrequencyBand& fault_band, double sample_time)
      : gd_(ch.yd),
        gf_(ch.yf),
        band_d_(disturbance_band),
        band_f_(fault_band),
        T_(sample_time) {
    if (model.C.rows() != 1)
      detail::raise("C", "the pole-space index needs one measured output, the plant has ", model.C.rows());
    disturbance_band.validate(sample_time, "disturbance_band");
    fault_band.validate(sample_time, "fault_band");
    check_fault_band(K1, fault_band, sample_time);
    const Poles plant(model.Al), k1(K1);
    std::vector<std::complex<double>> zeros(plant.values.data(), plant.values.data() + plant.values.size());
    for (auto c : ch.cancelled) {  // the nearest plant pole is the one φ removed
      auto nearest = zeros.begin();
      for (auto it = zeros.begin(); it != zeros.end(); ++it)
        if (std::abs(*it - c) < std::abs(*nearest - c)) nearest = it;
      if (nearest != zeros.end()) zeros.erase(nearest);
    }
    order_ = plant.values.size() + k1.values.size();
    zeros_.resize(Eigen::Index(zeros.size()) + k1.values.size());
    for (std::size_t i = 0; i < zeros.size(); ++i) zeros_(Eigen::Index(i)) = zeros[i];
    zeros_.tail(k1.values.size()) = k1.values;
  }

  FrequencyResponse gd_, gf_;
  FrequencyBand band_d_, band_f_;
  double T_;
  Eigen::VectorXcd zeros_;  ///< R's numerator roots, cancelled circle poles left out
  Eigen::Index order_ = 0;  ///< n + m: the number of closed-loop poles
};

}  // namespace sfd
