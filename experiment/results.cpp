#include "experiment/results.h"

#include <fstream>
#include <map>
#include <stdexcept>

namespace saccade::experiment {
namespace {

using nlohmann::json;

/// The options every session of the experiment starts from (the method's; the pushes and the
/// recogniser are set per stage).
json SessionOptionsJson(const Method& method) {
  LearningOptions learning;
  sim::TeacherOptions teacher;
  method.Apply(learning, teacher);
  return OptionsJson(learning);
}

const char* SeenName(IdleLook::Seen seen) { return seen == IdleLook::Seen::kNoObject ? "no object" : "tested object"; }

json PerRepresentation(const std::array<double, kNumRepresentations>& values) {
  json out = json::object();
  for (size_t r = 0; r < kNumRepresentations; ++r) out[RepresentationName(static_cast<Representation>(r))] = values[r];
  return out;
}
json PerRepresentation(const std::array<int, kNumRepresentations>& values) {
  json out = json::object();
  for (size_t r = 0; r < kNumRepresentations; ++r) out[RepresentationName(static_cast<Representation>(r))] = values[r];
  return out;
}

json TrialJson(const ExperimentTrial& t) {
  return {{"object", t.object},
          {"chosen_by", ChosenByName(t.chosen_by)},
          {"step", t.step},
          {"representation", RepresentationName(t.representation)},
          {"truth", t.object},
          {"answer", t.answer},
          {"distance", t.distance},
          {"features", t.features},
          {"correct", t.correct},
          {"unconfirmed", t.unconfirmed},
          {"recognised_from", t.recognised_from},
          {"message", t.message}};
}

json LearnedJson(const ExperimentLearned& l) {
  return {{"object", l.object},
          {"moves", l.moves},
          {"validated_moves", l.validated_moves},
          {"shown_by_a_move", l.shown},
          {"messages", l.messages},
          {"features", PerRepresentation(l.features)},
          {"features_after_3", PerRepresentation(l.features_after_3)},
          {"error", l.error}};
}

// Reads a field, naming the document and the field when it is missing or of another type.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  template <typename T>
  T Get(const json& j, const char* key) const {
    try {
      return j.at(key).get<T>();
    } catch (const json::exception& e) {
      throw std::runtime_error(source_ + ": not a results.json of saccade experiment: '" + key + "': " + e.what());
    }
  }
  const json& At(const json& j, const char* key) const {
    if (!j.is_object() || !j.contains(key))
      throw std::runtime_error(source_ + ": not a results.json of saccade experiment: no '" + key + "'");
    return j.at(key);
  }
  Representation Rep(const json& j) const {
    const auto name = Get<std::string>(j, "representation");
    const auto r = RepresentationFromName(name);
    if (!r) throw std::runtime_error(source_ + ": unknown representation '" + name + "'");
    return *r;
  }
  template <typename T>
  std::array<T, kNumRepresentations> PerRep(const json& j, const char* key) const {
    std::array<T, kNumRepresentations> out{};
    const json& per = At(j, key);
    for (size_t r = 0; r < kNumRepresentations; ++r)
      out[r] = Get<T>(per, RepresentationName(static_cast<Representation>(r)));
    return out;
  }
  const std::string& Source() const { return source_; }

 private:
  std::string source_;
};

}  // namespace

json ToJson(const SeedRun& run) {
  const ExperimentOptions& o = run.options;
  const ExperimentResult& r = run.result;
  json additions = json::object();
  for (const AdditionInfo& info : Additions()) additions[info.name] = o.method.Has(info.addition);
  json rates = json::object();
  for (size_t rep = 0; rep < kNumRepresentations; ++rep)
    rates[RepresentationName(static_cast<Representation>(rep))] = r.rate[rep];
  json trials = json::array();
  std::array<std::map<std::string, std::map<std::string, int>>, kNumRepresentations> confusion;
  for (const auto& t : r.trials) {
    trials.push_back(TrialJson(t));
    if (t.step >= 1) confusion[static_cast<size_t>(t.representation)][t.object][t.answer] += 1;  // after the moves
  }
  json confusion_json = json::object();
  for (size_t rep = 0; rep < kNumRepresentations; ++rep)
    confusion_json[RepresentationName(static_cast<Representation>(rep))] = confusion[rep];
  json learned = json::array();
  for (const auto& l : r.learning.objects) learned.push_back(LearnedJson(l));
  json looks = json::array();
  for (const auto& l : r.idle_looks) {
    looks.push_back({{"set", l.set},
                     {"seen", SeenName(l.seen)},
                     {"object", l.object},
                     {"hypothesis_points", l.hypothesis_points},
                     {"fixation", {l.fixation.x(), l.fixation.y(), l.fixation.z()}}});
  }
  return {{"protocol",
           {{"objects", o.objects},
            {"seed", o.seed},
            {"set_size", o.set_size},
            {"learn_pushes", o.learn_pushes},
            {"test_pushes", o.test_pushes},
            {"vocabulary_words", o.vocabulary_words},
            {"clearance_m", o.clearance},
            {"yaw_spread_rad", o.yaw_spread},
            {"looked_radius_m", o.looked_radius}}},
          {"method", o.method.Name()},
          {"additions", additions},
          {"session_options", SessionOptionsJson(o.method)},
          {"recognition_rate", rates},
          {"features_after_last_push", PerRepresentation(r.features_after_last_push)},
          {"learning_features_after_last_push", PerRepresentation(r.learning.features)},
          {"learning_features_after_3_pushes", PerRepresentation(r.learning.features_after_3)},
          {"tested", r.tested},
          {"chosen_by",
           {{ChosenByName(ChosenBy::kRobot), r.TrialsChosenBy(ChosenBy::kRobot)},
            {ChosenByName(ChosenBy::kTeacher), r.TrialsChosenBy(ChosenBy::kTeacher)}}},
          {"idle_looks",
           {{"no_object", r.IdleLooks(IdleLook::Seen::kNoObject)},
            {"tested_object", r.IdleLooks(IdleLook::Seen::kTestedObject)},
            {"looks", looks}}},
          {"learned", learned},
          {"learned_facing_rad", r.learning.facing},
          {"learned_from", o.learned ? json(o.learned->database) : json(nullptr)},
          {"confusion_after_pushes", confusion_json},
          {"trials", trials},
          {"stage_seconds", r.stage_seconds},
          {"wall_seconds", run.wall_seconds}};
}

SeedRun SeedRunFromJson(const json& doc, const std::string& source) {
  const Reader in(source);
  SeedRun run;
  ExperimentOptions& o = run.options;
  const json& protocol = in.At(doc, "protocol");
  o.objects = in.Get<std::vector<std::string>>(protocol, "objects");
  o.seed = in.Get<uint64_t>(protocol, "seed");
  o.set_size = in.Get<int>(protocol, "set_size");
  o.learn_pushes = in.Get<int>(protocol, "learn_pushes");
  o.test_pushes = in.Get<int>(protocol, "test_pushes");
  o.vocabulary_words = in.Get<int>(protocol, "vocabulary_words");
  o.clearance = in.Get<double>(protocol, "clearance_m");
  o.yaw_spread = in.Get<double>(protocol, "yaw_spread_rad");
  o.looked_radius = in.Get<double>(protocol, "looked_radius_m");
  const json& additions = in.At(doc, "additions");
  for (const AdditionInfo& info : Additions())
    if (!in.Get<bool>(additions, info.name)) o.method.TurnOff(info.addition);
  if (in.Get<std::string>(doc, "method") != o.method.Name())
    throw std::runtime_error(source + ": 'method' does not match 'additions'");

  ExperimentResult& r = run.result;
  const json& rates = in.At(doc, "recognition_rate");
  for (size_t rep = 0; rep < kNumRepresentations; ++rep)
    r.rate[rep] = in.Get<std::vector<double>>(rates, RepresentationName(static_cast<Representation>(rep)));
  r.features_after_last_push = in.PerRep<double>(doc, "features_after_last_push");
  r.learning.features = in.PerRep<double>(doc, "learning_features_after_last_push");
  r.learning.features_after_3 = in.PerRep<double>(doc, "learning_features_after_3_pushes");
  r.tested = in.Get<int>(doc, "tested");
  for (const json& t : in.At(doc, "trials")) {
    ExperimentTrial trial;
    trial.object = in.Get<std::string>(t, "object");
    const auto chosen = in.Get<std::string>(t, "chosen_by");
    if (chosen != "robot" && chosen != "teacher") throw std::runtime_error(source + ": chosen_by '" + chosen + "'");
    trial.chosen_by = chosen == "robot" ? ChosenBy::kRobot : ChosenBy::kTeacher;
    trial.step = in.Get<int>(t, "step");
    trial.representation = in.Rep(t);
    trial.answer = in.Get<std::string>(t, "answer");
    trial.distance = in.Get<double>(t, "distance");
    trial.features = in.Get<int>(t, "features");
    trial.correct = in.Get<bool>(t, "correct");
    trial.unconfirmed = in.Get<bool>(t, "unconfirmed");
    trial.recognised_from = in.Get<std::string>(t, "recognised_from");
    trial.message = in.Get<std::string>(t, "message");
    if (trial.step < 0 || trial.step > o.test_pushes)
      throw std::runtime_error(source + ": a trial's step " + std::to_string(trial.step) + " is out of range");
    r.trials.push_back(std::move(trial));
  }
  for (const json& l : in.At(doc, "learned")) {
    ExperimentLearned learned;
    learned.object = in.Get<std::string>(l, "object");
    learned.moves = in.Get<int>(l, "moves");
    learned.validated_moves = in.Get<int>(l, "validated_moves");
    learned.shown = in.Get<bool>(l, "shown_by_a_move");
    learned.messages = in.Get<std::vector<std::string>>(l, "messages");
    learned.features = in.PerRep<int>(l, "features");
    learned.features_after_3 = in.PerRep<int>(l, "features_after_3");
    learned.error = in.Get<std::string>(l, "error");
    r.learning.objects.push_back(std::move(learned));
  }
  for (const json& l : in.At(in.At(doc, "idle_looks"), "looks")) {
    IdleLook look;
    look.set = in.Get<int>(l, "set");
    const auto seen = in.Get<std::string>(l, "seen");
    if (seen != SeenName(IdleLook::Seen::kNoObject) && seen != SeenName(IdleLook::Seen::kTestedObject))
      throw std::runtime_error(source + ": an idle look saw '" + seen + "'");
    look.seen = seen == SeenName(IdleLook::Seen::kNoObject) ? IdleLook::Seen::kNoObject : IdleLook::Seen::kTestedObject;
    look.object = in.Get<std::string>(l, "object");
    look.hypothesis_points = in.Get<int>(l, "hypothesis_points");
    const auto fixation = in.Get<std::array<double, 3>>(l, "fixation");
    look.fixation = Eigen::Vector3d(fixation[0], fixation[1], fixation[2]);
    r.idle_looks.push_back(look);
  }
  // Optional: a results.json without it pools as any other, but cannot be recognised on again.
  if (doc.contains("learned_facing_rad"))
    r.learning.facing = in.Get<std::map<std::string, double>>(doc, "learned_facing_rad");
  r.stage_seconds = in.Get<std::map<std::string, double>>(doc, "stage_seconds");
  run.wall_seconds = in.Get<double>(doc, "wall_seconds");
  return run;
}

SeedRun ReadSeedRun(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  return SeedRunFromJson(doc, path);
}

}  // namespace saccade::experiment
