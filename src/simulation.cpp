#include "sfd_app/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sfd/error_dynamics.hpp"
#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/stability.hpp"
#include "sfd/threshold.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/streaming_evaluation.hpp"

namespace sfd::app {
namespace {

/// SplitMix64: decorrelates the per-signal seeds derived from one user seed.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

double SignalSource::next() {
  const int k = k_++;
  switch (s_->kind) {
    case Signal::Kind::Off: return 0;
    case Signal::Kind::Constant: return s_->value;
    case Signal::Kind::Sine: return s_->offset + s_->amplitude * std::sin(s_->frequency * T_ * k + s_->phase);
    case Signal::Kind::Uniform: return noise_(s_->low, s_->high);
    case Signal::Kind::Csv: return s_->samples[std::size_t(k)];
  }
  return 0;
}

std::vector<double> signal_samples(const Signal& s, int samples, double T, std::uint64_t seed) {
  std::vector<double> out(std::size_t(samples), 0.0);
  SignalSource source(s, T, seed);
  for (auto& v : out) v = source.next();
  return out;
}

// Inputs draw from streams 0, 1, …, disturbances from 1000, 1001, ….
ScenarioStepper::ScenarioStepper(const Config& c, const Scenario& sc, std::uint64_t seed)
    : c_(&c), sc_(&sc), plant_(c.plant), step_(plant_.make_step()), u_(c.plant.nu()), d_(c.plant.q()),
      f_(c.plant.nf()), active_(std::size_t(c.plant.nf())) {
  for (std::size_t j = 0; j < c.inputs.size(); ++j)
    inputs_.emplace_back(c.inputs[j].signal, c.sample_time, stream_seed(seed, j));
  for (std::size_t j = 0; j < c.disturbances.size(); ++j)
    disturbances_.emplace_back(c.disturbances[j].signal, c.sample_time, stream_seed(seed, 1000 + j));
}

bool ScenarioStepper::next() {
  if (k_ + 1 >= c_->samples) return false;
  ++k_;
  for (std::size_t j = 0; j < inputs_.size(); ++j) u_(Eigen::Index(j)) = inputs_[j].next();
  for (std::size_t j = 0; j < disturbances_.size(); ++j) d_(Eigen::Index(j)) = disturbances_[j].next();
  for (Eigen::Index j = 0; j < f_.size(); ++j) {
    f_(j) = fault_value(sc_->faults[std::size_t(j)], k_);
    active_[std::size_t(j)] = f_(j) != 0.0;
  }
  plant_.step(u_, d_, f_, step_);
  return true;
}

double fitted_mu_l(const Config& c) {
  Scenario fault_free;
  fault_free.name = "fault-free";
  fault_free.faults.assign(c.fault_names.size(), {});
  ScenarioStepper run(c, fault_free, c.noise_seed);
  double xv = 0, xx = 0;
  while (run.next() && run.k() <= mu_l_fit_last(c))
    if (run.k() >= c.transient) {
      xv += run.x() * run.v();
      xx += run.x() * run.x();
    }
  if (!(xx > 0))
    detail::raise("plant.mu_l", "cannot fit: the nonlinearity's input x is 0 throughout the fault-free run");
  const double mu = xv / xx;
  if (!(mu > 0) || !std::isfinite(mu))
    detail::raise("plant.mu_l", "the fit over the fault-free run gives ", mu, ", not > 0: give mu_l a number");
  return mu;
}

std::vector<std::string> input_columns(const Config& c) {
  std::vector<std::string> out;
  for (const auto& in : c.inputs) out.push_back(in.name);
  return out;
}

std::vector<std::string> output_columns(const Config& c) {
  std::vector<std::string> out;
  const Eigen::Index p = c.plant.p();
  for (Eigen::Index j = 0; j < p; ++j) out.push_back(p == 1 ? "y" : "y" + std::to_string(j + 1));
  return out;
}

std::vector<std::string> residual_columns(const Config& c) {
  std::vector<std::string> out;
  const Eigen::Index p = c.plant.p();
  for (const auto& o : c.observers)
    for (Eigen::Index j = 0; j < p; ++j) out.push_back(p == 1 ? "r_" + o.name : "r_" + o.name + "_" + std::to_string(j + 1));
  return out;
}

std::vector<std::string> alarm_columns(const Config& c) {
  std::vector<std::string> out;
  for (const auto& o : c.observers) out.push_back("alarm_" + o.name);
  for (const auto& o : c.observers) out.push_back("confirmed_" + o.name);
  return out;
}

MovingRms::MovingRms(int window) : window_(std::size_t(window)) {
  if (window < 1) detail::raise("rms_window", "must be >= 1, got ", window);
}

double MovingRms::operator()(double x) {
  const double q = x * x;
  sum_ += q;
  if (squares_.size() < window_) {
    squares_.push_back(q);
  } else {
    sum_ -= squares_[next_];
    squares_[next_] = q;
    next_ = (next_ + 1) % window_;
  }
  if (++steps_ % 4096 == 0) {  // the running sum re-added, so rounding does not accumulate
    sum_ = 0;
    for (double s : squares_) sum_ += s;
  }
  return std::sqrt(std::max(0.0, sum_) / double(squares_.size()));
}

std::vector<double> moving_rms(const std::vector<double>& x, int window) {
  MovingRms rms(window);
  std::vector<double> out;
  out.reserve(x.size());
  for (double v : x) out.push_back(rms(v));
  return out;
}

void draw_disturbance_phases(Config& c, std::uint64_t seed) {
  UniformNoise phase(seed ^ 0xA5A5A5A5A5A5A5A5ull);
  for (auto& d : c.disturbances)
    if (d.signal.kind == Signal::Kind::Sine) d.signal.phase = 2 * pi * phase.unit();
}

double fault_value(const std::vector<FaultSegment>& segments, int k) {
  for (const auto& s : segments) {
    if (k < s.from || k > s.to) continue;
    if (s.to == s.from) return s.start;
    const double t = double(k - s.from) / double(s.to - s.from);
    return (1 - t) * s.start + t * s.end;  // exact at both ends
  }
  return 0.0;
}

namespace {

/// Plant and observers without evaluation: the residuals of one seed.
SimulationRun run_only(const Config& c, const Scenario& sc, std::uint64_t seed);

}  // namespace

std::vector<std::uint64_t> calibration_seeds(const Scenario& sc, std::uint64_t seed) {
  if (!sc.rule.seeds.empty()) return sc.rule.seeds;
  return {seed + 1, seed + 2, seed + 3};
}

std::vector<double> observer_thresholds(const Config& c, const Scenario& sc, std::uint64_t seed) {
  if (sc.rule.kind == ThresholdRule::Kind::Fixed) return std::vector<double>(c.observers.size(), sc.threshold);
  const std::vector<std::uint64_t> seeds = calibration_seeds(sc, seed);
  Scenario fault_free = sc;
  for (auto& f : fault_free.faults) f.clear();
  // The pooled fault-free values after the transient, streamed into the rule.
  const std::size_t pooled = seeds.size() * std::size_t(std::max(0, c.samples - c.transient));
  std::vector<ThresholdCalibration> calibration(c.observers.size(), ThresholdCalibration(sc.rule, pooled));
  const auto model = nominal_model(c.plant);
  for (std::uint64_t s : seeds) {
    ScenarioStepper plant(c, fault_free, s);
    std::vector<DynamicObserver<>> observers;
    std::vector<MovingRms> rms;
    for (const auto& spec : c.observers) observers.emplace_back(model, spec.gains), rms.emplace_back(c.rms_window);
    while (plant.next()) {
      for (std::size_t i = 0; i < observers.size(); ++i) {
        const double norm = observers[i].step(plant.u(), plant.y()).norm();
        if (!std::isfinite(norm))
          detail::raise("observers." + c.observers[i].name, "residual is not finite at k = ", plant.k(),
                        " of the fault-free calibration run (seed ", s, ")");
        const double v = c.rms_window > 1 ? rms[i](norm) : norm;
        if (plant.k() >= c.transient) calibration[i].add(v);
      }
    }
  }
  std::vector<double> t;
  for (const auto& cal : calibration) t.push_back(cal.threshold());
  return t;
}

FaultResidual::FaultResidual(const Config& c, const Scenario& sc, const DynamicGains& gains) {
  const auto e = error_dynamics(nominal_model(c.plant), gains);
  const double rho = spectral_radius(e.A);
  if (!strictly_stable(rho)) return;  // no settling to speak of: the run says it diverges
  const Eigen::Index nf = e.Bf.cols();
  // Past the run's end: until ρ^j < 1e-9 (the state's decay), at most 10^6 samples.
  const long horizon = long(std::min(1e6, std::ceil(std::log(1e-9) / std::log(std::max(rho, 1e-3)))));
  VectorXd x = VectorXd::Zero(e.states()), next(e.states()), f(nf), r(e.C.rows());
  bool seen = false, was_faulty = false;
  for (long k = 0; k < long(c.samples) + horizon; ++k) {
    bool faulty = false;
    for (Eigen::Index j = 0; j < nf; ++j) {
      f(j) = k < c.samples ? fault_value(sc.faults[std::size_t(j)], int(k)) : 0.0;
      faulty = faulty || f(j) != 0.0;
    }
    seen = seen || faulty;
    if (!seen) continue;  // nothing yet: x stays 0
    if (!faulty) {
      if (was_faulty) later_max_.emplace_back();  // a stretch starts after each fault, until the next
      r.noalias() = e.C * x;
      r.noalias() += e.Df * f;
      later_max_.back().push_back(r.norm());
    }
    was_faulty = faulty;
    next.noalias() = e.A * x;
    next.noalias() += e.Bf * f;
    x.swap(next);
  }
  for (auto& stretch : later_max_)  // from each sample on: the largest still to come
    for (std::size_t j = stretch.size(); j-- > 1;) stretch[j - 1] = std::max(stretch[j - 1], stretch[j]);
}

std::size_t FaultResidual::tail(double threshold) const {
  std::size_t longest = 0;
  for (const auto& stretch : later_max_) {
    // later_max is non-increasing: the samples above threshold/2 from some point on are none
    const auto end = std::partition_point(stretch.begin(), stretch.end(), [&](double m) { return m > 0.5 * threshold; });
    longest = std::max(longest, std::size_t(end - stretch.begin()));
  }
  return longest;
}

std::vector<FaultResidual> fault_residuals(const Config& c, const Scenario& sc) {
  std::vector<FaultResidual> out;
  for (const auto& o : c.observers) out.emplace_back(c, sc, o.gains);
  return out;
}

SimulationRun simulate(const Config& c, const Scenario& sc, std::uint64_t seed, std::size_t consecutive,
                       const std::vector<FaultResidual>* fault) {
  SimulationRun run = run_only(c, sc, seed);
  const auto own = fault ? std::vector<FaultResidual>{} : fault_residuals(c, sc);
  if (!fault) fault = &own;
  const auto thresholds = observer_thresholds(c, sc, seed);
  std::vector<AlarmEvaluator> eval(run.observers.size(),
                                   AlarmEvaluator(std::size_t(run.f.cols()), std::size_t(c.transient), consecutive, std::size_t(c.recovery)));
  std::vector<bool> active(std::size_t(run.f.cols()));
  for (std::size_t i = 0; i < run.observers.size(); ++i) {
    if (!(thresholds[i] >= 0) || !std::isfinite(thresholds[i]))
      detail::raise("threshold", "observer '", run.observers[i].name, "': must be finite and >= 0, got ", thresholds[i]);
    run.observers[i].threshold = thresholds[i];
    run.observers[i].alarm.resize(run.k.size());
    run.observers[i].fault_tail = fault->at(i).tail(thresholds[i]);
    eval[i].count_false_alarms_within(run.observers[i].fault_tail);
  }
  for (Eigen::Index k = 0; k < run.f.rows(); ++k) {
    for (Eigen::Index j = 0; j < run.f.cols(); ++j) active[std::size_t(j)] = run.f(k, j) != 0.0;
    for (std::size_t i = 0; i < run.observers.size(); ++i) {
      auto& o = run.observers[i];
      const bool alarm = o.r_norm[std::size_t(k)] > o.threshold;
      o.alarm[std::size_t(k)] = alarm;
      eval[i].add(alarm, active);
    }
  }
  for (std::size_t i = 0; i < run.observers.size(); ++i) {
    auto& o = run.observers[i];
    o.rates = eval[i].rates();
    o.channel_missed = eval[i].channel_missed();
    o.events = eval[i].events();
    o.longest_tail = eval[i].longest_tail();
    o.tail_false_alarms = eval[i].tail_false_alarms();
    o.fault_tail_false_alarms = eval[i].false_alarms_within();
  }
  return run;
}

namespace {

SimulationRun run_only(const Config& c, const Scenario& sc, std::uint64_t seed) {
  const int N = c.samples;
  const auto& P = c.plant;
  SimulationRun run;
  run.scenario = sc.name;
  run.threshold = sc.threshold;
  run.seed = seed;
  run.u.resize(N, P.nu());
  run.d.resize(N, P.q());
  run.f.resize(N, P.nf());
  run.y.resize(N, P.p());
  run.d_star.resize(N, P.n() + 1 + P.q());
  run.fault_active.assign(std::size_t(N), false);
  ScenarioStepper plant(c, sc, seed);
  while (plant.next()) {
    const int k = plant.k();
    run.k.push_back(k);
    run.t.push_back(k * c.sample_time);
    run.u.row(k) = plant.u().transpose();
    run.d.row(k) = plant.d().transpose();
    run.f.row(k) = plant.f().transpose();
    run.y.row(k) = plant.y().transpose();
    run.d_star.row(k) = plant.d_star().transpose();
    for (bool a : plant.active()) run.fault_active[std::size_t(k)] = run.fault_active[std::size_t(k)] || a;
  }
  VectorXd u(P.nu());

  const auto model = nominal_model(P);
  for (const auto& spec : c.observers) {
    ObserverRun o;
    o.name = spec.name;
    o.spectral_radius = spectral_radius(error_dynamics(model, spec.gains).A);
    DynamicObserver<> obs(model, spec.gains);
    o.r.resize(N, P.p());
    VectorXd y(P.p());
    for (int k = 0; k < N; ++k) {
      u = run.u.row(k).transpose();
      y = run.y.row(k).transpose();
      o.r.row(k) = obs.step(u, y).transpose();
      const double norm = o.r.row(k).norm();
      if (!std::isfinite(norm))
        detail::raise("observers." + spec.name, "residual is not finite at k = ", k, " (rho(A~) = ",
                      o.spectral_radius, ")");
      o.r_norm.push_back(norm);
    }
    if (c.rms_window > 1) o.r_norm = moving_rms(o.r_norm, c.rms_window);
    run.observers.push_back(std::move(o));
  }
  return run;
}

}  // namespace

StreamedRun simulate_to_file(const Config& c, const Scenario& sc, std::uint64_t seed, std::size_t consecutive,
                             const std::filesystem::path& csv, bool with_disturbances) {
  OutputFile file(csv);
  auto run = simulate_to_file(c, sc, seed, consecutive, file, with_disturbances);
  file.commit();
  return run;
}

StreamedRun simulate_to_file(const Config& c, const Scenario& sc, std::uint64_t seed, std::size_t consecutive,
                             OutputFile& file, bool with_disturbances) {
  StreamingEvaluationOptions eo;
  eo.thresholds = observer_thresholds(c, sc, seed);
  eo.fault_channels = std::size_t(c.plant.nf());
  eo.transient = std::size_t(c.transient);
  eo.rms_window = c.rms_window;
  eo.recovery = std::size_t(c.recovery);
  eo.sample_time = c.sample_time;
  eo.consecutive = consecutive;
  for (std::size_t i = 0; i < c.observers.size(); ++i)
    eo.fault_tails.push_back(FaultResidual(c, sc, c.observers[i].gains).tail(eo.thresholds[i]));
  StreamingEvaluation evaluation(c, eo);
  CsvRowWriter out(file.stream());
  out.text("k");
  out.text("t");
  const Eigen::Index p = c.plant.p();
  for (const auto& name : input_columns(c)) out.text(name);
  for (const auto& name : output_columns(c)) out.text(name);
  for (const auto& f : c.fault_names) out.text(f);
  for (const auto& r : residual_columns(c)) out.text(r);
  for (const auto& a : alarm_columns(c)) out.text(a);
  if (with_disturbances)
    for (const auto& d : c.disturbances) out.text(d.name);
  out.end_row();
  ScenarioStepper plant(c, sc, seed);
  while (plant.next()) {
    const double t = plant.k() * c.sample_time;
    if (const auto bad = evaluation.add(t, plant.u(), plant.y(), plant.active()))
      detail::raise("observers." + c.observers[*bad].name, "residual is not finite at k = ", plant.k(), " (rho(A~) = ",
                    evaluation.evaluations()[*bad].spectral_radius, ")");
    out.index(std::size_t(plant.k()));
    out.number(t);
    for (Eigen::Index j = 0; j < plant.u().size(); ++j) out.number(plant.u()(j));
    for (Eigen::Index j = 0; j < p; ++j) out.number(plant.y()(j) * c.output_scales(j));  // as a sensor measures it
    for (Eigen::Index j = 0; j < plant.f().size(); ++j) out.number(plant.f()(j));
    for (std::size_t i = 0; i < c.observers.size(); ++i)
      for (Eigen::Index j = 0; j < p; ++j) out.number(evaluation.residual(i)(j));
    write_alarm_cells(out, evaluation, c.observers.size());
    if (with_disturbances)
      for (Eigen::Index j = 0; j < plant.d().size(); ++j) out.number(plant.d()(j));
    out.end_row();
  }
  return {sc.name, seed, evaluation.evaluations(),
          evaluation.figure("Residuals, scenario " + sc.name + " (seed " + std::to_string(seed) + ")")};
}

}  // namespace sfd::app
