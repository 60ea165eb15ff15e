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

#include <nlohmann/json.hpp>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/error.hpp"
#include "sfd/spectrum.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/monte_carlo.hpp"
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

/// The half-widths of the random disturbances, if each one only reaches y (a
/// uniform signal whose column of E is zero), scaled by its column of Dd (one
/// output), and switches them in `c` to their mean. Nothing if a random one
/// drives the plant: its effect then passes the backlash and has no closed form.
std::optional<std::vector<double>> output_noise_only(sfd::app::Config& c) {
  std::vector<double> halfwidths;
  for (Eigen::Index j = 0; j < Eigen::Index(c.disturbances.size()); ++j) {
    auto& s = c.disturbances[std::size_t(j)].signal;
    if (s.kind != sfd::app::Signal::Kind::Uniform) continue;
    if (c.plant.E.col(j).cwiseAbs().maxCoeff() > 0) return std::nullopt;
    halfwidths.push_back(std::abs(c.plant.Dd(0, j)) * (s.high - s.low) / 2);
    s.kind = sfd::app::Signal::Kind::Constant;
    s.value = (s.low + s.high) / 2;
  }
  return halfwidths;
}

/// Training records: every scenario of the file, once per seed, or once without
/// its output noise, which the rates then average over (no seed; `c` has that
/// noise switched off already, by output_noise_only). A scenario
/// with a target false rate gets a fault-free run of the same seed (or noise)
/// to set r_t on, as sfd-simulate sets it from fault-free runs.
std::vector<sfd::design::DetectionRecord> training_records(const sfd::app::Config& c,
                                                           const std::vector<std::uint64_t>& seeds,
                                                           const std::optional<std::vector<double>>& expected_over) {
  std::vector<sfd::design::DetectionRecord> records;
  sfd::app::Config plant_only = c;
  plant_only.observers.clear();
  const std::vector<std::uint64_t> runs = expected_over ? std::vector<std::uint64_t>{c.noise_seed} : seeds;
  for (const auto& sc : c.scenarios) {
    if (sc.rule.kind == sfd::app::ThresholdRule::Kind::PeakFactor)
      throw sfd::Error("scenarios." + sc.name + ".threshold",
                       "the detection objective needs a fixed threshold r_t or a false_rate in every scenario");
    auto record = [&](const sfd::app::Scenario& s, std::uint64_t seed) {
      const auto run = sfd::app::simulate(plant_only, s, seed);
      sfd::design::DetectionRecord r;
      r.u = run.u;
      r.y = run.y.col(0);
      r.faulty.assign(run.fault_active.begin(), run.fault_active.end());
      r.threshold = sc.threshold;
      r.transient = c.transient;
      r.label = expected_over ? sc.name : sc.name + " seed " + std::to_string(seed);
      if (expected_over) r.output_noise = *expected_over;
      return r;
    };
    sfd::app::Scenario plain = sc;
    plain.rule = {};  // a fixed rule: the simulation runs no calibration of its own
    sfd::app::Scenario fault_free = plain;
    for (auto& f : fault_free.faults) f.clear();
    for (auto seed : runs) {
      auto r = record(plain, seed);
      if (sc.rule.kind == sfd::app::ThresholdRule::Kind::FalseRate) {
        r.false_rate = sc.rule.value;
        r.calibration.push_back(record(fault_free, seed));
      }
      records.push_back(std::move(r));
    }
  }
  return records;
}

/// The scenario with every fault segment moved by `shift` samples (cut at the end).
sfd::app::Scenario shifted(const sfd::app::Scenario& sc, int shift, int samples) {
  sfd::app::Scenario out = sc;
  out.name = sc.name + "+" + std::to_string(shift);
  out.references.clear();
  for (auto& channel : out.faults) {
    std::vector<sfd::app::FaultSegment> kept;
    for (auto seg : channel) {
      seg.from += shift;
      seg.to = std::min(seg.to + shift, samples - 1);
      if (seg.from < samples) kept.push_back(seg);
    }
    channel = kept;
  }
  return out;
}

/// Mean rates and confirmed delays over the evaluation seeds, one line per
/// observer; adds each observer's missed + false to `sums` (by observer order).
void print_evaluation(const sfd::app::Config& c, const sfd::app::Scenario& sc, const std::vector<std::uint64_t>& seeds,
                      bool random_phases, const char* what, std::vector<double>& sums) {
  sfd::app::MonteCarloOptions mo;
  mo.seeds = seeds;
  mo.random_phases = random_phases;
  const auto st = sfd::app::monte_carlo(c, sc, mo);
  std::printf("  %s %s:\n    %-14s %8s %8s", what, sc.name.c_str(), "observer", "missed", "false");
  for (const auto& e : st.front().events) std::printf(" %14s", e.c_str());
  std::printf("\n");
  sums.resize(st.size());
  for (std::size_t i = 0; i < st.size(); ++i) {
    const auto& o = st[i];
    sums[i] += o.missed.mean + o.false_alarms.mean;
    std::printf("    %-14s %7.2f%% %7.2f%%", o.name.c_str(), o.missed.mean, o.false_alarms.mean);
    for (std::size_t e = 0; e < o.events.size(); ++e) {
      char d[32];
      if (o.unconfirmed[e] == seeds.size()) std::snprintf(d, sizeof d, "-");
      else if (o.unconfirmed[e] > 0) std::snprintf(d, sizeof d, "%.1f (%zu -)", o.confirmed[e].mean, o.unconfirmed[e]);
      else std::snprintf(d, sizeof d, "%.1f", o.confirmed[e].mean);
      std::printf(" %14s", d);
    }
    std::printf("\n");
  }
}

std::string seed_list(const std::vector<std::uint64_t>& seeds) {
  std::string s;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    // Runs of consecutive seeds as a..b.
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    s += (s.empty() ? "" : ", ") + std::to_string(seeds[i]) + (j > i ? ".." + std::to_string(seeds[j]) : "");
    i = j;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::DesignArguments a;
  const auto parsed = sfd::app::parse_design_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }

  bool progress_shown = false;
  try {
    const auto config = sfd::app::load_config(a.config);
    const auto& d = config.design;
    const double T = config.sample_time;
    sfd::design::DesignOptions o;
    o.method = (a.method.empty() ? d.method : a.method) == "gain" ? sfd::design::DesignMethod::GainSpace
                                                               : sfd::design::DesignMethod::PoleSpace;
    o.starts = a.starts.value_or(d.starts);
    o.seed = a.seed.value_or(d.seed);
    o.rho_max = a.rho_max.value_or(d.rho_max);
    o.max_evaluations = a.max_evaluations.value_or(d.max_evaluations);
    o.fault_band = a.fault_band.empty() ? sfd::FrequencyBand{d.fault_low, d.fault_high}
                                        : sfd::FrequencyBand{a.fault_band[0], a.fault_band[1]};
    o.disturbance_band = a.disturbance_band.empty() ? sfd::FrequencyBand{d.disturbance_low, d.disturbance_high}
                                                    : sfd::FrequencyBand{a.disturbance_band[0],
                                                                         a.disturbance_band[1]};
    o.fault_band.validate(T, "fault_band");
    std::string source = "given";
    o.frequencies = !a.frequencies.empty() ? a.frequencies : d.frequencies;
    std::optional<Identification> seen;
    if (o.frequencies.empty()) {
      std::string used;
      seen.emplace();
      o.frequencies = identify(config, d.identify_with, a.peaks.value_or(d.peaks), o.fault_band, used, *seen);
      source = "identified from the fault-free residual of '" + used + "'";
    }
    std::signal(SIGINT, on_interrupt);
    o.stop = &interrupted;
    auto last = std::chrono::steady_clock::now();
    o.progress = [&](const sfd::design::DesignProgress& p) {
      const auto now = std::chrono::steady_clock::now();
      if (a.quiet || p.seconds < 1.0 || now - last < std::chrono::milliseconds(250)) return;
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

    const auto model = sfd::nominal_model(config.plant);
    sfd::design::DesignResult shown = r;  // what is written and plotted
    nlohmann::json detection_record;
    const bool stopped_early = r.status == sfd::design::DesignStatus::ForcedStop;
    if (a.objective == "detection" && stopped_early)
      std::printf("note: interrupted before the detection design; writing the J design found so far\n");
    if (a.objective == "detection" && !stopped_early) {
      sfd::app::Config noise_free = config;  // for expected training: output noise at its mean
      auto expected_over = a.train_noise == "expected" ? output_noise_only(noise_free) : std::nullopt;
      if (a.train_noise == "expected" && !expected_over) {
        std::printf("note: a random disturbance drives the plant, so training uses noise seeds %s instead of the "
                    "expectation over output noise\n",
                    seed_list(a.train_seeds).c_str());
        sfd::app::check_disjoint_seeds(a.train_seeds, a.eval_seeds);
      }
      const std::vector<std::uint64_t> train_seeds = expected_over ? std::vector<std::uint64_t>{} : a.train_seeds;
      const auto records = training_records(expected_over ? noise_free : config, train_seeds, expected_over);
      sfd::design::DetectionOptions dopt;
      dopt.frequencies = r.frequencies;
      dopt.rho_max = o.rho_max;
      dopt.starts = o.starts;
      dopt.seed = o.seed;
      dopt.max_evaluations = o.max_evaluations;
      dopt.fault_band = o.fault_band;
      dopt.disturbance_band = o.disturbance_band;
      dopt.free_zero_pairs = a.free_zero_pairs;
      dopt.stop = &interrupted;
      const auto t0 = std::chrono::steady_clock::now();
      auto last_shown = t0;
      dopt.progress = [&](const sfd::design::DetectionProgress& p) {
        const auto now = std::chrono::steady_clock::now();
        if (a.quiet || now - t0 < std::chrono::seconds(1) || now - last_shown < std::chrono::milliseconds(250)) return;
        last_shown = now;
        std::fprintf(stderr, "\rsfd-design: detection: %d/%d starts done, %d evaluations, best %.3f, %.1f s ",
                     p.starts_done, p.starts, p.evaluations, p.best, p.seconds);
        progress_shown = true;
      };
      const auto det = sfd::design::design_for_detection(model, T, records, dopt);
      if (progress_shown) std::fprintf(stderr, "\n");
      progress_shown = false;
      std::string training = std::to_string(records.size()) + " training runs (" +
                             std::to_string(config.scenarios.size()) + " scenarios x ";
      if (expected_over && expected_over->empty()) {
        training += "no seed: no random disturbance)";
      } else if (expected_over) {
        training += "no seed: rates expected over the output noise, half-width";
        for (std::size_t i = 0; i < expected_over->size(); ++i) {
          char w[32];
          std::snprintf(w, sizeof w, "%s %.4g", i ? "," : "", (*expected_over)[i]);
          training += w;
        }
        training += ")";
      } else {
        training += "seeds " + seed_list(train_seeds) + ")";
      }
      std::printf("detection objective: %s, %d start(s): %s, %d evaluations, %.1f s\n", training.c_str(), dopt.starts,
                  sfd::design::to_string(det.status), det.evaluations, det.seconds);
      if (det.gains.K4.size() == 0 && det.status == sfd::design::DesignStatus::ForcedStop) {
        std::printf("note: interrupted before a detection start finished; writing the J design\n");
        shown.status = det.status;
      } else if (det.gains.K4.size() == 0) {
        std::fprintf(stderr, "sfd-design: error: no detection design (%s)\n", det.message.c_str());
        return 4;
      } else {
        std::printf("  training: missed + false, mean over runs = %.3f points;", det.objective);
        for (std::size_t i = 0; i < det.training.size(); ++i)
          std::printf("%s %s %.2f%%/%.2f%%", i ? "," : "", records[i].label.c_str(), 100 * det.training[i].missed,
                      100 * det.training[i].false_alarms);
        const char* separator = "; at the target false rate, r_t:";
        for (std::size_t i = 0; i < det.training.size(); ++i)
          if (records[i].false_rate) {
            std::printf("%s %s %.5g", separator, records[i].label.c_str(), det.training[i].threshold);
            separator = ",";
          }
        std::printf("\n  notches:");
        for (std::size_t i = 0; i < det.notch_frequencies.size(); ++i)
          std::printf(" %.4f rad/s radius %.5f;", det.notch_frequencies[i], det.notch_radii[i]);
        std::printf(" J/J* = %.5f, rho(A~) = %.6f\n", det.ratio, det.spectral_radius);

        sfd::app::Config eval = config;
        eval.observers.push_back({"J-optimal", r.gains});
        eval.observers.push_back({"detection", det.gains});
        std::printf("evaluation on seeds %s (training used %s); "
                    "delays: mean samples to the first of 5 alarms in a row\n",
                    seed_list(a.eval_seeds).c_str(),
                    expected_over ? "no seed" : seed_list(train_seeds).c_str());
        // The sums say how far each observer is from the first one (the paper's gains in the example).
        auto print_sums = [&](const std::vector<double>& sums, const char* what) {
          std::printf("  missed + false, summed over the %s scenarios:", what);
          for (std::size_t i = 0; i < sums.size(); ++i) std::printf("%s %s %.2f", i ? "," : "", eval.observers[i].name.c_str(), sums[i]);
          if (sums.size() > 1 && sums.front() > 0)
            std::printf(" (detection: %.1f %% of %s's)", 100 * sums.back() / sums.front(), eval.observers.front().name.c_str());
          std::printf("\n");
        };
        std::vector<double> seen_sums, unseen_sums;
        for (const auto& sc : config.scenarios) print_evaluation(eval, sc, a.eval_seeds, false, "scenario", seen_sums);
        print_sums(seen_sums, "evaluation");
        for (const auto& sc : config.scenarios)
          print_evaluation(eval, shifted(sc, a.shift, config.samples), a.eval_seeds, true,
                           "unseen: onsets moved, other disturbance phases,", unseen_sums);
        print_sums(unseen_sums, "unseen");

        shown.gains = det.gains;
        shown.index = det.index;
        shown.limit = det.limit;
        shown.ratio = det.ratio;
        shown.spectral_radius = det.spectral_radius;
        const auto e = sfd::error_dynamics(model, det.gains);
        shown.poles = sfd::eigenvalues(e.A);
        shown.evaluations = det.evaluations;
        shown.seconds = det.seconds;
        shown.status = det.status;
        detection_record = {{"objective", "detection"},
                            {"training_noise", expected_over ? "expected" : "seeds"},
                            {"training_seeds", train_seeds},
                            {"evaluation_seeds", a.eval_seeds},
                            {"training_objective", det.objective},
                            {"notch_frequencies", det.notch_frequencies},
                            {"notch_radii", det.notch_radii}};
      }
    }
    nlohmann::json j;
    j["K1"] = rows(shown.gains.K1);
    j["K2"] = rows(shown.gains.K2);
    j["K3"] = rows(shown.gains.K3);
    j["K4"] = rows(shown.gains.K4);
    j["assigned_frequencies"] = r.frequencies;
    if (!detection_record.is_null()) j["detection"] = detection_record;
    nlohmann::json poles = nlohmann::json::array();
    for (Eigen::Index i = 0; i < shown.poles.size(); ++i) poles.push_back({shown.poles(i).real(), shown.poles(i).imag()});
    j["design"] = {{"method", sfd::design::to_string(r.method)},
                   {"status", sfd::design::to_string(shown.status)},
                   {"J", shown.index.J},
                   {"J_star", shown.limit.value},
                   {"J_over_J_star", shown.ratio},
                   {"H_inf_F", shown.index.hinf.value},
                   {"H_inf_F_omega", shown.index.hinf.omega},
                   {"H_minus_F", shown.index.hminus.value},
                   {"H_minus_F_omega", shown.index.hminus.omega},
                   {"fault_band", {o.fault_band.low, o.fault_band.high}},
                   {"disturbance_band", {o.disturbance_band.low, o.disturbance_band.high}},
                   {"rho", shown.spectral_radius},
                   {"rho_max", o.rho_max},
                   {"poles", poles},
                   {"evaluations", shown.evaluations},
                   {"seconds", shown.seconds},
                   {"seed", o.seed},
                   {"starts", o.starts}};
    sfd::app::write_file_atomically(a.output, j.dump(2) + "\n");
    std::printf("gains: %s\n", a.output.c_str());
    if (!a.header.empty()) {
      sfd::app::EmbeddedHeaderOptions h;
      h.origin = "Designed by sfd-design from " + a.config + " (" +
                 (a.objective == "detection" ? std::string("detection objective")
                                           : std::string(sfd::design::to_string(r.method)) + "-space") +
                 ", J/J* = " + std::to_string(shown.ratio) + ").";
      sfd::app::write_file_atomically(a.header, sfd::app::embedded_observer_header(config.plant, T, shown.gains, h));
      std::printf("header: %s\n", a.header.c_str());
    }
    std::string stem = a.output;
    if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0) stem.resize(stem.size() - 5);
    sfd::app::write_file_atomically(stem + ".response.svg", response_svg(model, shown, o, T));
    std::printf("plots: %s.response.svg", stem.c_str());
    if (seen) {
      sfd::app::write_file_atomically(stem + ".spectrum.svg", spectrum_svg(*seen, o.fault_band));
      std::printf(", %s.spectrum.svg", stem.c_str());
    }
    std::printf("\n");
    return shown.status == sfd::design::DesignStatus::ForcedStop ? 130 : 0;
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
