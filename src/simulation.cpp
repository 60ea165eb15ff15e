#include "sfd_app/simulation.hpp"

#include <cmath>
#include <cstdio>

#include "sfd/error_dynamics.hpp"
#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/stability.hpp"
#include "sfd/threshold.hpp"
#include "sfd_app/csv.hpp"

namespace sfd::app {
namespace {

/// SplitMix64: decorrelates the per-signal seeds derived from one user seed.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

MatrixXd signal_matrix(const std::vector<NamedSignal>& sigs, int samples, double T, std::uint64_t seed,
                       std::uint64_t first_stream) {
  MatrixXd M(samples, Eigen::Index(sigs.size()));
  for (std::size_t j = 0; j < sigs.size(); ++j) {
    const auto s = signal_samples(sigs[j].signal, samples, T, stream_seed(seed, first_stream + j));
    M.col(Eigen::Index(j)) = Eigen::Map<const VectorXd>(s.data(), samples);
  }
  return M;
}

}  // namespace

std::vector<double> signal_samples(const Signal& s, int samples, double T, std::uint64_t seed) {
  std::vector<double> out(std::size_t(samples), 0.0);
  UniformNoise noise(seed);
  for (int k = 0; k < samples; ++k) {
    double& v = out[std::size_t(k)];
    switch (s.kind) {
      case Signal::Kind::Off: v = 0; break;
      case Signal::Kind::Constant: v = s.value; break;
      case Signal::Kind::Sine: v = s.offset + s.amplitude * std::sin(s.frequency * T * k + s.phase); break;
      case Signal::Kind::Uniform: v = noise(s.low, s.high); break;
      case Signal::Kind::Csv: v = s.samples[std::size_t(k)]; break;
    }
  }
  return out;
}

MovingRms::MovingRms(int window) {
  if (window < 1) detail::raise("rms_window", "must be >= 1, got ", window);
  squares_.assign(std::size_t(window), 0.0);
}

double MovingRms::operator()(double x) {
  sum_ += x * x;
  sum_ -= squares_[next_];
  squares_[next_] = x * x;
  next_ = (next_ + 1) % squares_.size();
  count_ = std::min(count_ + 1, squares_.size());
  if (++steps_ % 4096 == 0) {
    sum_ = 0;
    for (double q : squares_) sum_ += q;
  }
  return std::sqrt(std::max(0.0, sum_) / double(count_));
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
  std::vector<std::vector<double>> pooled(c.observers.size());
  for (std::uint64_t s : seeds) {
    const auto run = run_only(c, fault_free, s);
    for (std::size_t i = 0; i < run.observers.size(); ++i)
      pooled[i].insert(pooled[i].end(), run.observers[i].r_norm.begin() + c.transient, run.observers[i].r_norm.end());
  }
  std::vector<double> t;
  for (const auto& p : pooled)
    t.push_back(sc.rule.kind == ThresholdRule::Kind::FalseRate ? threshold_for_false_rate(p, sc.rule.value)
                                                               : threshold_from_peak(p, sc.rule.value));
  return t;
}

SimulationRun simulate(const Config& c, const Scenario& sc, std::uint64_t seed, std::size_t consecutive) {
  SimulationRun run = run_only(c, sc, seed);
  const auto thresholds = observer_thresholds(c, sc, seed);
  std::vector<AlarmEvaluator> eval(run.observers.size(),
                                   AlarmEvaluator(std::size_t(run.f.cols()), std::size_t(c.transient), consecutive));
  std::vector<bool> active(std::size_t(run.f.cols()));
  for (std::size_t i = 0; i < run.observers.size(); ++i) {
    if (!(thresholds[i] >= 0) || !std::isfinite(thresholds[i]))
      detail::raise("threshold", "observer '", run.observers[i].name, "': must be finite and >= 0, got ", thresholds[i]);
    run.observers[i].threshold = thresholds[i];
    run.observers[i].alarm.resize(run.k.size());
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
  run.u = signal_matrix(c.inputs, N, c.sample_time, seed, 0);
  run.d = signal_matrix(c.disturbances, N, c.sample_time, seed, 1000);
  run.f.setZero(N, P.nf());
  run.fault_active.assign(std::size_t(N), false);
  for (int k = 0; k < N; ++k) {
    run.k.push_back(k);
    run.t.push_back(k * c.sample_time);
    for (Eigen::Index j = 0; j < P.nf(); ++j) {
      run.f(k, j) = fault_value(sc.faults[std::size_t(j)], k);
      if (run.f(k, j) != 0.0) run.fault_active[std::size_t(k)] = true;
    }
  }

  PlantSimulator<double, DynamicDims> plant(P);
  auto step = plant.make_step();
  run.y.resize(N, P.p());
  run.d_star.resize(N, P.n() + 1 + P.q());
  VectorXd u(P.nu()), d(P.q()), f(P.nf());
  for (int k = 0; k < N; ++k) {
    u = run.u.row(k).transpose();
    d = run.d.row(k).transpose();
    f = run.f.row(k).transpose();
    plant.step(u, d, f, step);
    run.y.row(k) = step.y.transpose();
    run.d_star.row(k) = step.d_star.transpose();
  }

  const auto model = nominal_model(P);
  for (const auto& spec : c.observers) {
    ObserverRun o;
    o.name = spec.name;
    o.spectral_radius = spectral_radius(error_dynamics(model, spec.gains).A);
    Observer<double, Dynamic, Dynamic, Dynamic, Dynamic> obs(model, spec.gains);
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

void write_run_csv(const std::filesystem::path& path, const Config& c, const SimulationRun& run,
                   bool with_disturbances) {
  std::vector<std::string> header{"k", "t"};
  std::vector<std::vector<double>> cols;  // owns the matrix columns
  auto add = [&](const std::string& name, const MatrixXd& M, Eigen::Index j) {
    header.push_back(name);
    cols.emplace_back(M.col(j).data(), M.col(j).data() + M.rows());
  };
  const Eigen::Index p = run.y.cols();
  for (std::size_t j = 0; j < c.inputs.size(); ++j) add(c.inputs[j].name, run.u, Eigen::Index(j));
  for (Eigen::Index j = 0; j < p; ++j) add(p == 1 ? "y" : "y" + std::to_string(j + 1), run.y, j);
  for (std::size_t j = 0; j < c.fault_names.size(); ++j) add(c.fault_names[j], run.f, Eigen::Index(j));
  for (const auto& o : run.observers)
    for (Eigen::Index j = 0; j < p; ++j)
      add(p == 1 ? "r_" + o.name : "r_" + o.name + "_" + std::to_string(j + 1), o.r, j);
  if (with_disturbances)
    for (std::size_t j = 0; j < c.disturbances.size(); ++j) add(c.disturbances[j].name, run.d, Eigen::Index(j));
  std::vector<const std::vector<double>*> ptrs{&run.k, &run.t};
  for (const auto& col : cols) ptrs.push_back(&col);
  write_csv(path, header, ptrs);
}

}  // namespace sfd::app
