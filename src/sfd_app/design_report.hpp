#pragma once
/// \file design_report.hpp
/// What sfd-design prints and writes about its designs: the J design, the
/// detection design with its training, the evaluation tables over seeds, and
/// the records of the gains file and of --summary-json.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/design_setup.hpp"
#include "sfd_app/monte_carlo.hpp"

namespace sfd::app {

/// The frequencies, the search and how it ended.
void print_j_search(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o, const std::string& source);

/// J with its extrema and bound, the warnings (identification's first), ρ(Ã).
void print_j_figures(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o,
                     const std::vector<std::string>& identification_warnings);

nlohmann::json j_design_summary(const sfd::design::DesignResult& r, const sfd::design::DesignOptions& o);

/// "detection objective: …" — the training and how the search ended.
void print_detection_search(const sfd::design::DetectionResult& r, const Training& t,
                            const sfd::design::DetectionOptions& o);

/// The training rates, thresholds, notches and the bound of a detection design.
void print_detection_figures(const sfd::design::DetectionResult& r, const Training& t);

nlohmann::json detection_summary(const sfd::design::DetectionResult& r, const Training& t);

/// The "detection" record of the gains file: how the design was trained and evaluated.
nlohmann::json detection_gains_record(const sfd::design::DetectionResult& r, const Training& t, int recovery,
                                      const std::vector<std::uint64_t>& evaluation_seeds);

/// The mean rates and confirmed delays of every observer on one scenario, over seeds.
struct ScenarioEvaluation {
  Scenario scenario;
  std::vector<ObserverStats> observers;  ///< in the configuration's observer order
};

/// Every observer of `c` on its scenarios at `seeds` ("seen"); on the same
/// scenarios with fault onsets moved by `shift` samples and other disturbance
/// phases ("unseen"); at `onset_sets` random onset sets (monte_carlo.hpp's
/// random_onsets; none for 0); and, for scenarios of several faults, one fault
/// at a time at the seen onsets ("single"), so that one fault's residual tail
/// cannot credit another's alarm.
struct DesignEvaluation {
  std::vector<ScenarioEvaluation> seen, unseen, single;
  std::vector<RandomOnsetEvaluation> random;
  std::vector<std::uint64_t> seeds;
  int shift = 0, onset_sets = 0;
  std::size_t recovery = 0;  ///< the configuration's recovery window
};
DesignEvaluation evaluate_observers(const Config& c, const std::vector<std::uint64_t>& seeds, int shift,
                                    int onset_sets);

/// Observer i's missed + false, summed over the scenarios, in each onset set [percent].
std::vector<double> random_onset_sums(const std::vector<RandomOnsetEvaluation>& ev, std::size_t i);

/// Missed + false of observer i, summed over the scenarios (unrounded means) [percent];
/// a rate no run had samples for (missed in a fault-free scenario) counts nothing.
double rate_sum(const std::vector<ScenarioEvaluation>& ev, std::size_t i);

/// The tables, and how the last observer's sum compares with the first's.
/// `training` names what training used.
void print_evaluation(const DesignEvaluation& ev, const std::string& training);

nlohmann::json evaluation_summary(const DesignEvaluation& ev);

/// The "design" record of the gains file: method, status, certified figures,
/// bands, poles, budget.
nlohmann::json design_record(const sfd::design::DesignReport& shown, const std::string& method,
                             const sfd::design::DesignOptions& o, double sample_time);

}  // namespace sfd::app
