// sfd-analyze: the certified indices, stability and error dynamics of one
// observer — from the configuration or from a gains file — as text and JSON.

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sfd/error.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
#include "sfd/stability.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

namespace {

/// The bands: the command line's, else the gains file's design record, else the configuration's.
sfd::FrequencyBand band(const std::vector<double>& given, const nlohmann::json* record, const char* key,
                        sfd::FrequencyBand fallback, std::string& from) {
  if (!given.empty()) {
    from = "the command line";
    return {given[0], given[1]};
  }
  if (record && record->contains(key)) {
    const auto& b = (*record)[key];
    if (!b.is_array() || b.size() != 2 || !b[0].is_number() || !b[1].is_number())
      throw sfd::Error(std::string("design.") + key, "in the gains file must be [low, high] in rad/s");
    from = "the gains file";
    return {b[0].get<double>(), b[1].get<double>()};
  }
  from = "the configuration";
  return fallback;
}

std::string describe(const sfd::BandExtremum& e) {
  char line[160];
  if (e.status == sfd::ExtremumStatus::Unstable) return "not defined (rho(A~) >= 1: unstable)";
  std::snprintf(line, sizeof line, "%.9g at %.4f rad/s (%s)", e.value, e.omega,
                e.certified ? "certified" : "NOT certified: the level-set test failed");
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::AnalyzeArguments a;
  const auto parsed = sfd::app::parse_analyze_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers();
  try {
    if (a.summary_json == "-") sfd::app::keep_stdout_for_data();
    for (const auto& input : {a.config, a.gains})
      if (!a.summary_json.empty() && !input.empty()) sfd::app::check_not_input(a.summary_json, input, "--summary-json");
    if (!a.summary_json.empty()) sfd::app::check_writable(a.summary_json);
    auto config = sfd::app::load_config(a.config);
    const double T = config.sample_time;
    std::string name = a.observer;
    nlohmann::json record;
    if (!a.gains.empty()) {
      name = sfd::app::name_from_file(a.gains);
      sfd::app::add_observer_from_file(config, name, a.gains);
      std::ifstream in(a.gains);
      std::ostringstream text;
      text << in.rdbuf();
      const auto j = nlohmann::json::parse(text.str());  // loaded and checked above
      if (j.contains("design") && j["design"].is_object()) record = j["design"];
    }
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-analyze: %s\n", note.c_str());
    const sfd::app::ObserverSpec* chosen = nullptr;
    for (const auto& o : config.observers)
      if (name.empty() || o.name == name) {
        chosen = &o;
        break;
      }
    if (!chosen) throw sfd::Error("--observer", "no observer named '" + name + "' in " + a.config);
    std::string fault_from, disturbance_from;
    const sfd::FrequencyBand fault =
        band(a.fault_band, record.is_null() ? nullptr : &record, "fault_band",
             config.design.fault_band, fault_from);
    const sfd::FrequencyBand disturbance =
        band(a.disturbance_band, record.is_null() ? nullptr : &record, "disturbance_band",
             config.design.disturbance_band, disturbance_from);
    fault.validate(T, "fault_band");
    disturbance.validate(T, "disturbance_band");

    const auto model = sfd::nominal_model(config.plant);
    const auto e = sfd::error_dynamics(model, chosen->gains);
    const sfd::Poles poles(e.A);
    sfd::check_fault_band(chosen->gains.K1, fault, T);  // an assigned zero in the fault band: H-,F = 0
    const auto index = sfd::performance_index(e, disturbance, fault, T, poles);
    const auto limit = sfd::design_limit(model, fault, T);
    const std::string no_bound = sfd::bound_missing(model.C.rows(), disturbance, fault);
    const double ratio = sfd::bound_ratio(index, limit, no_bound);

    std::printf("observer %s: n = %lld, m = %lld, p = %lld; error dynamics of %lld states\n", chosen->name.c_str(),
                static_cast<long long>(model.Al.rows()), static_cast<long long>(chosen->gains.K1.rows()),
                static_cast<long long>(model.C.rows()), static_cast<long long>(e.A.rows()));
    std::printf("bands: fault [%g, %g] rad/s (from %s), disturbance [%g, %g] rad/s (from %s)\n", fault.low,
                fault.high, fault_from.c_str(), disturbance.low, disturbance.high, disturbance_from.c_str());
    std::printf("H-inf,F = %s\nH-,F    = %s\n", describe(index.hinf).c_str(), describe(index.hminus).c_str());
    // An unstable observer has no index: J (and J/J*) would be inf or inf/inf.
    const bool defined = std::isfinite(index.J);
    char J[64] = "not defined (rho(A~) >= 1: unstable)";
    if (defined) std::snprintf(J, sizeof J, "%.9g", index.J);
    if (no_bound.empty() && defined)
      std::printf("J = %s, J* = %s, J/J* = %.9f\n", J, describe(limit).c_str(), ratio);
    else if (no_bound.empty())
      std::printf("J = %s, J* = %s\n", J, describe(limit).c_str());
    else
      std::printf("J = %s; no bound J* (%s)\n", J, no_bound.c_str());
    std::printf(poles.spectral_radius < 1e6 ? "rho(A~) = %.9f%s; poles:" : "rho(A~) = %.9g%s; poles:", poles.spectral_radius,
                sfd::strictly_stable(poles.spectral_radius) ? "" : " (NOT stable)");
    for (Eigen::Index i = 0; i < poles.values.size(); ++i) {
      const auto l = poles.values(i);
      if (l.imag() < 0) continue;
      if (l.imag() == 0) std::printf(" %.6g", l.real());
      else std::printf(" %.6g±%.6gj", l.real(), l.imag());
    }
    std::printf("\n");

    if (!a.summary_json.empty()) {
      nlohmann::json poles_j = nlohmann::json::array();
      for (Eigen::Index i = 0; i < poles.values.size(); ++i) poles_j.push_back({poles.values(i).real(), poles.values(i).imag()});
      nlohmann::json j = sfd::app::summary_head("sfd-analyze");
      j.update({{"observer", chosen->name},
                          {"fault_band", {fault.low, fault.high}},
                          {"disturbance_band", {disturbance.low, disturbance.high}},
                          {"H_inf_F", sfd::app::extremum_record(index.hinf)},
                          {"H_minus_F", sfd::app::extremum_record(index.hminus)},
                          {"J", std::isfinite(index.J) ? nlohmann::json(index.J) : nlohmann::json()},
                          {"J_star", sfd::app::extremum_record(limit)},
                          {"J_star_bound", no_bound.empty() ? nlohmann::json(true) : nlohmann::json(no_bound)},
                          {"J_over_J_star", no_bound.empty() && defined ? nlohmann::json(ratio) : nlohmann::json()},
                          {"rho", poles.spectral_radius},
                          {"poles", poles_j},
                          {"error_dynamics", sfd::app::error_dynamics_record(e, T)}});
      sfd::app::write_output(a.summary_json, j.dump(2) + "\n");
      if (a.summary_json != "-") std::printf("summary: %s\n", a.summary_json.c_str());
    }
    return status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    std::fputs(sfd::app::error_line("sfd-analyze", e.what()).c_str(), stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-analyze", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
