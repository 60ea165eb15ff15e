// The gain design of docs/method.md §4: K1 by zero assignment, then the
// pole-space or gain-space search, with progress and Ctrl-C from Python.

#include <atomic>
#include <complex>
#include <optional>

#include <nanobind/stl/complex.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"
#include "interruptible.hpp"
#include "objects.hpp"
#include "py_config.hpp"
#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd_app/design_setup.hpp"

namespace sfd::python {

namespace {

nb::dict progress_dict(const sfd::design::DesignProgress& p) {
  nb::dict d;
  d["start"] = p.start;
  d["starts"] = p.starts;
  d["evaluations"] = p.evaluations;
  d["best_ratio"] = p.best_ratio;
  d["seconds"] = p.seconds;
  return d;
}

nb::dict progress_dict(const sfd::design::DetectionProgress& p) {
  nb::dict d;
  d["phase"] = p.phase;
  d["starts_done"] = p.starts_done;
  d["starts"] = p.starts;
  d["evaluations"] = p.evaluations;
  d["best"] = p.best;
  d["seconds"] = p.seconds;
  return d;
}

/// None, or a (low, high) pair in rad/s.
std::optional<sfd::FrequencyBand> optional_band(const nb::object& band) {
  if (band.is_none()) return std::nullopt;
  const auto b = nb::cast<std::pair<double, double>>(band);
  return sfd::FrequencyBand{b.first, b.second};
}

/// Hands the latest report to the Python callback `progress` (none: no tick).
template <typename Progress>
std::function<void()> progress_tick(LatestProgress<Progress>& latest, const nb::object& progress) {
  if (progress.is_none()) return {};
  return [&latest, &progress] {
    Progress p;
    if (latest.take(p)) progress(progress_dict(p));
  };
}

/// "every-output" or "one-combination" (docs/method.md §4.2).
sfd::design::NotchReach notch_reach(const std::string& notches) {
  if (notches == "every-output") return sfd::design::NotchReach::EveryOutput;
  if (notches == "one-combination") return sfd::design::NotchReach::OneCombination;
  throw sfd::Error("notches", "'" + notches + "' is neither 'every-output' nor 'one-combination'");
}

/// The figures both designs report of their result.
void put_figures(nb::dict& d, const sfd::design::DesignReport& r, bool have) {
  d["index"] = have ? nb::object(to_dict(r.index)) : nb::object(nb::none());
  d["limit"] = to_dict(r.limit);
  d["no_bound"] = r.no_bound;
  d["ratio"] = r.ratio;
  d["warnings"] = r.warnings;
  d["spectral_radius"] = r.spectral_radius;
  d["evaluations"] = r.evaluations;
  d["best_start"] = r.best_start;
  d["seconds"] = r.seconds;
}

nb::dict design_observer(const nb::dict& model, double dt, const std::vector<double>& frequencies,
                         const nb::object& disturbance_band, double fault_low, double fault_high, double rho_max,
                         const std::string& method, const std::string& notches, int starts, std::uint64_t seed,
                         int max_evaluations, double max_seconds, const nb::object& progress) {
  const DynamicModel mo = model_from(model);
  sfd::design::DesignOptions o;
  o.notches = notch_reach(notches);
  if (method == "pole") o.method = sfd::design::DesignMethod::PoleSpace;
  else if (method == "gain") o.method = sfd::design::DesignMethod::GainSpace;
  else if (method == "gain-gradient") o.method = sfd::design::DesignMethod::GainGradient;
  else throw sfd::Error("method", "'" + method + "' is not 'pole', 'gain' or 'gain-gradient'");
  o.frequencies = frequencies;
  o.disturbance_band = optional_band(disturbance_band);
  o.fault_band = {fault_low, fault_high};
  o.rho_max = rho_max;
  o.starts = starts;
  o.seed = seed;
  o.max_evaluations = max_evaluations;
  o.max_seconds = max_seconds;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  LatestProgress<sfd::design::DesignProgress> latest;
  o.progress = [&](const sfd::design::DesignProgress& p) { latest.put(p); };
  const auto tick = progress_tick(latest, progress);
  std::function<sfd::design::DesignResult()> work = [&] { return sfd::design::design_observer(mo, dt, o); };
  bool interrupted = false;
  const auto r = run_interruptible(work, stop, tick, true, &interrupted);
  nb::dict d;
  d["method"] = sfd::design::to_string(r.method);
  d["status"] = sfd::design::to_string(r.status);
  d["message"] = r.message;
  d["interrupted"] = interrupted;
  const bool have = r.gains.K4.size() > 0 || r.gains.K1.size() > 0;
  d["gains"] = have ? nb::object(to_dict(r.gains)) : nb::object(nb::none());
  d["frequencies"] = r.frequencies;
  std::vector<std::complex<double>> poles(r.poles.data(), r.poles.data() + r.poles.size());
  d["poles"] = poles;
  put_figures(d, r, have);
  return d;
}

nb::dict identify(const PyConfig& p, const std::string& observer, int peaks, double fault_low, double fault_high) {
  sfd::app::Identification seen;
  {
    nb::gil_scoped_release unlocked;
    seen = sfd::app::identify(p.c, observer, peaks, {fault_low, fault_high});
  }
  nb::dict d;
  d["observer"] = seen.observer;
  d["frequencies"] = seen.frequencies;
  std::vector<double> amplitudes;
  for (const auto& peak : seen.peaks) amplitudes.push_back(peak.amplitude);
  d["amplitudes"] = amplitudes;
  d["warnings"] = seen.warnings;
  return d;
}

/// The detection design as sfd-design --objective detection trains it, on this configuration.
nb::dict design_for_detection(const PyConfig& p, const std::vector<double>& frequencies,
                              const nb::object& disturbance_band, double fault_low, double fault_high, double rho_max,
                              int starts, std::uint64_t seed, int max_evaluations, int free_zero_pairs,
                              const std::string& notches, const std::string& train_noise,
                              const std::vector<std::uint64_t>& train_seeds, int train_phases,
                              std::optional<int> train_onsets, const std::string& search, double missed_weight,
                              double false_weight, const nb::object& progress) {
  if (!notches.empty()) notch_reach(notches);  // checked before any work ("": the file's, else detection's default)
  if (train_noise != "expected" && train_noise != "seeds")
    throw sfd::Error("train_noise", "'" + train_noise + "' is neither 'expected' nor 'seeds'");
  // The command line's limits, before any work or allocation.
  sfd::app::check_detection_limits(starts, free_zero_pairs, train_phases, train_onsets, missed_weight, false_weight);
  if (search != "gradient" && search != "cobyla")
    throw sfd::Error("search", "'" + search + "' is neither 'gradient' nor 'cobyla'");
  sfd::design::DetectionOptions o;
  o.frequencies = frequencies;
  o.disturbance_band = optional_band(disturbance_band);
  o.fault_band = {fault_low, fault_high};
  o.rho_max = rho_max;
  o.starts = starts;
  o.seed = seed;
  o.max_evaluations = max_evaluations;
  o.free_zero_pairs = free_zero_pairs;
  o.missed_weight = missed_weight;
  o.false_weight = false_weight;
  o.search = search == "cobyla" ? sfd::design::DetectionSearchMethod::Cobyla : sfd::design::DetectionSearchMethod::Gradient;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  LatestProgress<sfd::design::DetectionProgress> latest;
  o.progress = [&](const sfd::design::DetectionProgress& d) { latest.put(d); };
  const auto tick = progress_tick(latest, progress);
  sfd::app::Training training;
  // The J design first, with the same options and the file's method, as one of the
  // starts: what sfd-design --objective detection does.
  sfd::app::DesignArguments j_args;
  j_args.starts = starts;
  j_args.seed = seed;
  j_args.rho_max = rho_max;
  j_args.max_evaluations = max_evaluations;
  j_args.fault_band = {fault_low, fault_high};
  if (o.disturbance_band) j_args.disturbance_band = {o.disturbance_band->low, o.disturbance_band->high};
  j_args.frequencies = frequencies;
  j_args.notches = notches;
  j_args.objective = "detection";
  auto j_options = sfd::app::design_options(p.c, j_args);
  o.notches = j_options.notches;
  j_options.stop = &stop;
  std::function<sfd::design::DetectionResult()> work = [&] {
    const auto model = sfd::nominal_model(p.c.plant);
    const auto j = sfd::design::design_observer(model, p.c.sample_time, j_options);
    if (j.gains.K4.size() > 0) o.start_gains = {j.gains};
    training = sfd::app::training_set(p.c, train_noise == "expected", train_seeds, train_phases, train_onsets);
    return sfd::design::design_for_detection(model, p.c.sample_time, training.records, o);
  };
  bool interrupted = false;
  const auto r = run_interruptible(work, stop, tick, true, &interrupted);
  nb::dict d;
  d["status"] = sfd::design::to_string(r.status);
  d["message"] = r.message;
  d["interrupted"] = interrupted;
  const bool have = r.gains.K4.size() > 0;
  d["gains"] = have ? nb::object(to_dict(r.gains)) : nb::object(nb::none());
  d["frequencies"] = frequencies;
  d["notch_frequencies"] = r.notch_frequencies;
  d["notch_radii"] = r.notch_radii;
  d["free_pairs_added"] = r.free_pairs_added;
  d["objective"] = r.objective;
  nb::list runs;
  const auto& records = training.records;
  for (std::size_t i = 0; i < r.training.size() && i < records.size(); ++i) {
    const auto& t = r.training[i];
    nb::dict x;
    x["label"] = records[i].label;
    x["missed"] = t.missed;
    x["false_alarms"] = t.false_alarms;
    x["threshold"] = t.threshold;
    x["faulty"] = t.faulty;
    x["fault_free"] = t.fault_free;
    x["weight"] = records[i].weight;
    x["target_false_rate"] = records[i].false_rate ? nb::object(nb::float_(*records[i].false_rate)) : nb::none();
    runs.append(x);
  }
  d["training"] = runs;
  d["output_noise"] = training.expected_over ? nb::object(nb::cast(*training.expected_over)) : nb::object(nb::none());
  put_figures(d, r, have);
  return d;
}

}  // namespace

void bind_design(nb::module_& m) {
  m.def("identify", &identify);
  m.def("default_starts", &sfd::app::default_starts, nb::arg("objective"), nb::arg("method"), nb::arg("outputs"));
  m.def("design_for_detection", &design_for_detection, nb::arg("config"), nb::arg("frequencies"),
        nb::arg("disturbance_band").none(), nb::arg("fault_low"), nb::arg("fault_high"), nb::arg("rho_max"),
        nb::arg("starts"), nb::arg("seed"), nb::arg("max_evaluations"), nb::arg("free_zero_pairs"),
        nb::arg("notches"), nb::arg("train_noise"), nb::arg("train_seeds"), nb::arg("train_phases"), nb::arg("train_onsets").none(), nb::arg("search"),
        nb::arg("missed_weight"), nb::arg("false_weight"), nb::arg("progress").none());
  m.def("design_observer", &design_observer, nb::arg("model"), nb::arg("dt"), nb::arg("frequencies"),
        nb::arg("disturbance_band").none(), nb::arg("fault_low"), nb::arg("fault_high"), nb::arg("rho_max"),
        nb::arg("method"), nb::arg("notches"), nb::arg("starts"), nb::arg("seed"), nb::arg("max_evaluations"), nb::arg("max_seconds"),
        nb::arg("progress").none());
}

}  // namespace sfd::python
