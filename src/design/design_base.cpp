#include "sfd/design/design_base.hpp"

#include <cmath>

#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
#include "sfd/stability.hpp"

namespace sfd::design {

namespace {

std::vector<std::string> design_warnings(const PerformanceIndex& index, double rho, double rho_max,
                                         const FrequencyBand& disturbance_band, const FrequencyBand& fault_band) {
  using sfd::detail::text;
  std::vector<std::string> w;
  if (fault_band.low < disturbance_band.low || fault_band.high > disturbance_band.high)
    w.push_back(text("the disturbance band [", disturbance_band.low, ", ", disturbance_band.high,
                     "] rad/s does not cover the fault band [", fault_band.low, ", ", fault_band.high,
                     "] rad/s: disturbances at the faults' frequencies are not counted, so a small J promises "
                     "nothing about false alarms"));
  if (rho >= 1 - 1e-3)
    w.push_back(text("rho(A~) = ", rho, " is within 1e-3 of 1: the residual rings for about ",
                     std::lround(1 / (1 - rho)), " samples after every change, and alarms outlast faults"));
  else if (rho >= rho_max - 1e-3)
    w.push_back(text("rho(A~) = ", rho, " is at the margin rho_max = ", rho_max,
                     ": the search pressed against it; a larger rho_max may lower J, at a slower residual"));
  for (const auto* e : {&index.hinf, &index.hminus})
    if (!e->certified && e->status == ExtremumStatus::Converged)
      w.push_back(text(e == &index.hinf ? "H-inf,F" : "H-,F",
                       " could not be certified by the level-set test; the value shown is a sweep's"));
  return w;
}

}  // namespace

FrequencyBand validate(const SearchOptions& o, double T) {
  check_rho_max(o.rho_max);
  if (o.starts < 1) sfd::detail::raise("starts", "must be >= 1, got ", o.starts);
  if (o.max_evaluations < 1) sfd::detail::raise("max_evaluations", "must be >= 1, got ", o.max_evaluations);
  if (o.frequencies.empty()) sfd::detail::raise("frequencies", "no frequency to assign (give at least one)");
  const FrequencyBand dband = o.disturbance_band.value_or(FrequencyBand::full(T));
  dband.validate(T, "disturbance_band");
  o.fault_band.validate(T, "fault_band");
  return dband;
}

void certify(DesignReport& report, const DynamicModel& model, const FrequencyBand& disturbance_band,
             const FrequencyBand& fault_band, double sample_time, double rho_max, const BandExtremum& limit) {
  const auto e = error_dynamics(model, report.gains);
  const Poles poles(e.A);
  report.poles = poles.values;
  report.spectral_radius = poles.spectral_radius;
  report.index = performance_index(e, disturbance_band, fault_band, sample_time, poles);
  report.limit = limit;
  report.no_bound = bound_missing(model.C.rows(), disturbance_band, fault_band);
  report.ratio = bound_ratio(report.index, report.limit, report.no_bound);
  report.warnings = design_warnings(report.index, report.spectral_radius, rho_max, disturbance_band, fault_band);
}

}  // namespace sfd::design
