// Configurations as the tools read them, simulation runs, and Monte Carlo
// over seeds with summaries that merge exactly (the format of sfd-simulate's
// --summary-json, so shards from Python and from the tool merge together).

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>

#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "interruptible.hpp"
#include "objects.hpp"
#include "py_config.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/summary.hpp"

namespace sfd::python {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sfd::Error(path, "cannot open file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

PyConfig load(const std::string& path) {
  PyConfig p;
  p.text = read_text(path);
  p.c = sfd::app::parse_config(p.text, path);
  return p;
}

PyConfig parse(const std::string& text, const std::string& path) {
  PyConfig p;
  p.text = text;
  p.c = sfd::app::parse_config(text, path);
  return p;
}

PyConfig with_observer(const PyConfig& from, const std::string& name, const nb::dict& gains) {
  sfd::app::check_name(name, "observer name");
  PyConfig p = from;
  DynamicGains g = gains_from(gains);
  g.validate(p.c.plant.n(), p.c.plant.p());
  bool replaced = false;
  for (auto& o : p.c.observers)
    if (o.name == name) o.gains = g, replaced = true;
  if (!replaced) p.c.observers.push_back({name, g});
  return p;
}

PyConfig without_disturbance(const PyConfig& from, const std::string& name) {
  PyConfig p = from;
  p.c.disable_disturbance(name);
  p.disabled.push_back(name);
  return p;
}

nb::dict gains_of(const PyConfig& p, const std::string& name) {
  for (const auto& o : p.c.observers)
    if (o.name == name) return to_dict(o.gains);
  throw sfd::Error("observer", "no observer named '" + name + "'");
}

nb::dict evaluation(const sfd::app::ObserverEvaluation& o) {
  nb::dict d;
  d["name"] = o.name;
  d["threshold"] = o.threshold;
  d["rates"] = to_dict(o.rates);
  d["channel_missed"] = o.channel_missed;
  nb::list events;
  for (const auto& e : o.events) events.append(to_dict(e));
  d["events"] = events;
  d["spectral_radius"] = o.spectral_radius;
  return d;
}

nb::dict simulate(const PyConfig& p, const std::string& scenario, std::uint64_t seed, std::size_t consecutive) {
  const auto& sc = p.c.scenario(scenario);
  sfd::app::SimulationRun run;
  {
    nb::gil_scoped_release unlocked;
    run = sfd::app::simulate(p.c, sc, seed, consecutive);
  }
  nb::dict d;
  d["scenario"] = run.scenario;
  d["seed"] = run.seed;
  d["t"] = series(run.t);
  d["u"] = channels_by_samples(run.u);
  d["y"] = channels_by_samples(run.y * p.c.output_scales.asDiagonal());  // as the sensors measure it
  d["d"] = channels_by_samples(run.d);
  d["f"] = channels_by_samples(run.f);
  d["d_star"] = channels_by_samples(run.d_star);
  d["fault_active"] = mask(run.fault_active);
  nb::list observers;
  for (const auto& o : run.observers) {
    nb::dict e = evaluation(o);
    e["r"] = channels_by_samples(o.r);
    e["r_norm"] = series(o.r_norm);
    e["alarm"] = mask(o.alarm);
    observers.append(e);
  }
  d["observers"] = observers;
  return d;
}

nb::dict stats(const sfd::app::Stats& s) {
  nb::dict d;
  d["mean"] = s.mean;
  d["min"] = s.min;
  d["max"] = s.max;
  d["p95"] = s.p95;
  d["count"] = s.count;
  return d;
}

nb::list observer_stats(const std::vector<sfd::app::ObserverStats>& all) {
  nb::list out;
  for (const auto& s : all) {
    nb::dict d;
    d["name"] = s.name;
    d["missed"] = stats(s.missed);
    d["false_alarms"] = stats(s.false_alarms);
    nb::list events;
    for (std::size_t e = 0; e < s.events.size(); ++e) {
      nb::dict ev;
      ev["event"] = s.events[e];
      ev["delay"] = stats(s.delay[e]);
      ev["confirmed"] = stats(s.confirmed[e]);
      ev["undetected"] = s.undetected[e];
      ev["unconfirmed"] = s.unconfirmed[e];
      ev["masked"] = s.masked[e];
      events.append(ev);
    }
    d["events"] = events;
    out.append(d);
  }
  return out;
}

/// Runs one scenario over `seeds` on `threads` threads (0: all cores), writing
/// the summary with every run's record to `summary_path`. progress(done, total)
/// is called from the calling thread; Ctrl-C stops the runs.
nb::list monte_carlo(const PyConfig& p, const std::string& scenario, const std::vector<std::uint64_t>& seeds,
                     unsigned threads, std::size_t consecutive, bool random_phases, const std::string& summary_path,
                     const nb::object& progress) {
  const auto& sc = p.c.scenario(scenario);
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> done{0}, total{seeds.size()};
  sfd::app::MonteCarloOptions o;
  o.seeds = seeds;
  o.threads = threads;
  o.consecutive = consecutive;
  o.random_phases = random_phases;
  o.stop = &stop;
  o.progress = [&](std::size_t d, std::size_t) { done = d; };
  auto head = sfd::app::summary_head("sfd-python");
  head["config"] = p.c.source.string();
  sfd::app::MonteCarloSummaryWriter writer(summary_path, head);
  writer.begin_scenario({sc.name, p.c.fault_names, p.setup_fingerprint(), consecutive, random_phases,
                       std::size_t(p.c.samples)});
  o.on_run = [&](const sfd::app::RunRecord& r) { writer.add_run(r); };
  std::function<std::vector<sfd::app::ObserverStats>()> work = [&] { return sfd::app::monte_carlo(p.c, sc, o); };
  std::function<void()> tick;
  if (!progress.is_none()) tick = [&] { progress(done.load(), total.load()); };
  const auto st = run_interruptible(work, stop, tick, false);
  writer.end_scenario(st);
  writer.finish();
  return observer_stats(st);
}

/// The scenario at `sets` random onset sets over `seeds` (monte_carlo.hpp's
/// random_onsets): per observer its rates in each set and their statistics.
nb::list random_onsets(const PyConfig& p, const std::string& scenario, int sets, const std::vector<std::uint64_t>& seeds,
                       unsigned threads, std::size_t consecutive, const nb::object& progress) {
  const auto& sc = p.c.scenario(scenario);
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> done{0}, total{seeds.size() * std::size_t(std::max(sets, 0))};
  sfd::app::MonteCarloOptions o;
  o.seeds = seeds;
  o.threads = threads;
  o.consecutive = consecutive;
  o.stop = &stop;
  o.progress = [&](std::size_t d, std::size_t) { done = d; };
  std::function<std::vector<sfd::app::OnsetStats>()> work = [&] { return sfd::app::random_onsets(p.c, sc, sets, o); };
  std::function<void()> tick;
  if (!progress.is_none()) tick = [&] { progress(done.load(), total.load()); };
  const auto table = run_interruptible(work, stop, tick, false);
  nb::list out;
  for (const auto& ob : table) {
    nb::dict d;
    d["name"] = ob.name;
    d["missed"] = ob.missed;
    d["false_alarms"] = ob.false_alarms;
    d["missed_stats"] = stats(ob.missed_stats);
    d["false_stats"] = stats(ob.false_stats);
    out.append(d);
  }
  return out;
}

nb::list merge(const std::vector<std::string>& paths) {
  std::vector<std::filesystem::path> files(paths.begin(), paths.end());
  std::vector<sfd::app::MergedScenario> merged;
  {
    nb::gil_scoped_release unlocked;
    merged = sfd::app::merge_monte_carlo(files);
  }
  nb::list out;
  for (const auto& m : merged) {
    nb::dict d;
    d["scenario"] = m.setup.scenario;
    d["seeds"] = m.seeds;
    d["runs"] = m.summary.runs();
    d["consecutive"] = m.setup.consecutive;
    d["random_phases"] = m.setup.random_phases;
    d["setup_fingerprint"] = m.setup.setup_fingerprint;
    d["observers"] = observer_stats(m.summary.stats());
    out.append(d);
  }
  return out;
}

/// The true plant driven by given u (nu, N), d (q, N) and f (nf, N): y, the
/// nonlinearity's input x and output v, its branch and d*, from X(0) = 0.
nb::dict simulate_plant(const nb::dict& plant, const SignalView& u, const SignalView& d, const SignalView& f) {
  const Plant p = plant_from(plant);
  const std::size_t N = u.shape(1);
  auto check = [&](const SignalView& s, Eigen::Index rows, const char* name) {
    if (s.shape(0) != std::size_t(rows))
      throw sfd::Error(name, "has " + std::to_string(s.shape(0)) + " channel(s), the plant " + std::to_string(rows));
    if (s.shape(1) != N)
      throw sfd::Error(name, "has " + std::to_string(s.shape(1)) + " samples, u has " + std::to_string(N));
  };
  check(u, p.nu(), "u");
  check(d, p.q(), "d");
  check(f, p.nf(), "f");
  double *y = nullptr, *x = nullptr, *v = nullptr, *ds = nullptr, *branch = nullptr;
  Array2 Y = new_array(std::size_t(p.p()), N, y), X = new_array(1, N, x), V = new_array(1, N, v),
         D = new_array(std::size_t(p.n() + 1 + p.q()), N, ds), Z = new_array(1, N, branch);
  {
    nb::gil_scoped_release unlocked;
    sfd::app::Simulator sim(p);
    auto out = sim.make_step();
    Eigen::VectorXd uk(p.nu()), dk(p.q()), fk(p.nf());
    auto column = [&](const SignalView& s, Eigen::VectorXd& into, std::size_t k) {
      for (Eigen::Index j = 0; j < into.size(); ++j) into(j) = s.data()[std::size_t(j) * N + k];
    };
    for (std::size_t k = 0; k < N; ++k) {
      column(u, uk, k);
      column(d, dk, k);
      column(f, fk, k);
      sim.step(uk, dk, fk, out);
      for (Eigen::Index j = 0; j < out.y.size(); ++j) y[std::size_t(j) * N + k] = out.y(j);
      for (Eigen::Index j = 0; j < out.d_star.size(); ++j) ds[std::size_t(j) * N + k] = out.d_star(j);
      x[k] = out.x;
      v[k] = out.v;
      branch[k] = double(out.branch);
    }
  }
  nb::dict r;
  r["y"] = Y;
  r["x"] = X;
  r["v"] = V;
  r["d_star"] = D;
  r["branch"] = Z;
  return r;
}

/// A gains file (sfd-design's format), refused unless designed for this configuration's plant.
nb::dict load_gains(const PyConfig& p, const std::string& path) {
  auto g = sfd::app::parse_gains_json(read_text(path), p.c.sample_time, path,
                                      sfd::app::plant_fingerprint(p.c.plant, p.c.sample_time));
  g.validate(p.c.plant.n(), p.c.plant.p());
  return to_dict(sfd::app::gains_in_model_units(g, p.c.output_scales));  // files hold the sensors' units
}

/// A thresholds file of sfd-calibrate as {observer: r_t}, refused unless calibrated for
/// this configuration's plant model, observers' gains, statistic and transient.
nb::dict load_thresholds(const PyConfig& p, const std::string& path) {
  const auto values = sfd::app::thresholds_from_file(p.c, path);
  nb::dict out;
  for (std::size_t i = 0; i < values.size(); ++i) out[p.c.observers[i].name.c_str()] = values[i];
  return out;
}

/// Writes `gains` as a gains file for this configuration's plant (that sfd-simulate
/// --observer, sfd-embed and sfd-analyze read), through a temporary file and a rename.
void save_gains(const PyConfig& p, const nb::dict& gains, const std::string& path) {
  const DynamicGains g = gains_from(gains);
  g.validate(p.c.plant.n(), p.c.plant.p());
  auto j = sfd::app::gains_record(g, p.c);
  j["description"] = "gains written by the Python package sfd";
  sfd::app::write_output(path, j.dump(2) + "\n");
}

std::vector<std::string> names(const std::vector<sfd::app::NamedSignal>& s) {
  std::vector<std::string> out;
  for (const auto& x : s) out.push_back(x.name);
  return out;
}

}  // namespace

void bind_simulation(nb::module_& m) {
  nb::class_<PyConfig>(m, "Config")
      .def_prop_ro("source", [](const PyConfig& p) { return p.c.source.string(); })
      .def_prop_ro("sample_time", [](const PyConfig& p) { return p.c.sample_time; })
      .def_prop_ro("samples", [](const PyConfig& p) { return p.c.samples; })
      .def_prop_ro("transient", [](const PyConfig& p) { return p.c.transient; })
      .def_prop_ro("noise_seed", [](const PyConfig& p) { return p.c.noise_seed; })
      .def_prop_ro("rms_window", [](const PyConfig& p) { return p.c.rms_window; })
      .def_prop_ro("output_scales",
                   [](const PyConfig& p) { return std::vector<double>(p.c.output_scales.data(), p.c.output_scales.data() + p.c.output_scales.size()); })
      .def_prop_ro("recovery", [](const PyConfig& p) { return p.c.recovery; })
      .def_prop_ro("plant", [](const PyConfig& p) { return to_dict(p.c.plant); })
      .def_prop_ro("input_names", [](const PyConfig& p) { return names(p.c.inputs); })
      .def_prop_ro("disturbance_names", [](const PyConfig& p) { return names(p.c.disturbances); })
      .def_prop_ro("fault_names", [](const PyConfig& p) { return p.c.fault_names; })
      .def_prop_ro("scenario_names",
                   [](const PyConfig& p) {
                     std::vector<std::string> out;
                     for (const auto& s : p.c.scenarios) out.push_back(s.name);
                     return out;
                   })
      .def_prop_ro("observer_names",
                   [](const PyConfig& p) {
                     std::vector<std::string> out;
                     for (const auto& o : p.c.observers) out.push_back(o.name);
                     return out;
                   })
      .def_prop_ro("design",
                   [](const PyConfig& p) {
                     const auto& s = p.c.design;
                     nb::dict d;
                     d["frequencies"] = s.frequencies;
                     d["peaks"] = s.peaks;
                     d["identify_with"] = s.identify_with;
                     d["fault_band"] = nb::make_tuple(s.fault_band.low, s.fault_band.high);
                     d["disturbance_band"] = nb::make_tuple(s.disturbance_band.low, s.disturbance_band.high);
                     d["rho_max"] = s.rho_max;
                     d["method"] = s.method;
                     d["notches"] = s.notches;
                     d["starts"] = s.starts ? nb::cast(*s.starts) : nb::none();  // None: the design's default
                     d["seed"] = s.seed;
                     d["max_evaluations"] = s.max_evaluations;
                     return d;
                   })
      .def_prop_ro("setup_fingerprint", &PyConfig::setup_fingerprint)
      .def("gains", &gains_of)
      .def("with_observer", &with_observer)
      .def("without_disturbance", &without_disturbance)
      .def("with_evaluation",
           [](const PyConfig& from, int rms_window, int recovery) {
             if (rms_window < 1) throw sfd::Error("rms_window", "must be >= 1, got " + std::to_string(rms_window));
             if (recovery < 0) throw sfd::Error("recovery", "must be >= 0, got " + std::to_string(recovery));
             PyConfig p = from;
             p.c.rms_window = rms_window;
             p.c.recovery = recovery;
             return p;
           });
  m.def("load_config", &load);
  m.def("parse_config", &parse);
  m.def("simulate", &simulate);
  m.def("simulate_plant", &simulate_plant);
  m.def("mu_l_fit_last", [](int samples, int transient) {  // the tools' window for "mu_l": "fit"
    sfd::app::Config c;
    c.samples = samples;
    c.transient = transient;
    return sfd::app::mu_l_fit_last(c);
  });
  m.def("load_gains", &load_gains);
  m.def("save_gains", &save_gains);
  m.def("load_thresholds", &load_thresholds);
  m.def("monte_carlo", &monte_carlo, nb::arg("config"), nb::arg("scenario"), nb::arg("seeds"), nb::arg("threads"),
        nb::arg("consecutive"), nb::arg("random_phases"), nb::arg("summary_path"), nb::arg("progress").none());
  m.def("merge_monte_carlo", &merge);
  m.def("random_onsets", &random_onsets, nb::arg("config"), nb::arg("scenario"), nb::arg("sets"), nb::arg("seeds"),
        nb::arg("threads"), nb::arg("consecutive"), nb::arg("progress").none());
}

}  // namespace sfd::python
