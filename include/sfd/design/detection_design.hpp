#pragma once
/// \file design/detection_design.hpp
/// Detection-oriented design (docs/method.md §6): choose the observer for
/// few missed and few false alarms at the user's threshold — a fixed r_t, or
/// the r_t that gives a target false-alarm rate — measured on recorded or
/// simulated training data, instead of for J = H∞,F / H−,F.
///
/// Search space, one output: the n + m closed-loop poles, as in the pole-space
/// J design, plus optionally the notches of K1 — each assigned frequency's
/// rotation block becomes ρ·R(ω'T) with ρ ∈ [ρmin, 1] and ω' within ±detune of
/// ω, so the zeros may leave the unit circle a little to trade notch depth for
/// a better fault response. Candidates are scored from their poles and notches
/// alone (pole_zero_residual.hpp). The objective is a smooth surrogate of the
/// alarm rates: an alarm counts σ((|r| − r_t)/(s·r_t)) (a logistic step of
/// relative width s, annealed over the `softness` stages). A record that says
/// how much uniform output noise it leaves out (`output_noise`) is instead
/// scored by the rates' expectation over that noise (box_sum_distribution.hpp),
/// which is smooth by itself and stands for infinitely many noise seeds. Each
/// stage is L-BFGS on the objective's exact gradient, then a short COBYLA
/// polish (docs/method.md §6); records with a counted target false rate, which
/// has no useful gradient, are searched by COBYLA alone.
/// Several outputs: an alarm is ‖r(k)‖ > r_t, the output noise stays in the
/// records' y (seeded runs), and the search is over the gains K2, K3, K4 and
/// the notches, by nonsmooth BFGS on the exact gradient of the soft objective
/// (multi_output_residual.hpp); ρ(Ã) ≤ ρmax is a wall no step crosses, and
/// every start is feasible: seeded starts place their poles for one combination
/// of the outputs. Starts run on all cores; each start is independent, so the
/// result does not depend on the number of threads.
/// Compiled once, over run-time sizes, in the sfd::design library.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "../band.hpp"
#include "../detection_objective.hpp"
#include "../plant.hpp"
#include "design_base.hpp"

namespace sfd::design {

struct DetectionProgress {
  int phase = 0;                 ///< 0: the starts; j: adding free zero pair j
  int starts_done = 0, starts = 0;  ///< tasks of this phase done, and how many
  int evaluations = 0;       ///< all starts so far
  double best = 0;           ///< best smoothed objective so far [percentage points]
  double seconds = 0;
};

/// How each stage searches: L-BFGS on the exact gradient with a short COBYLA
/// polish (where the records allow it, else COBYLA), or COBYLA alone (slower;
/// on the paper's example 0.1 points lower, on others higher).
enum class DetectionSearchMethod { Gradient, Cobyla };

struct DetectionOptions : SearchOptions {
  /// One block of K1 per frequency with several outputs: this search moves its
  /// notches (free_zeros), so it promises no exact null, and a block per output
  /// costs it (two-encoder drive: 85.2 against 49.3, docs/method.md §4.2). The
  /// J design's SearchOptions keep EveryOutput.
  DetectionOptions() { notches = NotchReach::OneCombination; }
  DetectionSearchMethod search = DetectionSearchMethod::Gradient;
  bool free_zeros = true;                     ///< let the notches move (radius, detune)
  double zero_radius_min = 0.9;
  double zero_detune = 0.15;                  ///< relative
  int free_zero_pairs = 2;                    ///< extra zero pairs (2 states each), added one by one
  std::vector<double> free_zero_starts{0.04, 0.13, 0.3};  ///< where a new pair starts, as fractions of π/T
  double missed_weight = 1, false_weight = 1;
  std::vector<double> softness{0.3, 0.15, 0.08, 0.04};
  std::vector<double> refine_softness{0.08, 0.04, 0.02};  ///< stages after adding a free pair
  /// Gains to start from besides the seeded starts (K1 that of `frequencies`,
  /// ρ(Ã) ≤ ρmax), e.g. the J design's: a training objective no worse than
  /// theirs is then one search away.
  std::vector<DynamicGains> start_gains;
  unsigned threads = 0;                       ///< 0: all cores
  std::function<void(const DetectionProgress&)> progress;  ///< called from one thread at a time
};

struct DetectionResult : DesignReport {
  std::vector<double> notch_frequencies;  ///< ω of K1's blocks [rad/s]: the assigned ones, then free pairs
  std::vector<double> notch_radii;        ///< ρ of K1's blocks
  int free_pairs_added = 0;               ///< free zero pairs that improved the objective
  double objective = 0;                   ///< weighted hard rates on the training records [percentage points]
  double missed_weight = 1, false_weight = 1;  ///< the weights it was designed with
  std::vector<RecordRates> training;      ///< per record: hard (or expected) rates, and the r_t they used
};

/// Designs gains for few missed and false alarms on `training`.
/// Throws sfd::Error for bad options or records (sizes, non-finite samples,
/// thresholds ≤ 0, no faulty or no fault-free sample at all) and for an
/// unobservable (Al, C). J of the result is reported, not optimised.
DetectionResult design_for_detection(const DynamicModel& model, double sample_time,
                                     const std::vector<DetectionRecord>& training, DetectionOptions options);

/// The same for a model with compile-time sizes.
template <typename Dims>
DetectionResult design_for_detection(const NominalModel<double, Dims>& model, double sample_time,
                                     const std::vector<DetectionRecord>& training, DetectionOptions options) {
  return design_for_detection(dynamic_model(model), sample_time, training, std::move(options));
}

}  // namespace sfd::design
