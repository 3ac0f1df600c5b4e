#include "experiment/aggregate.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace saccade::experiment {
namespace {

using nlohmann::json;

template <typename T>
PerStep<T> Sized(int steps) {
  PerStep<T> out;
  for (auto& v : out) v.assign(static_cast<size_t>(steps), T{});
  return out;
}

json CellJson(const Tally& t) {
  const Interval ci = t.Wilson();
  return {{"rate", t.Rate()}, {"low", ci.low}, {"high", ci.high}, {"successes", t.successes}, {"trials", t.trials}};
}

json TalliesJson(const PerStep<Tally>& tallies) {
  json out = json::object();
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    json cells = json::array();
    for (const Tally& t : tallies[r]) cells.push_back(CellJson(t));
    out[RepresentationName(static_cast<Representation>(r))] = cells;
  }
  return out;
}

void CheckSameProtocol(const SeedRun& first, const SeedRun& run) {
  const auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  const std::string seed = "seed " + std::to_string(run.options.seed);
  if (sorted(run.options.objects) != sorted(first.options.objects))
    throw std::invalid_argument("aggregate: " + seed + " tested other objects than seed " +
                                std::to_string(first.options.seed));
  if (run.options.test_pushes != first.options.test_pushes || run.options.learn_pushes != first.options.learn_pushes ||
      run.options.set_size != first.options.set_size)
    throw std::invalid_argument("aggregate: " + seed + " ran another protocol (pushes or set size)");
  if (run.options.method.Off() != first.options.method.Off())
    throw std::invalid_argument("aggregate: " + seed + " ran another method");
}

}  // namespace

Interval WilsonInterval(int successes, int trials, double z) {
  if (trials <= 0) return {0.0, 1.0};
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Aggregate Pool(const std::vector<SeedRun>& runs) {
  if (runs.empty()) throw std::invalid_argument("aggregate: no seeds");
  Aggregate a;
  const SeedRun& first = runs.front();
  a.method = first.options.method.Name();
  for (Addition off : first.options.method.Off()) a.additions_off.push_back(Info(off).name);
  a.objects = first.options.objects;
  std::sort(a.objects.begin(), a.objects.end());
  a.test_pushes = first.options.test_pushes;
  const int steps = a.test_pushes + 1;
  a.correct = a.unconfirmed = a.none = Sized<Tally>(steps);
  for (PerStep<Tally>& by : a.correct_by_chooser) by = Sized<Tally>(steps);
  a.features = Sized<double>(steps);
  std::set<uint64_t> seen_seeds;
  LearningOutcome learning;  // every seed's objects, pooled for their means (the facing is a seed's own)
  for (const SeedRun& run : runs) {
    CheckSameProtocol(first, run);
    if (!seen_seeds.insert(run.options.seed).second)
      throw std::invalid_argument("aggregate: seed " + std::to_string(run.options.seed) + " comes twice");
    a.seeds.push_back(run.options.seed);
    a.wall_seconds.push_back(run.wall_seconds);
    for (const ExperimentTrial& t : run.result.trials) {
      const auto r = static_cast<size_t>(t.representation);
      const auto k = static_cast<size_t>(t.step);
      a.correct[r][k].Add(t.correct);
      a.correct_by_chooser[static_cast<size_t>(t.chosen_by)][r][k].Add(t.correct);
      a.unconfirmed[r][k].Add(t.unconfirmed && t.answer != "none");
      a.none[r][k].Add(t.answer == "none");
      a.features[r][k] += t.features;
      auto& object = a.per_object[t.object];
      if (object[r].empty()) object = Sized<Tally>(steps);
      object[r][k].Add(t.correct);
      auto& source = a.by_source[t.recognised_from];
      if (source[r].empty()) source = Sized<Tally>(steps);
      source[r][k].Add(t.correct);
    }
    a.chosen_by_robot += run.result.TrialsChosenBy(ChosenBy::kRobot);
    a.chosen_by_teacher += run.result.TrialsChosenBy(ChosenBy::kTeacher);
    a.looks_at_no_object += run.result.IdleLooks(IdleLook::Seen::kNoObject);
    a.looks_at_tested_object += run.result.IdleLooks(IdleLook::Seen::kTestedObject);
    const std::vector<ExperimentLearned>& objects = run.result.learning.objects;
    learning.objects.insert(learning.objects.end(), objects.begin(), objects.end());
  }
  for (size_t r = 0; r < kNumRepresentations; ++r)
    for (size_t k = 0; k < a.features[r].size(); ++k) a.features[r][k] /= std::max(1, a.correct[r][k].trials);
  learning.AverageFeatures();
  a.learned = learning.LearnedCount();
  a.not_learned = static_cast<int>(learning.objects.size()) - a.learned;
  a.learned_features = learning.features;
  a.learned_features_after_3 = learning.features_after_3;
  return a;
}

json ToJson(const Aggregate& a) {
  json features = json::object();
  for (size_t r = 0; r < kNumRepresentations; ++r)
    features[RepresentationName(static_cast<Representation>(r))] = a.features[r];
  json learned = json::object(), learned3 = json::object();
  for (size_t r = 0; r < kNumRepresentations; ++r) {
    learned[RepresentationName(static_cast<Representation>(r))] = a.learned_features[r];
    learned3[RepresentationName(static_cast<Representation>(r))] = a.learned_features_after_3[r];
  }
  json objects = json::object();
  for (const auto& [name, tallies] : a.per_object) objects[name] = TalliesJson(tallies);
  json sources = json::object();
  for (const auto& [name, tallies] : a.by_source) sources[name] = TalliesJson(tallies);
  return {{"seeds", a.seeds},
          {"method", a.method},
          {"additions_off", a.additions_off},
          {"objects", a.objects},
          {"test_pushes", a.test_pushes},
          {"interval", "95 % Wilson score, pooled over the seeds' trials"},
          {"recognition_rate", TalliesJson(a.correct)},
          {"recognition_rate_by_chooser",
           {{ChosenByName(ChosenBy::kRobot), TalliesJson(a.correct_by_chooser[static_cast<size_t>(ChosenBy::kRobot)])},
            {ChosenByName(ChosenBy::kTeacher),
             TalliesJson(a.correct_by_chooser[static_cast<size_t>(ChosenBy::kTeacher)])}}},
          {"features", features},
          {"unconfirmed_answers", TalliesJson(a.unconfirmed)},
          {"none_answers", TalliesJson(a.none)},
          {"answers_by_source", sources},
          {"learning",
           {{"learned", a.learned},
            {"not_learned", a.not_learned},
            {"features_after_last_push", learned},
            {"features_after_3_pushes", learned3}}},
          {"trials", {{"chosen_by_robot", a.chosen_by_robot}, {"chosen_by_teacher", a.chosen_by_teacher}}},
          {"idle_looks", {{"no_object", a.looks_at_no_object}, {"tested_object", a.looks_at_tested_object}}},
          {"per_object", objects},
          {"wall_seconds", a.wall_seconds}};
}

}  // namespace saccade::experiment
