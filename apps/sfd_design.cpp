// sfd-design: design the gains of a robust fault-detection observer for a
// sandwich system with backlash (SPEC §4): identify the dominant disturbance
// frequencies, assign them as zeros, optimise the rest, write the gains.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sfd/design/observer_design.hpp"
#include "sfd/error.hpp"
#include "sfd/spectrum.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd/frequency_response.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/svg.hpp"

namespace {

std::atomic<bool> interrupted{false};
extern "C" void on_interrupt(int) { interrupted = true; }

nlohmann::json rows(const sfd::MatrixXd& M) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    j.push_back(row);
  }
  return j;
}

/// What identification saw, for the spectrum plot.
struct Identification {
  std::string observer;
  sfd::Spectrum spectrum;
  std::vector<sfd::SpectralPeak> peaks;
};

/// Dominant frequencies of the fault-free residual of one observer (SPEC §4.2).
std::vector<double> identify(const sfd::app::Config& c, const std::string& observer, int peaks,
                             const sfd::FrequencyBand& fault_band, std::string& used, Identification& seen) {
  sfd::app::Config fault_free = c;
  fault_free.observers.clear();
  for (const auto& o : c.observers)
    if (observer.empty() ? o.gains.K1.rows() == 0 : o.name == observer) {
      fault_free.observers.push_back(o);
      break;
    }
  if (fault_free.observers.empty())
    throw sfd::Error("design.identify_with", observer.empty() ? "no conventional observer (m = 0) in the file to "
                                                                "identify frequencies with; give design.frequencies"
                                                              : "no observer named '" + observer + "'");
  used = fault_free.observers.front().name;
  sfd::app::Scenario none;
  none.name = "fault-free";
  none.faults.resize(c.fault_names.size());
  const auto run = sfd::app::simulate(fault_free, none, c.noise_seed);
  const auto& r = run.observers.front().r;
  std::vector<double> residual(r.data() + c.transient, r.data() + r.rows());
  const auto found = sfd::dominant_frequencies(residual, c.sample_time, peaks, fault_band);
  if (int(found.size()) < peaks)
    throw sfd::Error("design.peaks", "the residual of '" + used + "' shows only " + std::to_string(found.size()) +
                                         " peaks outside the fault band, " + std::to_string(peaks) + " asked");
  seen = {used, sfd::amplitude_spectrum(residual, c.sample_time), found};
  std::vector<double> w;
  for (const auto& p : found) w.push_back(p.omega);
  return w;
}

std::string spectrum_svg(const Identification& id, const sfd::FrequencyBand& fault_band) {
  sfd::app::Figure f;
  f.title = "Amplitude spectrum of the fault-free residual of '" + id.observer + "' (Hann window)";
  f.xlabel = "angular frequency [rad/s]";
  double top = 50;
  for (const auto& p : id.peaks) top = std::max(top, 2.5 * p.omega);
  sfd::app::Panel p;
  p.title = "identified peaks are circled";
  p.ylabel = "amplitude  [units of y]";
  sfd::app::Series s{"residual spectrum", {}, {}, "#1f77b4", false};
  for (std::size_t k = 0; k < id.spectrum.omega.size() && id.spectrum.omega[k] <= top; ++k) {
    s.x.push_back(id.spectrum.omega[k]);
    s.y.push_back(id.spectrum.amplitude[k]);
  }
  p.series.push_back(s);
  p.shaded = {{fault_band.low, fault_band.high}};
  p.shaded_label = "fault band (excluded)";
  for (const auto& pk : id.peaks) {
    char label[48];
    std::snprintf(label, sizeof label, "%.4g rad/s", pk.omega);
    p.markers.push_back({pk.omega, pk.amplitude, label});
  }
  f.panels.push_back(p);
  return sfd::app::render_svg(f);
}

/// ‖Gd‖ and ‖Gf‖ over [0, π/T] with the bands and the attained indices marked.
std::string response_svg(const sfd::NominalModel<double, sfd::DynamicDims>& model, const sfd::design::DesignResult& r,
                         const sfd::design::DesignOptions& o, double T) {
  const auto e = sfd::error_dynamics(model, r.gains);
  sfd::FrequencyResponse gd(sfd::disturbance_channel(e), T), gf(sfd::fault_channel(e), T);
  sfd::app::Series d{"||Gd||_F", {}, {}, "#1f77b4", false}, fa{"||Gf||_F", {}, {}, "#2ca02c", true};
  double peak = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double w = sfd::pi / T * i / 2000;
    d.x.push_back(w);
    fa.x.push_back(w);
    d.y.push_back(gd.frobenius_norm(w));
    fa.y.push_back(gf.frobenius_norm(w));
    peak = std::max({peak, d.y.back(), fa.y.back()});
  }
  for (auto* s : {&d, &fa})  // the assigned zeros would stretch a log axis over many decades
    for (double& v : s->y) v = std::max(v, 1e-6 * peak);
  sfd::app::Figure f;
  f.title = "Frequency response of the designed observer";
  f.xlabel = "angular frequency [rad/s]";
  sfd::app::Panel p;
  char title[200];
  std::snprintf(title, sizeof title, "J = %.6g, J* = %.6g, J/J* = %.7f; rho = %.4f", r.index.J, r.limit.value, r.ratio,
                r.spectral_radius);
  p.title = title;
  p.ylabel = "Frobenius norm (log scale)";
  p.log_y = true;
  p.series = {d, fa};
  p.shaded = {{o.fault_band.low, o.fault_band.high}};
  p.shaded_label = "fault band";
  char a[64], b[64];
  std::snprintf(a, sizeof a, "H-inf,F %.4g", r.index.hinf.value);
  std::snprintf(b, sizeof b, "H-,F %.4g", r.index.hminus.value);
  p.markers = {{r.index.hinf.omega, r.index.hinf.value, a}, {r.index.hminus.omega, r.index.hminus.value, b}};
  f.panels.push_back(p);
  return sfd::app::render_svg(f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Design the gains of a robust fault-detection observer (Zhou & Tan 2015) for the system in CONFIG.",
               "sfd-design"};
  std::string config_path, output = "gains.json", method, header;
  std::optional<int> starts, max_evaluations, peaks;
  std::optional<std::uint64_t> seed;
  std::optional<double> rho_max;
  std::vector<double> fault_band, disturbance_band, frequencies;
  bool quiet = false;
  app.add_option("config", config_path, "system description (JSON)")->required();
  app.add_option("-o,--output", output, "gains file to write (the format sfd-simulate reads)")->capture_default_str();
  app.add_option("--method", method, "pole (default for one output) or gain (the paper's COBYLA over K2, K3, K4)")
      ->check(CLI::IsMember({"pole", "gain"}));
  app.add_option("--starts", starts, "number of seeded starts");
  app.add_option("--seed", seed, "seed of the starts");
  app.add_option("--rho-max", rho_max, "stability margin: rho(A~) <= rho_max, in (0, 1)");
  app.add_option("--fault-band", fault_band, "fault band LOW HIGH [rad/s]")->expected(2);
  app.add_option("--disturbance-band", disturbance_band, "disturbance band LOW HIGH [rad/s]")->expected(2);
  app.add_option("--frequencies", frequencies, "frequencies to assign [rad/s] (skip identification)");
  app.add_option("--peaks", peaks, "number of frequencies to identify");
  app.add_option("--max-evaluations", max_evaluations, "evaluation budget per start");
  app.add_option("--header", header, "also write the design as a C++ header of float arrays for firmware (as sfd-embed)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sfd-design: error: %s (see --help)\n", e.what());
    return 2;
  }

  bool progress_shown = false;
  try {
    const auto config = sfd::app::load_config(config_path);
    const auto& d = config.design;
    const double T = config.sample_time;
    sfd::design::DesignOptions o;
    o.method = (method.empty() ? d.method : method) == "gain" ? sfd::design::DesignMethod::GainSpace
                                                               : sfd::design::DesignMethod::PoleSpace;
    o.starts = starts.value_or(d.starts);
    o.seed = seed.value_or(d.seed);
    o.rho_max = rho_max.value_or(d.rho_max);
    o.max_evaluations = max_evaluations.value_or(d.max_evaluations);
    o.fault_band = fault_band.empty() ? sfd::FrequencyBand{d.fault_low, d.fault_high}
                                      : sfd::FrequencyBand{fault_band[0], fault_band[1]};
    o.disturbance_band = disturbance_band.empty() ? sfd::FrequencyBand{d.disturbance_low, d.disturbance_high}
                                                  : sfd::FrequencyBand{disturbance_band[0], disturbance_band[1]};
    o.fault_band.validate(T, "fault_band");
    std::string source = "given";
    o.frequencies = !frequencies.empty() ? frequencies : d.frequencies;
    std::optional<Identification> seen;
    if (o.frequencies.empty()) {
      std::string used;
      seen.emplace();
      o.frequencies = identify(config, d.identify_with, peaks.value_or(d.peaks), o.fault_band, used, *seen);
      source = "identified from the fault-free residual of '" + used + "'";
    }
    std::signal(SIGINT, on_interrupt);
    o.stop = &interrupted;
    auto last = std::chrono::steady_clock::now();
    o.progress = [&](const sfd::design::DesignProgress& p) {
      const auto now = std::chrono::steady_clock::now();
      if (quiet || p.seconds < 1.0 || now - last < std::chrono::milliseconds(250)) return;
      last = now;
      std::fprintf(stderr, "\rsfd-design: start %d/%d, %d evaluations, best J/J* %.6f, %.1f s ", p.start, p.starts,
                   p.evaluations, p.best_ratio, p.seconds);
      progress_shown = true;
    };
    if (o.disturbance_band.low == 0 && o.disturbance_band.high == 0) o.disturbance_band = sfd::FrequencyBand::full(T);
    const auto r = sfd::design::design_observer(sfd::nominal_model(config.plant), T, o);
    if (progress_shown) std::fprintf(stderr, "\n");

    std::printf("frequencies: ");
    for (std::size_t i = 0; i < r.frequencies.size(); ++i) std::printf("%s%.4f", i ? ", " : "", r.frequencies[i]);
    std::printf(" rad/s (%s)\n", source.c_str());
    std::printf("method: %s-space, %d start(s), seed %llu: %s, %d evaluations, %.3f s\n",
                sfd::design::to_string(r.method), o.starts, static_cast<unsigned long long>(o.seed),
                sfd::design::to_string(r.status), r.evaluations, r.seconds);
    if (!r.message.empty()) std::printf("note: %s\n", r.message.c_str());
    if (r.gains.K1.size() == 0 || r.gains.K4.size() == 0) {
      std::fprintf(stderr, "sfd-design: error: no feasible design (%s)\n", r.message.c_str());
      return 4;
    }
    std::printf("J = %.6f (H-inf,F %.6f at %.4f rad/s, H-,F %.6f at %.4f rad/s), J* = %.6f, J/J* = %.7f\n",
                r.index.J, r.index.hinf.value, r.index.hinf.omega, r.index.hminus.value, r.index.hminus.omega,
                r.limit.value, r.ratio);
    std::printf("rho(A~) = %.6f (rho_max %.6g)\n", r.spectral_radius, o.rho_max);

    nlohmann::json j;
    j["K1"] = rows(r.gains.K1);
    j["K2"] = rows(r.gains.K2);
    j["K3"] = rows(r.gains.K3);
    j["K4"] = rows(r.gains.K4);
    j["assigned_frequencies"] = r.frequencies;
    nlohmann::json poles = nlohmann::json::array();
    for (Eigen::Index i = 0; i < r.poles.size(); ++i) poles.push_back({r.poles(i).real(), r.poles(i).imag()});
    j["design"] = {{"method", sfd::design::to_string(r.method)},
                   {"status", sfd::design::to_string(r.status)},
                   {"J", r.index.J},
                   {"J_star", r.limit.value},
                   {"J_over_J_star", r.ratio},
                   {"H_inf_F", r.index.hinf.value},
                   {"H_inf_F_omega", r.index.hinf.omega},
                   {"H_minus_F", r.index.hminus.value},
                   {"H_minus_F_omega", r.index.hminus.omega},
                   {"fault_band", {o.fault_band.low, o.fault_band.high}},
                   {"disturbance_band", {o.disturbance_band.low, o.disturbance_band.high}},
                   {"rho", r.spectral_radius},
                   {"rho_max", o.rho_max},
                   {"poles", poles},
                   {"evaluations", r.evaluations},
                   {"seconds", r.seconds},
                   {"seed", o.seed},
                   {"starts", o.starts}};
    sfd::app::write_file_atomically(output, j.dump(2) + "\n");
    std::printf("gains: %s\n", output.c_str());
    if (!header.empty()) {
      sfd::app::EmbeddedHeaderOptions h;
      h.origin = "Designed by sfd-design from " + config_path + " (" + sfd::design::to_string(r.method) +
                 "-space, J/J* = " + std::to_string(r.ratio) + ").";
      sfd::app::write_file_atomically(header, sfd::app::embedded_observer_header(config.plant, T, r.gains, h));
      std::printf("header: %s\n", header.c_str());
    }
    std::string stem = output;
    if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0) stem.resize(stem.size() - 5);
    const auto model = sfd::nominal_model(config.plant);
    sfd::app::write_file_atomically(stem + ".response.svg", response_svg(model, r, o, T));
    std::printf("plots: %s.response.svg", stem.c_str());
    if (seen) {
      sfd::app::write_file_atomically(stem + ".spectrum.svg", spectrum_svg(*seen, o.fault_band));
      std::printf(", %s.spectrum.svg", stem.c_str());
    }
    std::printf("\n");
    return r.status == sfd::design::DesignStatus::ForcedStop ? 130 : 0;
  } catch (const sfd::Error& e) {
    if (progress_shown) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "sfd-design: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    if (progress_shown) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "sfd-design: error: %s\n", e.what());
    return 3;
  }
}
