#pragma once
// The experiment over several seeds: every cell of Table I pooled over the seeds' trials, with a
// 95 % Wilson score interval (one seed's cell is 20 trials: about +-10 points).

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/results.h"

namespace saccade::experiment {

struct Interval {
  double low = 0, high = 0;
};
/// The Wilson score interval of `successes` in `trials` at normal quantile `z` (1.96: 95 %); [0, 1]
/// for no trials.
Interval WilsonInterval(int successes, int trials, double z = 1.959963984540054);

/// Successes of some trials.
struct Tally {
  int successes = 0, trials = 0;
  void Add(bool success) {
    successes += success;
    ++trials;
  }
  double Rate() const { return trials > 0 ? static_cast<double>(successes) / trials : 0.0; }
  Interval Wilson() const { return WilsonInterval(successes, trials); }
};

/// Per representation, per step (0: the initial hypothesis; k: after move k).
template <typename T>
using PerStep = std::array<std::vector<T>, kNumRepresentations>;

struct Aggregate {
  std::vector<uint64_t> seeds;
  std::string method;                      ///< "paper" or "saccade"
  std::vector<std::string> additions_off;  ///< names of the additions turned off
  std::vector<std::string> objects;        ///< the objects every seed tested
  int test_pushes = 0;
  PerStep<Tally> correct;      ///< right answers
  PerStep<Tally> unconfirmed;  ///< answers from a view whose move was not validated
  PerStep<Tally> none;         ///< no answer ("none")
  PerStep<double> features;    ///< mean features of the representation at the step
  /// Learning: mean features per learned object after the last move and after move 3.
  std::array<double, kNumRepresentations> learned_features{}, learned_features_after_3{};
  int learned = 0, not_learned = 0;
  int chosen_by_robot = 0, chosen_by_teacher = 0;  ///< trials
  /// Right answers apart by who chose the trial (indexed by ChosenBy): the robot's trials are
  /// those of the paper's protocol (the hypothesis it looked at); the teacher's are the objects no
  /// look of the robot landed on, shown by a move: mostly plain, small or hidden ones.
  std::array<PerStep<Tally>, 2> correct_by_chooser;
  int looks_at_no_object = 0, looks_at_tested_object = 0;
  std::map<std::string, PerStep<Tally>> per_object;  ///< right answers per object
  /// Per what the answer is of (ExperimentTrial::recognised_from: "accumulated", "moved
  /// segments", ...): right answers among the trials answered from it.
  std::map<std::string, PerStep<Tally>> by_source;
  std::vector<double> wall_seconds;  ///< per seed
};

/// Pools the seeds' runs. Throws std::invalid_argument when they are not of one protocol (the
/// objects, the pushes, the method) or a seed comes twice.
Aggregate Pool(const std::vector<SeedRun>& runs);

/// aggregate.json: "seeds", "method", "recognition_rate": {representation: [{"rate", "low",
/// "high", "trials"} per step]}, the same apart by who chose the trial
/// ("recognition_rate_by_chooser": {"robot", "teacher"}), the features per step, the shares of
/// answers from unconfirmed views and of "none", what the answers are of ("answers_by_source":
/// {source: {representation: [...]}}), the looks and choices, per-object results across seeds.
nlohmann::json ToJson(const Aggregate& a);

}  // namespace saccade::experiment
