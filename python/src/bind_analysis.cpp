// The linear analysis and the residual evaluation: model, error dynamics,
// certified indices, residuals of recorded signals, alarms and thresholds.

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <vector>

#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "objects.hpp"
#include "sfd/batch_residual.hpp"
#include "sfd/frequency_response.hpp"
#include "sfd/observer.hpp"
#include "sfd/spectrum.hpp"
#include "sfd/threshold.hpp"

namespace sfd::python {

namespace {

sfd::StateSpace<double> system_from(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                    const Eigen::MatrixXd& D, double dt) {
  sfd::StateSpace<double> s{A, B, C, D, dt};
  s.validate();
  return s;
}

void fill_residuals(const DynamicModel& m, const DynamicGains& g, const double* ud, const double* yd, std::size_t nu, std::size_t p,
                    std::size_t samples, double* out, Eigen::VectorXd& state);

/// H∞,F (sign +1) or H−,F (sign −1) of (A, B, C, D) over [low, high], certified.
template <int Sign>
nb::dict band_extremum_of(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                          const Eigen::MatrixXd& D, double low, double high, double dt) {
  const auto s = system_from(A, B, C, D, dt);
  const sfd::FrequencyBand band{low, high};
  band.validate(dt, "band");
  sfd::BandExtremum e;
  {
    nb::gil_scoped_release unlocked;
    e = Sign > 0 ? sfd::hinf_f(s, band) : sfd::hminus_f(s, band);
  }
  return to_dict(e);
}

/// r(k) of the observer on recorded u (nu, samples) and y (p, samples), as (p, samples),
/// from the observer state w = [x̂; z] (n + m entries), which is left at its value after the last sample.
Array2 residuals(const nb::dict& model, const nb::dict& gains, const SignalView& u, const SignalView& y,
                 Eigen::VectorXd& state) {
  const DynamicModel m = model_from(model);
  const DynamicGains g = gains_from(gains);
  sfd::detail::raise_if(sfd::DynamicObserver<>::check(m.Al, m.B, m.C, g));
  const std::size_t nu = u.shape(0), p = y.shape(0), samples = u.shape(1);
  if (nu != std::size_t(m.B.cols()))
    throw sfd::Error("u", "has " + std::to_string(nu) + " input channel(s), the model " + std::to_string(m.B.cols()));
  if (p != std::size_t(m.C.rows()))
    throw sfd::Error("y", "has " + std::to_string(p) + " output channel(s), the model " + std::to_string(m.C.rows()));
  if (y.shape(1) != samples)
    throw sfd::Error("y", "has " + std::to_string(y.shape(1)) + " samples, u has " + std::to_string(samples));
  if (state.size() != m.Al.rows() + g.K1.rows())
    throw sfd::Error("x0", "has " + std::to_string(state.size()) + " entries, the observer has " +
                               std::to_string(m.Al.rows() + g.K1.rows()) + " states (n + m)");
  if (!state.allFinite()) throw sfd::Error("x0", "must be finite");
  double* out = nullptr;
  Array2 r = new_array(p, samples, out);
  const double* ud = u.data();
  const double* yd = y.data();
  {
    nb::gil_scoped_release unlocked;
    fill_residuals(m, g, ud, yd, nu, p, samples, out, state);
  }
  return r;
}

/// The loop of residuals(), without the GIL: no Python object is touched here.
void fill_residuals(const DynamicModel& m, const DynamicGains& g, const double* ud, const double* yd, std::size_t nu, std::size_t p,
                    std::size_t samples, double* out, Eigen::VectorXd& state) {
  if (p == 1) {
    // One output: the batch recursion (fixed sizes) on w = [x̂; z], B u(k) a block at a time.
    const auto kernel = sfd::residual_kernel(m.Al, m.C, g);
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    constexpr std::size_t block = 4096;
    Eigen::MatrixXd Bu;
    for (std::size_t at = 0; at < samples; at += block) {
      const auto len = Eigen::Index(std::min(block, samples - at));
      Eigen::Map<const RowMajor, 0, Eigen::OuterStride<>> U(ud + at, Eigen::Index(nu), len,
                                                            Eigen::OuterStride<>(Eigen::Index(samples)));
      Bu.noalias() = m.B * U;
      sfd::residuals(kernel, Bu, Eigen::Map<const Eigen::VectorXd>(yd + at, len),
                     Eigen::Map<Eigen::VectorXd>(out + at, len), state);
    }
    return;
  }
  sfd::DynamicObserver<> obs(m.Al, m.B, m.C, g);
  const Eigen::Index n = m.Al.rows();
  obs.set_state(state.head(n), state.tail(state.size() - n));
  Eigen::VectorXd uk = Eigen::VectorXd::Zero(Eigen::Index(nu)), yk = Eigen::VectorXd::Zero(Eigen::Index(p));
  for (std::size_t k = 0; k < samples; ++k) {
    for (std::size_t j = 0; j < nu; ++j) uk(Eigen::Index(j)) = ud[j * samples + k];
    for (std::size_t j = 0; j < p; ++j) yk(Eigen::Index(j)) = yd[j * samples + k];
    const auto& rk = obs.step(uk, yk);
    for (std::size_t j = 0; j < p; ++j) out[j * samples + k] = rk(Eigen::Index(j));
  }
  state << obs.state_estimate(), obs.internal_state();
}

nb::dict evaluate_alarms(const SeriesView& norm, const nb::ndarray<const bool, nb::ndim<2>, nb::c_contig>& active,
                         double threshold, std::size_t transient, std::size_t consecutive, std::size_t recovery) {
  const std::size_t samples = norm.shape(0), channels = active.shape(0);
  if (active.shape(1) != samples)
    throw sfd::Error("fault_active", "has " + std::to_string(active.shape(1)) + " samples, the residual " +
                                         std::to_string(samples));
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw sfd::Error("threshold", "must be finite and >= 0, got " + std::to_string(threshold));
  sfd::AlarmEvaluator eval(channels, transient, consecutive, recovery);
  std::vector<bool> at(channels);
  for (std::size_t k = 0; k < samples; ++k) {
    for (std::size_t j = 0; j < channels; ++j) at[j] = active.data()[j * samples + k];
    eval.add(norm.data()[k] > threshold, at);
  }
  nb::dict d;
  d["rates"] = to_dict(eval.rates());
  d["channel_missed"] = eval.channel_missed();
  nb::list events;
  for (const auto& e : eval.events()) events.append(to_dict(e));
  d["events"] = events;
  return d;
}

double threshold(const SeriesView& fault_free, const std::string& rule, double value) {
  sfd::ThresholdRule r;
  if (rule == "fixed") r.kind = sfd::ThresholdRule::Kind::Fixed;
  else if (rule == "false_rate") r.kind = sfd::ThresholdRule::Kind::FalseRate;
  else if (rule == "max_factor") r.kind = sfd::ThresholdRule::Kind::PeakFactor;
  else throw sfd::Error("rule", "'" + rule + "' is none of fixed, false_rate, max_factor");
  r.value = value;
  sfd::ThresholdCalibration c(r, fault_free.shape(0));
  for (std::size_t k = 0; k < fault_free.shape(0); ++k) c.add(fault_free.data()[k]);
  return c.threshold();
}

/// G(e^{jωT}) at every ω, shape (outputs, inputs, frequencies).
nb::ndarray<nb::numpy, std::complex<double>, nb::ndim<3>> frequency_response(
    const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
    const SeriesView& omega, double dt) {
  sfd::FrequencyResponse fr(system_from(A, B, C, D, dt));
  const std::size_t ne = std::size_t(C.rows()), nw = std::size_t(B.cols()), nk = omega.shape(0);
  auto* data = new std::complex<double>[ne * nw * nk > 0 ? ne * nw * nk : 1];
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<std::complex<double>*>(p); });
  for (std::size_t k = 0; k < nk; ++k) {
    const auto G = fr.response(omega.data()[k]);
    for (std::size_t i = 0; i < ne; ++i)
      for (std::size_t j = 0; j < nw; ++j) data[(i * nw + j) * nk + k] = G(Eigen::Index(i), Eigen::Index(j));
  }
  return nb::ndarray<nb::numpy, std::complex<double>, nb::ndim<3>>(data, {ne, nw, nk}, owner);
}

}  // namespace

void bind_analysis(nb::module_& m) {
  m.def("nominal_model", [](const nb::dict& plant) { return to_dict(sfd::nominal_model(plant_from(plant))); });
  m.def("check_plant", [](const nb::dict& plant) { plant_from(plant); });
  m.def("check_nonlinearity", [](const std::string& config) {  // returns the suggested mu_l
    const auto j = nlohmann::json::parse(config);  // written by sfd/models.py: an object with a "type"
    return app::nonlinearity(j, j.at("type").get<std::string>()).suggested_mu_l();
  });
  m.def("error_dynamics", [](const nb::dict& model, const nb::dict& gains) {
    return to_dict(sfd::error_dynamics(model_from(model), gains_from(gains)));
  });
  m.def("hinf_f", &band_extremum_of<+1>);
  m.def("hminus_f", &band_extremum_of<-1>);
  m.def("performance_index", [](const nb::dict& model, const nb::dict& gains, double dlow, double dhigh, double flow,
                                double fhigh, double dt) {
    const DynamicModel mo = model_from(model);
    const DynamicGains g = gains_from(gains);
    const sfd::FrequencyBand d{dlow, dhigh}, f{flow, fhigh};
    d.validate(dt, "disturbance_band");
    sfd::PerformanceIndex p;
    {
      nb::gil_scoped_release unlocked;
      p = sfd::performance_index(mo, g, d, f, dt);
    }
    nb::dict out = to_dict(p);
    out["bound_missing"] = sfd::bound_missing(mo.C.rows(), d, f);
    return out;
  });
  m.def("design_limit", [](const nb::dict& model, double flow, double fhigh, double dt) {
    const DynamicModel mo = model_from(model);
    const sfd::FrequencyBand f{flow, fhigh};
    sfd::BandExtremum e;
    {
      nb::gil_scoped_release unlocked;
      e = sfd::design_limit(mo, f, dt);
    }
    return to_dict(e);
  });
  m.def("residuals", [](const nb::dict& model, const nb::dict& gains, const SignalView& u, const SignalView& y,
                        Eigen::VectorXd state) {
    Array2 r = residuals(model, gains, u, y, state);
    return nb::make_tuple(r, state);
  });
  m.def("frequency_response", &frequency_response);
  m.def("dominant_frequencies", [](const SeriesView& x, double dt, int peaks, const nb::object& exclude) {
    std::optional<sfd::FrequencyBand> band;
    if (!exclude.is_none()) {
      const auto b = nb::cast<std::pair<double, double>>(exclude);
      band = sfd::FrequencyBand{b.first, b.second};
    }
    std::vector<std::pair<double, double>> out;
    for (const auto& p : sfd::dominant_frequencies(to_vector(x), dt, peaks, band)) out.emplace_back(p.omega, p.amplitude);
    return out;
  }, nb::arg("x"), nb::arg("dt"), nb::arg("peaks"), nb::arg("exclude").none());
  m.def("evaluate_alarms", &evaluate_alarms);
  m.def("threshold", &threshold);
}

}  // namespace sfd::python
