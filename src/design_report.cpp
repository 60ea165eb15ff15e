#include "sfd_app/design_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sfd_app/onsets.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/summary.hpp"

namespace sfd::app {

namespace {

/// "J* = …, J/J* = …" where J* bounds J, else why there is no bound; flags an
/// index the level-set test could not certify.
std::string bound_text(const sfd::design::DesignReport& r, bool with_limit) {
  char line[160];
  if (r.no_bound.empty() && with_limit)
    std::snprintf(line, sizeof line, "J* = %.6f, J/J* = %.7f", r.limit.value, r.ratio);
  else if (r.no_bound.empty())
    std::snprintf(line, sizeof line, "J/J* = %.5f", r.ratio);
  else
    std::snprintf(line, sizeof line, "no bound J* (%s)", r.no_bound.c_str());
  std::string out = line;
  if (!r.index.hinf.certified || !r.index.hminus.certified || (r.no_bound.empty() && !r.limit.certified))
    out += " [NOT certified: the level-set test failed; these are a sweep's values]";
  return out;
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "sfd-design: warning: %s\n", w.c_str());
}

nlohmann::json bound_record(const sfd::design::DesignReport& r) {
  return r.no_bound.empty() ? nlohmann::json(true) : nlohmann::json(r.no_bound);
}

nlohmann::json ratio_record(const sfd::design::DesignReport& r) {
  return r.no_bound.empty() ? nlohmann::json(r.ratio) : nlohmann::json();
}

/// "12.34%" of a rate in percent, or "-" where it has no samples to count (NaN).
std::string rate_or_dash(double percent) {
  if (std::isnan(percent)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%%", percent);
  return text;
}

/// The same for a rate in [0, 1] of a record with `samples` samples (no faulty sample in it, say).
std::string percent_or_dash(double rate, double samples) {
  return rate_or_dash(samples > 0 ? 100 * rate : std::numeric_limits<double>::quiet_NaN());
}

/// A table: a row per observer (and per published reference), the mean missed
/// and false rates of every scenario, their sum, and the mean delay to the first
/// of 5 alarms in a row per fault event.
void print_table(const char* title, const std::vector<ScenarioEvaluation>& ev, std::size_t seed_count) {
  if (ev.empty()) return;
  std::printf("  %-16s", title);
  for (const auto& e : ev) std::printf(" %17s", e.scenario.name.c_str());
  std::printf(" %8s  %s\n", "", "delay to 5 alarms in a row [samples]");
  std::printf("  %-16s", "observer");
  for (std::size_t s = 0; s < ev.size(); ++s) std::printf(" %8s %8s", "missed", "false");
  std::printf(" %8s ", "sum");
  for (const auto& e : ev)
    for (const auto& name : e.observers.front().events) std::printf(" %16s", name.c_str());
  std::printf("\n");
  // Published figures, when every scenario gives one under the same label.
  for (const auto& ref : ev.front().scenario.references) {
    std::vector<const ReferenceRates*> row;
    for (const auto& e : ev)
      for (const auto& r : e.scenario.references)
        if (r.label == ref.label) row.push_back(&r);
    if (row.size() != ev.size()) continue;
    double sum = 0;
    std::printf("  %-16s", ref.label.c_str());
    for (const auto* r : row) {
      std::printf(" %7.2f%% %7.2f%%", r->missed, r->false_alarms);
      sum += r->missed + r->false_alarms;
    }
    std::printf(" %8.2f\n", sum);
  }
  for (std::size_t i = 0; i < ev.front().observers.size(); ++i) {
    std::printf("  %-16s", ev.front().observers[i].name.c_str());
    for (const auto& e : ev)
      std::printf(" %8s %8s", rate_or_dash(e.observers[i].missed.mean).c_str(),
                  rate_or_dash(e.observers[i].false_alarms.mean).c_str());
    std::printf(" %8.2f ", rate_sum(ev, i));
    for (const auto& e : ev) {
      const auto& o = e.observers[i];
      for (std::size_t k = 0; k < o.events.size(); ++k) {
        char d[96];
        const std::size_t unconfirmed = o.unconfirmed[k], masked = o.masked[k];
        if (masked == seed_count) std::snprintf(d, sizeof d, "masked");
        else if (unconfirmed + masked == seed_count) std::snprintf(d, sizeof d, "never");
        else if (unconfirmed > 0 && masked > 0)
          std::snprintf(d, sizeof d, "%.1f (%zu -, %zu masked)", o.confirmed[k].mean, unconfirmed, masked);
        else if (masked > 0) std::snprintf(d, sizeof d, "%.1f (%zu masked)", o.confirmed[k].mean, masked);
        else if (unconfirmed > 0) std::snprintf(d, sizeof d, "%.1f (%zu -)", o.confirmed[k].mean, unconfirmed);
        else std::snprintf(d, sizeof d, "%.1f", o.confirmed[k].mean);
        std::printf(" %16s", d);
      }
    }
    std::printf("\n");
  }
}

/// Where false alarms are fault residuals still settling: per observer the
/// mean longest tail over the runs and scenarios' and the share of its false
/// alarms inside tails, when any are.
void print_tails(const std::vector<ScenarioEvaluation>& ev, std::size_t consecutive, std::size_t recovery) {
  if (ev.empty()) return;
  // fault_tail, the longest over the scenarios, and the share of the false alarms inside
  std::vector<std::size_t> needed(ev.front().observers.size(), 0), inside(needed.size(), 0), all(needed.size(), 0);
  std::size_t most = 0;
  for (const auto& e : ev)
    for (std::size_t i = 0; i < needed.size(); ++i) {
      needed[i] = std::max(needed[i], e.observers[i].fault_tail);
      inside[i] += e.observers[i].fault_tail_false_alarms;
      all[i] += e.observers[i].false_alarm_count;
      if (e.observers[i].fault_tail_false_alarms > 0) most = std::max(most, e.observers[i].fault_tail);
    }
  if (most > recovery) {
    std::printf("  fault tails (samples after a fault ends that its own residual, noise-free on the nominal model, "
                "stays above r_t/2; share of the false alarms in them):");
    for (std::size_t i = 0; i < needed.size(); ++i)
      std::printf(" %s %zu (%.0f %%);", ev.front().observers[i].name.c_str(), needed[i],
                  all[i] > 0 ? 100.0 * double(inside[i]) / double(all[i]) : 0.0);
    std::printf(" beyond the recovery window of %zu, false alarms there are the fault settling\n", recovery);
  }
  double longest = 0;
  for (const auto& e : ev)
    for (const auto& o : e.observers)
      if (o.tail_false_alarms > 0) longest = std::max(longest, o.tail.max);
  if (longest == 0) return;
  std::printf("  tails (fault-free samples after a fault until %zu quiet in a row: mean of the longest, share of the "
              "false alarms in them):", consecutive);
  for (std::size_t i = 0; i < ev.front().observers.size(); ++i) {
    double tail = 0;
    std::size_t in_tails = 0, all = 0;
    for (const auto& e : ev) {
      tail = std::max(tail, e.observers[i].tail.mean);
      in_tails += e.observers[i].tail_false_alarms;
      all += e.observers[i].false_alarm_count;
    }
    std::printf(" %s %.0f (%.0f %%);", ev.front().observers[i].name.c_str(), tail,
                all > 0 ? 100.0 * double(in_tails) / double(all) : 0.0);
  }
  std::printf(" a recovery window of %.0f leaves the longest out\n", longest);
}

nlohmann::json table_record(const std::vector<ScenarioEvaluation>& ev) {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& e : ev) {
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& ob : e.observers) obs.push_back(observer_stats_record(ob));
    t.push_back({{"scenario", e.scenario.name}, {"observers", obs}, {"references", references_record(e.scenario.references)}});
  }
  return t;
}

}  // namespace

double rate_sum(const std::vector<ScenarioEvaluation>& ev, std::size_t i) {
  double sum = 0;
  for (const auto& e : ev)
    for (double rate : {e.observers[i].missed.mean, e.observers[i].false_alarms.mean})
      if (!std::isnan(rate)) sum += rate;  // a rate without samples counts nothing
  return sum;
}

void print_j_search(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o, const std::string& source) {
  std::printf("frequencies: ");
  for (std::size_t i = 0; i < r.frequencies.size(); ++i) std::printf("%s%.4f", i ? ", " : "", r.frequencies[i]);
  std::printf(" rad/s (%s)\n", source.c_str());
  if (const Eigen::Index p = r.gains.K2.cols(); p > 1) {
    if (o.notches == sfd::design::NotchReach::EveryOutput)
      std::printf("notches: in every output (%lld blocks of K1 per frequency, m = %lld)\n", static_cast<long long>(p),
                  static_cast<long long>(r.gains.K1.rows()));
    else
      std::printf("notches: in one combination of the %lld outputs (m = %lld); a sinusoid at an assigned frequency "
                  "still reaches the residual through the others\n",
                  static_cast<long long>(p), static_cast<long long>(r.gains.K1.rows()));
  }
  const char* method = r.method == sfd::design::DesignMethod::PoleSpace   ? "pole-space"
                       : r.method == sfd::design::DesignMethod::GainSpace ? "gain-space"
                                                                          : "gain-space gradient (nonsmooth BFGS)";
  std::printf("method: %s, %d start(s), seed %llu: %s, %d evaluations, %.3f s\n", method, o.starts, static_cast<unsigned long long>(o.seed), sfd::design::to_string(r.status), r.evaluations,
              r.seconds);
  if (!r.message.empty()) std::printf("note: %s\n", r.message.c_str());
}

void print_j_figures(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o,
                     const std::vector<std::string>& identification_warnings) {
  std::printf("J = %.6f (H-inf,F %.6f at %.4f rad/s, H-,F %.6f at %.4f rad/s), %s\n", r.index.J, r.index.hinf.value,
              r.index.hinf.omega, r.index.hminus.value, r.index.hminus.omega, bound_text(r, true).c_str());
  print_warnings(identification_warnings);
  print_warnings(r.warnings);
  std::printf("rho(A~) = %.6f (rho_max %.6g)\n", r.spectral_radius, o.rho_max);
}

nlohmann::json j_design_summary(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o) {
  return {{"method", sfd::design::to_string(r.method)},
          {"notches", o.notches == sfd::design::NotchReach::EveryOutput ? "every-output" : "one-combination"},
          {"status", sfd::design::to_string(r.status)},
          {"message", r.message},
          {"evaluations", r.evaluations},
          {"seconds", r.seconds},
          {"J", r.index.J},
          {"H_inf_F", extremum_record(r.index.hinf)},
          {"H_minus_F", extremum_record(r.index.hminus)},
          {"J_star", extremum_record(r.limit)},
          {"J_star_bound", bound_record(r)},
          {"J_over_J_star", ratio_record(r)},
          {"rho", r.spectral_radius},
          {"rho_max", o.rho_max},
          {"warnings", r.warnings}};
}

void print_detection_search(const sfd::design::DetectionResult& r, const Training& t,
                            const sfd::design::DetectionOptions& o) {
  const std::string starts = o.start_gains.empty() ? std::to_string(o.starts) + " start(s)"
                             : "the J design and " + std::to_string(o.starts) + " seeded start(s)";
  std::printf("detection objective: %s, %s: %s, %d evaluations, %.1f s\n", t.description.c_str(), starts.c_str(),
              sfd::design::to_string(r.status), r.evaluations, r.seconds);
}

void print_detection_figures(const sfd::design::DetectionResult& r, const Training& t) {
  if (r.missed_weight == 1 && r.false_weight == 1)
    std::printf("  training: missed + false, mean over runs = %.3f points;", r.objective);
  else
    std::printf("  training: %g x missed + %g x false, mean over runs = %.3f points;", r.missed_weight, r.false_weight,
                r.objective);
  for (std::size_t i = 0; i < r.training.size(); ++i)
    std::printf("%s %s %s/%s", i ? "," : "", t.records[i].label.c_str(),
                percent_or_dash(r.training[i].missed, r.training[i].faulty).c_str(),
                percent_or_dash(r.training[i].false_alarms, r.training[i].fault_free).c_str());
  const char* separator = "; at the target false rate, r_t:";
  for (std::size_t i = 0; i < r.training.size(); ++i)
    if (t.records[i].false_rate) {
      std::printf("%s %s %.5g", separator, t.records[i].label.c_str(), r.training[i].threshold);
      separator = ",";
    }
  std::printf("\n  notches:");
  for (std::size_t i = 0; i < r.notch_frequencies.size(); ++i)
    std::printf(" %.4f rad/s radius %.5f;", r.notch_frequencies[i], r.notch_radii[i]);
  std::printf(" %s, rho(A~) = %.6f\n", bound_text(r, false).c_str(), r.spectral_radius);
  print_warnings(r.warnings);
}

nlohmann::json detection_summary(const sfd::design::DetectionResult& r, const Training& t) {
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < r.training.size(); ++i) {
    const auto& rates = r.training[i];
    const auto& rec = t.records[i];
    runs.push_back({{"label", rec.label},
                    {"missed_rate", rates.faulty > 0 ? nlohmann::json(rates.missed) : nlohmann::json()},
                    {"false_rate", rates.fault_free > 0 ? nlohmann::json(rates.false_alarms) : nlohmann::json()},
                    {"threshold", rates.threshold},
                    {"target_false_rate", rec.false_rate ? nlohmann::json(*rec.false_rate) : nlohmann::json()}});
  }
  return {{"status", sfd::design::to_string(r.status)},
          {"evaluations", r.evaluations},
          {"seconds", r.seconds},
          {"training", t.description},
          {"training_objective_points", r.objective},
          {"missed_weight", r.missed_weight},
          {"false_weight", r.false_weight},
          {"training_runs", runs},
          {"notch_frequencies", r.notch_frequencies},
          {"notch_radii", r.notch_radii},
          {"J", r.index.J},
          {"H_inf_F", extremum_record(r.index.hinf)},
          {"H_minus_F", extremum_record(r.index.hminus)},
          {"J_star_bound", bound_record(r)},
          {"J_over_J_star", ratio_record(r)},
          {"rho", r.spectral_radius},
          {"warnings", r.warnings}};
}

nlohmann::json detection_gains_record(const sfd::design::DetectionResult& r, const Training& t, int recovery,
                                      const std::vector<std::uint64_t>& evaluation_seeds) {
  return {{"objective", "detection"},
          {"recovery", recovery},
          {"training_noise", t.expected_over ? "expected" : "seeds"},
          {"training_seeds", t.seeds},
          {"evaluation_seeds", evaluation_seeds},
          {"training_objective", r.objective},
          {"missed_weight", r.missed_weight},
          {"false_weight", r.false_weight},
          {"notch_frequencies", r.notch_frequencies},
          {"notch_radii", r.notch_radii}};
}

DesignEvaluation evaluate_observers(const Config& c, const std::vector<std::uint64_t>& seeds, int shift,
                                    int onset_sets) {
  DesignEvaluation ev;
  ev.seeds = seeds;
  ev.shift = shift;
  ev.recovery = std::size_t(c.recovery);
  ev.onset_sets = onset_sets;
  MonteCarloOptions mo;
  mo.seeds = seeds;
  for (const auto& sc : c.scenarios) {
    ev.seen.push_back({sc, monte_carlo(c, sc, mo)});
    for (const auto& one : single_faults(sc, c.fault_names)) ev.single.push_back({one, monte_carlo(c, one, mo)});
  }
  if (onset_sets > 0)
    for (const auto& sc : c.scenarios) ev.random.push_back({sc, random_onsets(c, sc, onset_sets, mo)});
  mo.random_phases = true;
  for (const auto& sc : c.scenarios) {
    const Scenario moved = shifted(sc, shift, c.samples);
    ev.unseen.push_back({moved, monte_carlo(c, moved, mo)});
  }
  return ev;
}

std::vector<double> random_onset_sums(const std::vector<RandomOnsetEvaluation>& ev, std::size_t i) {
  std::vector<double> sums(ev.empty() ? 0 : ev.front().observers[i].missed.size(), 0.0);
  for (const auto& e : ev)
    for (std::size_t set = 0; set < sums.size(); ++set)
      for (double rate : {e.observers[i].missed[set], e.observers[i].false_alarms[set]})
        if (!std::isnan(rate)) sums[set] += rate;  // a rate without samples counts nothing
  return sums;
}

namespace {

void print_random_onsets(const DesignEvaluation& ev) {
  if (ev.random.empty()) return;
  char title[64];
  std::snprintf(title, sizeof title, "random onsets (%d sets)", ev.onset_sets);
  std::printf("  %-24s", title);
  for (const auto& e : ev.random) std::printf(" %17s", e.scenario.name.c_str());
  std::printf("   sum over the sets\n  %-24s", "observer");
  for (std::size_t s = 0; s < ev.random.size(); ++s) std::printf(" %8s %8s", "missed", "false");
  std::printf(" %8s %7s %7s %7s\n", "mean", "min", "max", "p95");
  for (std::size_t i = 0; i < ev.random.front().observers.size(); ++i) {
    std::printf("  %-24s", ev.random.front().observers[i].name.c_str());
    for (const auto& e : ev.random)
      std::printf(" %8s %8s", rate_or_dash(e.observers[i].missed_stats.mean).c_str(),
                  rate_or_dash(e.observers[i].false_stats.mean).c_str());
    const Stats sum = stats(random_onset_sums(ev.random, i));
    std::printf(" %8.2f %7.2f %7.2f %7.2f\n", sum.mean, sum.min, sum.max, sum.p95);
  }
}

}  // namespace

void print_evaluation(const DesignEvaluation& ev, const std::string& training) {
  std::printf("evaluation: mean over seeds %s (training used %s); a delay is the mean over the runs that "
              "confirmed the event, (n -) counts those that did not, (n masked) those whose alarm was already "
              "on at the onset\n",
              seed_ranges(ev.seeds).c_str(), training.c_str());
  print_table("seen scenarios", ev.seen, ev.seeds.size());
  print_tails(ev.seen, MonteCarloOptions{}.consecutive, ev.recovery);
  print_table("one fault alone", ev.single, ev.seeds.size());
  print_table("unseen", ev.unseen, ev.seeds.size());
  std::printf("  unseen: the scenarios with fault onsets moved by %d samples and other disturbance phases\n", ev.shift);
  print_random_onsets(ev);
  const bool each_fault = std::any_of(ev.random.begin(), ev.random.end(), [](const RandomOnsetEvaluation& r) {
    return r.scenario.onset_draw == Scenario::OnsetDraw::EachFault;
  });
  if (!ev.random.empty())
    std::printf("  random onsets: in each set every scenario's %s, and drawn disturbance phases (seeds %llu on), x the "
                "seeds above\n",
                each_fault ? "faults at onsets drawn from its range (each fault at its own where onset_draw says so)"
                           : "fault pattern at an onset drawn from its range",
                static_cast<unsigned long long>(first_random_onset_seed));
  if (!ev.seen.empty()) {
    const std::size_t last = ev.seen.front().observers.size() - 1;
    if (rate_sum(ev.seen, 0) > 0 && rate_sum(ev.unseen, 0) > 0) {
      std::printf("  the detection design's sum is %.1f %% of %s's (unseen %.1f %%",
                  100 * rate_sum(ev.seen, last) / rate_sum(ev.seen, 0), ev.seen.front().observers.front().name.c_str(),
                  100 * rate_sum(ev.unseen, last) / rate_sum(ev.unseen, 0));
      if (!ev.random.empty()) {
        const double first = stats(random_onset_sums(ev.random, 0)).mean;
        if (first > 0)
          std::printf(", random onsets %.1f %%", 100 * stats(random_onset_sums(ev.random, last)).mean / first);
      }
      std::printf(")\n");
    }
  }
}

nlohmann::json evaluation_summary(const DesignEvaluation& ev) {
  return {{"seeds", ev.seeds},
          {"shift", ev.shift},
          {"seen", table_record(ev.seen)},
          {"single_faults", table_record(ev.single)},
          {"unseen", table_record(ev.unseen)},
          {"onset_sets", ev.onset_sets},
          {"random_onsets", random_onsets_record(ev.random)}};
}

nlohmann::json design_record(const sfd::design::DesignReport& shown, const std::string& method,
                             const sfd::design::DesignOptions& o, double sample_time) {
  const FrequencyBand disturbance_band = o.disturbance_band.value_or(FrequencyBand::full(sample_time));
  nlohmann::json poles = nlohmann::json::array();
  for (Eigen::Index i = 0; i < shown.poles.size(); ++i) poles.push_back({shown.poles(i).real(), shown.poles(i).imag()});
  return {{"method", method},
          {"status", sfd::design::to_string(shown.status)},
          {"J", shown.index.J},
          {"J_star", shown.limit.value},
          {"J_over_J_star", ratio_record(shown)},
          {"J_star_bound", bound_record(shown)},
          {"certified", shown.index.hinf.certified && shown.index.hminus.certified &&
                            (!shown.no_bound.empty() || shown.limit.certified)},
          {"warnings", shown.warnings},
          {"H_inf_F", shown.index.hinf.value},
          {"H_inf_F_omega", shown.index.hinf.omega},
          {"H_minus_F", shown.index.hminus.value},
          {"H_minus_F_omega", shown.index.hminus.omega},
          {"fault_band", {o.fault_band.low, o.fault_band.high}},
          {"disturbance_band", {disturbance_band.low, disturbance_band.high}},
          {"rho", shown.spectral_radius},
          {"rho_max", o.rho_max},
          {"poles", poles},
          {"evaluations", shown.evaluations},
          {"seconds", shown.seconds},
          {"seed", o.seed},
          {"starts", o.starts}};
}

}  // namespace sfd::app
