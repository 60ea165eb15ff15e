#include "sfd_app/design_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sfd/error.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/observer.hpp"
#include "sfd_app/onsets.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/summary.hpp"

namespace sfd::app {

namespace {

/// Harmonics up to this order of a sine input are told apart from disturbances.
constexpr int input_harmonics = 9;

/// A warning for every peak within a spectral bin of k·ω of a sine input (k ≤
/// input_harmonics): the input itself, or a harmonic that the nonlinearity
/// makes of the test motion (hysteresis and backlash give odd ones). A zero
/// there hides the plant's own response, not a disturbance.
std::vector<std::string> input_frequency_warnings(const Config& c, const Identification& seen) {
  std::vector<std::string> out;
  const double bin = seen.spectrum.omega.size() > 1 ? seen.spectrum.omega[1] - seen.spectrum.omega[0] : 0.0;
  for (const auto& p : seen.peaks)
    for (const auto& in : c.inputs) {
      if (in.signal.kind != Signal::Kind::Sine || !(in.signal.frequency > 0)) continue;
      const int k = int(std::lround(p.omega / in.signal.frequency));
      if (k < 1 || k > input_harmonics || std::abs(p.omega - k * in.signal.frequency) > bin) continue;
      char line[600];
      if (k == 1)
        std::snprintf(line, sizeof line,
                      "the identified frequency %.4f rad/s is the frequency of input '%s' (%g rad/s, within a "
                      "spectral bin of %.4f rad/s): the zero there hides the nonlinearity's response to this test input. "
                      "That suits a command that is this sine in operation too; for any other, give "
                      "design.frequencies (or --frequencies) with the disturbance frequencies alone",
                      p.omega, in.name.c_str(), in.signal.frequency, bin);
      else
        std::snprintf(line, sizeof line,
                      "the identified frequency %.4f rad/s is harmonic %d of input '%s' (%d x %g rad/s, within a "
                      "spectral bin of %.4f rad/s): it may be the nonlinearity's image of the test motion (hysteresis "
                      "and backlash make odd harmonics) rather than a disturbance, and a zero there would hide the "
                      "plant's response and leave a disturbance unassigned. If it is no disturbance, give "
                      "design.frequencies (or --frequencies) with the disturbance frequencies alone",
                      p.omega, k, in.name.c_str(), k, in.signal.frequency, bin);
      out.push_back(line);
      break;  // one reason per peak
    }
  return out;
}

/// Peaks that stand less than `prominence` times above the median of the
/// spectrum outside the fault band: noise maxima rather than disturbances.
std::vector<std::string> weak_peak_warnings(const Identification& seen, const FrequencyBand& fault_band) {
  constexpr double prominence = 10;
  std::vector<double> floor;
  for (std::size_t k = 0; k < seen.spectrum.omega.size(); ++k)
    if (!fault_band.contains(seen.spectrum.omega[k])) floor.push_back(seen.spectrum.amplitude[k]);
  std::vector<std::string> out;
  if (floor.empty()) return out;
  std::nth_element(floor.begin(), floor.begin() + std::ptrdiff_t(floor.size() / 2), floor.end());
  const double median = floor[floor.size() / 2];
  for (const auto& p : seen.peaks)
    if (!(p.amplitude >= prominence * median)) {
      char line[400];
      std::snprintf(line, sizeof line,
                    "the identified frequency %.4f rad/s stands only %.1f times above the median of the residual's "
                    "spectrum (%.3g): it may be a maximum of the noise, not a disturbance, and a zero there buys "
                    "nothing; give design.frequencies (or --frequencies), or fewer design.peaks (--peaks)",
                    p.omega, median > 0 ? p.amplitude / median : 0.0, median);
      out.push_back(line);
    }
  return out;
}

/// For several outputs in the model's units: a warning when their fault-free
/// residuals differ in size by more than 10x, since ‖r‖ then hears the larger
/// alone (a drift of the quiet sensor goes unseen).
std::string unequal_outputs_warning(const Config& c, const std::vector<std::vector<double>>& residual,
                                    const std::string& observer) {
  if (residual.size() < 2) return {};
  std::vector<double> rms;
  for (const auto& r : residual) {
    double sum = 0;
    for (double x : r) sum += x * x;
    rms.push_back(r.empty() ? 0 : std::sqrt(sum / double(r.size())));
  }
  const auto lo = std::min_element(rms.begin(), rms.end()), hi = std::max_element(rms.begin(), rms.end());
  if (!(*hi > 10 * *lo)) return {};
  const auto i = std::size_t(hi - rms.begin()), j = std::size_t(lo - rms.begin());
  const auto names = output_columns(c);
  const bool scaled = has_output_scales(c.output_scales);
  // Without scales the remedy is to give them; with them, the residual's size is not
  // what they say (a disturbance or the model's error, not the noise, sets it).
  const char* remedy = scaled ? "The output_scales given do not match the residuals' sizes: scale each output by "
                                "its fault-free residual's size (the RMS above times its scale)"
                              : "Give \"output_scales\" (each output's size in its units, e.g. its noise level) so "
                                "that every sensor counts";
  char line[700];
  std::snprintf(line, sizeof line,
                "the fault-free residual of '%s' is %.3g times larger on output '%s' (RMS %.3g) than on '%s' "
                "(%.3g)%s: the norm ||r|| and its alarms hear '%s' alone, and a fault that only '%s' sees goes "
                "unnoticed. %s (docs/method.md 5.4)",
                observer.c_str(), *hi / *lo, names[i].c_str(), *hi, names[j].c_str(), *lo,
                scaled ? " in the units of output_scales" : "", names[i].c_str(), names[j].c_str(), remedy);
  return line;
}

}  // namespace

Identification identify(const Config& c, const std::string& observer, int peaks, const FrequencyBand& fault_band,
                        const std::atomic<bool>* stop) {
  const ObserverSpec* chosen = nullptr;
  for (const auto& o : c.observers)
    if (observer.empty() ? o.gains.K1.rows() == 0 : o.name == observer) {
      chosen = &o;
      break;
    }
  if (!chosen)
    throw sfd::Error("design.identify_with", observer.empty() ? "no conventional observer (m = 0) in the file to "
                                                                "identify frequencies with; give design.frequencies"
                                                              : "no observer named '" + observer + "'");
  Config plant_only = c;
  plant_only.observers.clear();
  Scenario none;
  none.name = "fault-free";
  none.faults.resize(c.fault_names.size());
  // The residual alone, sample by sample: 8 bytes a sample whatever the plant.
  ScenarioStepper plant(plant_only, none, c.noise_seed);
  sfd::DynamicObserver<> obs(
      sfd::nominal_model(c.plant), chosen->gains);
  // One signal per output: a disturbance that only one sensor sees is found too.
  std::vector<std::vector<double>> residual(std::size_t(c.plant.C2.rows()));
  const int last = c.transient + std::min(identification_window, std::max(0, c.samples - c.transient));
  for (auto& r : residual) r.reserve(std::size_t(last - c.transient));
  while (plant.k() + 1 < last && plant.next()) {
    const auto& r = obs.step(plant.u(), plant.y());
    if (!r.allFinite())
      throw sfd::Error("design.identify_with", "the residual of '" + chosen->name + "' is not finite at k = " +
                                                   std::to_string(plant.k()) + ": is this observer stable?");
    if (plant.k() >= c.transient)
      for (std::size_t i = 0; i < residual.size(); ++i) residual[i].push_back(r(Eigen::Index(i)));
    if (stop && stop->load()) throw sfd::Error("identification", "interrupted");
  }
  Identification seen;
  seen.observer = chosen->name;
  seen.first = c.transient;
  seen.last = c.transient + int(residual[0].size());
  seen.peaks = sfd::dominant_frequencies(residual, c.sample_time, peaks, fault_band);
  if (int(seen.peaks.size()) < peaks)
    throw sfd::Error("design.peaks", "the residual of '" + seen.observer + "' shows only " +
                                         std::to_string(seen.peaks.size()) + " peaks outside the fault band, " +
                                         std::to_string(peaks) + " asked");
  seen.spectrum = sfd::amplitude_spectrum(residual, c.sample_time);
  for (const auto& p : seen.peaks) seen.frequencies.push_back(p.omega);
  seen.warnings = input_frequency_warnings(c, seen);
  for (auto& w : weak_peak_warnings(seen, fault_band)) seen.warnings.push_back(std::move(w));
  if (auto w = unequal_outputs_warning(c, residual, chosen->name); !w.empty()) seen.warnings.push_back(std::move(w));
  return seen;
}

std::optional<std::vector<double>> output_noise_only(Config& c, std::string* why) {
  std::vector<double> halfwidths;
  bool random = false;
  for (const auto& d : c.disturbances) random = random || d.signal.kind == Signal::Kind::Uniform;
  if (random && c.plant.C2.rows() > 1) {
    if (why) *why = "the plant has several outputs (no closed form for the norm of the residual with noise)";
    return std::nullopt;
  }
  for (Eigen::Index j = 0; j < Eigen::Index(c.disturbances.size()); ++j) {
    auto& s = c.disturbances[std::size_t(j)].signal;
    if (s.kind != Signal::Kind::Uniform) continue;
    if (c.plant.E.col(j).cwiseAbs().maxCoeff() > 0) {
      if (why) *why = "a random disturbance drives the plant";
      return std::nullopt;
    }
    halfwidths.push_back(std::abs(c.plant.Dd(0, j)) * (s.high - s.low) / 2);
    s.kind = Signal::Kind::Constant;
    s.value = (s.low + s.high) / 2;
  }
  return halfwidths;
}

std::vector<sfd::DetectionRecord> training_records(const Config& c, const std::vector<std::uint64_t>& seeds,
                                                   const std::optional<std::vector<double>>& expected_over,
                                                   int phases, int onsets) {
  std::vector<sfd::DetectionRecord> records;
  const std::vector<std::uint64_t> runs = expected_over ? std::vector<std::uint64_t>{c.noise_seed} : seeds;
  // One training variant: a scenario (perhaps moved) under a set of disturbance phases.
  struct Variant {
    Scenario scenario;
    std::optional<std::uint64_t> phase_seed;  // none: the file's phases
    std::string label;
    double weight = 1;
    std::optional<std::uint64_t> seed;  // a drawn onset runs at one of the seeds only
  };
  std::vector<Variant> variants;
  for (int phase = 0; phase < phases; ++phase)
    for (const auto& sc : c.scenarios) {
      if (phase == 0) variants.push_back({sc, std::nullopt, sc.name, 1, std::nullopt});
      else
        variants.push_back({sc, first_phase_seed + std::uint64_t(phase - 1),
                            sc.name + " phases " + std::to_string(first_phase_seed + phase - 1), 1, std::nullopt});
    }
  for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
    const Scenario& sc = c.scenarios[i];
    const std::uint64_t first = first_onset_seed + i * std::uint64_t(std::max(onsets, 0));
    const auto copies = spread_onsets(sc, c, onsets, first);
    for (std::size_t k = 0; k < copies.size(); ++k) {
      const Scenario& moved = copies[k];
      // The drawn onsets together weigh as much as the file's own runs (phase sets x
      // seeds); each runs at one seed in turn: noise and onset vary together.
      variants.push_back({moved, first + k, moved.name + " phases " + std::to_string(first + k),
                          double(phases) * double(runs.size()) / double(copies.size()), runs[k % runs.size()]});
    }
  }
  for (const auto& v : variants) {
    const Scenario& sc = v.scenario;
    Config plant_only = c;
    plant_only.observers.clear();
    if (v.phase_seed) draw_disturbance_phases(plant_only, *v.phase_seed);
    if (sc.rule.kind == ThresholdRule::Kind::PeakFactor)
      throw sfd::Error("scenarios." + sc.name + ".threshold",
                       "the detection objective needs a fixed threshold r_t or a false_rate in every scenario");
    auto record = [&](const Scenario& s, std::uint64_t seed) {
      const auto run = simulate(plant_only, s, seed);
      sfd::DetectionRecord r;
      r.u = run.u;
      r.y = run.y;
      r.faulty = sfd::sample_classes(run.fault_active, std::size_t(c.recovery));  // the evaluation's rule
      r.threshold = sc.threshold;
      r.transient = c.transient;
      r.label = expected_over ? v.label : v.label + " seed " + std::to_string(seed);
      r.weight = v.weight;
      if (expected_over) r.output_noise = *expected_over;
      return r;
    };
    Scenario plain = sc;
    plain.rule = {};  // a fixed rule: the simulation runs no calibration of its own
    Scenario fault_free = plain;
    for (auto& f : fault_free.faults) f.clear();
    for (auto seed : v.seed ? std::vector<std::uint64_t>{*v.seed} : runs) {
      auto r = record(plain, seed);
      if (sc.rule.kind == ThresholdRule::Kind::FalseRate) {
        r.false_rate = sc.rule.value;
        r.calibration.push_back(record(fault_free, seed));
      }
      records.push_back(std::move(r));
    }
  }
  return records;
}

int default_starts(const std::string& objective, const std::string& method, Eigen::Index outputs) {
  return objective == "j" && method != "gain" && outputs > 1 ? 32 : 8;
}

sfd::design::DesignOptions design_options(const Config& c, const DesignArguments& a) {
  const auto& d = c.design;
  sfd::design::DesignOptions o;
  const std::string method = a.method.empty() ? d.method : a.method;
  o.method = method == "gain"            ? sfd::design::DesignMethod::GainSpace
             : method == "gain-gradient" ? sfd::design::DesignMethod::GainGradient
                                         : sfd::design::DesignMethod::PoleSpace;
  // The J design's notches are exact; the detection design moves its own (radius,
  // detune), so nulls are no promise there and one block per frequency detects better.
  const std::string reach = !a.notches.empty()           ? a.notches
                            : !d.notches.empty()         ? d.notches
                            : a.objective == "detection" ? "one-combination"
                                                         : "every-output";
  o.notches = reach == "one-combination" ? sfd::design::NotchReach::OneCombination : sfd::design::NotchReach::EveryOutput;
  o.starts = a.starts ? *a.starts : d.starts ? *d.starts : default_starts(a.objective, method, c.plant.p());
  o.seed = a.seed.value_or(d.seed);
  o.rho_max = a.rho_max.value_or(d.rho_max);
  o.max_evaluations = a.max_evaluations.value_or(d.max_evaluations);
  o.fault_band = a.fault_band.empty() ? d.fault_band : FrequencyBand{a.fault_band[0], a.fault_band[1]};
  o.disturbance_band = a.disturbance_band.empty() ? d.disturbance_band
                                                  : FrequencyBand{a.disturbance_band[0], a.disturbance_band[1]};
  o.fault_band.validate(c.sample_time, "fault_band");
  o.frequencies = !a.frequencies.empty() ? a.frequencies : d.frequencies;
  return o;
}

sfd::design::DetectionOptions detection_options(const sfd::design::DesignOptions& j,
                                                const std::vector<double>& frequencies, const DesignArguments& a) {
  sfd::design::DetectionOptions o;
  static_cast<sfd::design::SearchOptions&>(o) = j;  // bands, margin, starts, seed, budget, stop
  o.frequencies = frequencies;
  o.free_zero_pairs = a.free_zero_pairs;
  o.missed_weight = a.missed_weight;
  o.false_weight = a.false_weight;
  o.search = a.detection_search == "cobyla" ? sfd::design::DetectionSearchMethod::Cobyla
                                            : sfd::design::DetectionSearchMethod::Gradient;
  return o;
}

Training training_set(const Config& c, bool expected, const std::vector<std::uint64_t>& seeds, int phases,
                      std::optional<int> asked_onsets) {
  if (phases < 1) throw sfd::Error("train_phases", "must be >= 1, got " + std::to_string(phases));
  if (asked_onsets && *asked_onsets < 0) throw sfd::Error("train_onsets", "must be >= 0, got " + std::to_string(*asked_onsets));
  Training t;
  Config noise_free = c;  // for expected training: output noise at its mean
  if (expected) t.expected_over = output_noise_only(noise_free, &t.expectation_refused);
  if (!t.expected_over) t.seeds = seeds;
  const int onsets = t.onsets = asked_onsets.value_or(default_onsets);
  t.records = training_records(t.expected_over ? noise_free : c, t.seeds, t.expected_over, phases, onsets);
  const auto counted = [](std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  t.description = counted(t.records.size(), "training run (", "training runs (") +
                  counted(c.scenarios.size(), "scenario x ", "scenarios x ") +
                  (phases > 1 ? std::to_string(phases) + " phase sets x " : std::string());
  if (t.expected_over && t.expected_over->empty()) {
    t.description += "no seed: no random disturbance";
  } else if (t.expected_over) {
    t.description += "no seed: rates expected over the output noise, half-width";
    for (std::size_t i = 0; i < t.expected_over->size(); ++i) {
      char w[32];
      std::snprintf(w, sizeof w, "%s %.4g", i ? "," : "", (*t.expected_over)[i]);
      t.description += w;
    }
  } else {
    t.description += "seeds " + seed_ranges(t.seeds);
  }
  if (onsets > 0)
    t.description += "; each scenario also at " + counted(std::size_t(onsets), "drawn onset", "drawn onsets") +
                     (t.expected_over ? "" : ", one seed each");
  t.description += ")";
  return t;
}

}  // namespace sfd::app
