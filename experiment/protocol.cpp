#include "experiment/protocol.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>

#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learned_views.h"
#include "engine/store/store.h"
#include "engine/util/timing.h"

namespace saccade::experiment {
namespace {

using sim::LoadedScene;
using sim::SceneRenderer;

// The hypothesis a teacher pointing at object `id` indicates (in learning only): of those whose
// points mostly show it, the largest; else the one with most points on it (at least 3). -1 when
// none.
int HypothesisOnObject(const LearningSnapshot& s, const cv::Mat& ids, uint16_t id) {
  int best = -1;
  size_t best_size = 0;
  int fallback = -1;
  int fallback_on = 2;
  for (const Hypothesis& h : s.hypotheses) {
    std::map<uint16_t, int> count;
    for (int p : h.points) {
      const cv::Point2f px = s.peripheral.left_px[static_cast<size_t>(p)];
      const int u = std::clamp(static_cast<int>(std::lround(px.x)), 0, ids.cols - 1);
      const int v = std::clamp(static_cast<int>(std::lround(px.y)), 0, ids.rows - 1);
      ++count[ids.at<uint16_t>(v, u)];
    }
    const auto majority =
        std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; });
    if (majority != count.end() && majority->first == id && h.points.size() > best_size) {
      best = h.id;
      best_size = h.points.size();
    }
    if (count[id] > fallback_on) {
      fallback = h.id;
      fallback_on = count[id];
    }
  }
  return best >= 0 ? best : fallback;
}

// The robot's own choice: its largest hypothesis (they come largest first) whose centroid is not
// near a point it has looked at in this arrangement. Null when it has looked at all of them.
const Hypothesis* RobotChoice(const std::vector<Hypothesis>& hypotheses, const std::vector<Eigen::Vector3d>& looked,
                              double radius) {
  for (const Hypothesis& h : hypotheses) {
    const bool seen = std::any_of(looked.begin(), looked.end(),
                                  [&](const Eigen::Vector3d& p) { return (p - h.centroid).norm() < radius; });
    if (!seen) return &h;
  }
  return nullptr;
}

// What the teacher sees the robot looking at: the object covering most of a central disc of both
// foveal images, when it covers at least `min_share` of it; else -1 (the table, the wall).
int ObjectAtFixation(SceneRenderer& renderer, const JointState& q, const ExperimentOptions& options) {
  std::map<uint16_t, int> count;
  int disc_pixels = 0;
  for (CameraId camera : {CameraId::kFovealLeft, CameraId::kFovealRight}) {
    const cv::Mat ids = renderer.RenderIds(q, camera);
    const double r = options.fixation_disc * ids.rows;
    const cv::Point2d centre(0.5 * (ids.cols - 1), 0.5 * (ids.rows - 1));
    for (int v = std::max(0, static_cast<int>(centre.y - r));
         v <= std::min(ids.rows - 1, static_cast<int>(centre.y + r)); ++v)
      for (int u = std::max(0, static_cast<int>(centre.x - r));
           u <= std::min(ids.cols - 1, static_cast<int>(centre.x + r)); ++u) {
        if ((u - centre.x) * (u - centre.x) + (v - centre.y) * (v - centre.y) > r * r) continue;
        ++disc_pixels;
        const uint16_t id = ids.at<uint16_t>(v, u);
        if (id >= sim::ObjectId(0)) ++count[id];
      }
  }
  const auto most = std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; });
  if (most == count.end() || most->second < options.min_fixation_share * disc_pixels) return -1;
  return most->first - sim::ObjectId(0);
}

// Where the sessions' wall time goes: the devices' stages (renders, the teacher), the engine's,
// and what no stage of a snapshot timed (the session's own bookkeeping, the experiment's).
struct Timing {
  double device = 0, engine = 0, wall = 0;
  void Add(const LearningSnapshot& s) {
    for (const auto& t : s.timings) (t.device ? device : engine) += t.ms / 1000.0;
  }
  double Untimed() const { return std::max(0.0, wall - device - engine); }
};

// One session about one object, with its own simulated head, cameras and teacher over the set's
// scene and renderer (the head starts in the scene's posture every time).
class Trial {
 public:
  Trial(const Head& head, const sim::Scene& base, LoadedScene& scene, SceneRenderer& renderer, uint64_t seed,
        const LearningOptions& options, const sim::TeacherOptions& teacher_options, Timing& timing)
      : actuator_(head.model, base.joints),
        cameras_(renderer, actuator_, /*ground_truth=*/false),
        teacher_(scene, renderer, head, actuator_, "", seed, teacher_options),
        session_(head, actuator_, cameras_, teacher_, options),
        timing_(timing) {}
  ~Trial() { timing_.wall += SecondsSince(t0_); }
  Trial(const Trial&) = delete;
  Trial& operator=(const Trial&) = delete;

  // The first view's hypotheses; false (with the error) when the session did not get there.
  bool Perceive(std::string* error, bool ground_truth) {
    cameras_.SetGroundTruth(ground_truth);
    last_ = session_.Step();
    cameras_.SetGroundTruth(false);
    timing_.Add(*last_);
    if (last_->step == LearningStep::kHypotheses) return true;
    *error = last_->error;
    return false;
  }
  // The saccade to hypothesis `id` and the initial hypothesis; false (with the error) when the
  // head could not look there.
  bool Look(int id, std::string* error) {
    session_.Choose(id);
    return StepChecked(error);
  }
  // The teacher shows `object` by a move and the session finds it by what changed, then looks.
  bool Show(const std::string& object, std::string* error) {
    teacher_.SetObject(object);
    if (!session_.FindByMotion()) {
      last_ = session_.Snapshot();
      timing_.Add(*last_);
      *error = last_->step == LearningStep::kFailed
                   ? last_->error
                   : "no peripheral hypothesis on it, and its move was not seen (" + last_->message + ")";
      return false;
    }
    timing_.Add(*session_.Snapshot());
    return StepChecked(error);
  }
  // The teacher moves `object` from now on; the session runs to its end, `on_step` seeing every
  // snapshot. False (with the error) when the session failed.
  template <typename OnStep>
  bool RunTo(const std::string& object, std::string* error, OnStep on_step) {
    teacher_.SetObject(object);
    while (last_->step != LearningStep::kDone && last_->step != LearningStep::kFailed) {
      last_ = session_.Step();
      timing_.Add(*last_);
      on_step(*last_);
    }
    if (last_->step != LearningStep::kFailed) return true;
    *error = last_->error;
    return false;
  }

  const LearningSnapshot& Last() const { return *last_; }
  const sim::SimCameras& Cameras() const { return cameras_; }
  JointState Posture() const { return actuator_.State(); }

 private:
  bool StepChecked(std::string* error) {
    last_ = session_.Step();
    timing_.Add(*last_);
    if (last_->step == LearningStep::kReady) return true;
    *error =
        last_->step == LearningStep::kFailed || last_->step == LearningStep::kPaused ? last_->error : last_->message;
    return false;
  }

  SteadyClock::time_point t0_ = SteadyClock::now();
  sim::SimHead actuator_;
  sim::SimCameras cameras_;
  sim::SimTeacher teacher_;
  LearningSession session_;
  Timing& timing_;
  std::shared_ptr<const LearningSnapshot> last_;
};

size_t LibraryIndex(const sim::MeshLibrary& library, const std::string& reference) {
  const auto& refs = library.references();
  const auto it = std::find(refs.begin(), refs.end(), reference);
  if (it == refs.end()) throw std::logic_error("experiment: a scene object without its mesh");
  return static_cast<size_t>(it - refs.begin());
}

// Deterministic shuffle (Fisher-Yates over a fixed generator).
template <typename T>
void Shuffle(std::vector<T>& v, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<size_t>(rng() % i)]);
}

}  // namespace

const char* ChosenByName(ChosenBy c) { return c == ChosenBy::kRobot ? "robot" : "teacher"; }

int ExperimentResult::TrialsChosenBy(ChosenBy who) const {
  // A trial has a row per step and representation; its initial peripheral row stands for it.
  return static_cast<int>(std::count_if(trials.begin(), trials.end(), [&](const ExperimentTrial& t) {
    return t.step == 0 && t.representation == Representation::kPeripheral && t.chosen_by == who;
  }));
}

int ExperimentResult::IdleLooks(IdleLook::Seen seen) const {
  return static_cast<int>(
      std::count_if(idle_looks.begin(), idle_looks.end(), [&](const IdleLook& l) { return l.seen == seen; }));
}

void ExperimentOptions::Check() const {
  if (objects.empty()) throw std::invalid_argument("experiment: no objects");
  if (set_size < 1) throw std::invalid_argument("experiment: set_size must be at least 1");
  if (learn_pushes < 1 || test_pushes < 1) throw std::invalid_argument("experiment: pushes must be at least 1");
  if (vocabulary_words < 2) throw std::invalid_argument("experiment: vocabulary_words must be at least 2");
  if (!(clearance >= 0)) throw std::invalid_argument("experiment: clearance must not be negative");
  if (!(looked_radius > 0)) throw std::invalid_argument("experiment: looked_radius must be > 0");
  if (!(fixation_disc > 0 && fixation_disc <= 0.5))
    throw std::invalid_argument("experiment: fixation_disc in (0, 0.5]");
  if (!(min_fixation_share > 0 && min_fixation_share <= 1))
    throw std::invalid_argument("experiment: min_fixation_share in (0, 1]");
  if (learned) {
    if (!std::filesystem::exists(learned->database))
      throw std::invalid_argument(learned->database + ": no such database (the learning stage's)");
    for (const auto& ref : objects)
      if (!learned->learning.facing.count(ObjectName(ref)))
        throw std::invalid_argument("experiment: the learning stage did not face '" + ObjectName(ref) + "'");
    // The stored views' hue histograms are compared bin by bin: both methods must describe a view alike.
    const bool chroma_then = learned->method.Has(Addition::kChromaLevels);
    if (chroma_then != method.Has(Addition::kChromaLevels))
      throw std::invalid_argument(learned->database + ": learned with chroma-levels " + (chroma_then ? "on" : "off") +
                                  ", and this method has it " + (chroma_then ? "off" : "on") +
                                  ": the stored views' hue histograms cannot be compared with its own");
    return;
  }
  if (database.empty()) throw std::invalid_argument("experiment: no database file");
  if (std::filesystem::exists(database))
    throw std::invalid_argument(database + ": exists already (the experiment makes a new database)");
}

std::string ObjectName(const std::string& reference) { return std::filesystem::path(reference).filename().string(); }

int LearningOutcome::LearnedCount() const {
  return static_cast<int>(std::count_if(objects.begin(), objects.end(), [](auto& l) { return l.error.empty(); }));
}

void LearningOutcome::AverageFeatures() {
  features = {};
  features_after_3 = {};
  for (const ExperimentLearned& l : objects) {
    if (!l.error.empty()) continue;
    for (size_t r = 0; r < kNumRepresentations; ++r) {
      features[r] += l.features[r];
      features_after_3[r] += l.features_after_3[r];
    }
  }
  const int learned = LearnedCount();
  for (size_t r = 0; r < kNumRepresentations && learned > 0; ++r) {
    features[r] /= learned;
    features_after_3[r] /= learned;
  }
}

namespace {

// The experiment's state across its stages: what the options give, where the head stands, the
// outputs being filled.
class Protocol {
 public:
  Protocol(const Head& head, const sim::Scene& base, const ExperimentOptions& options,
           const std::function<void(const std::string&)>& progress)
      : head_(head),
        base_(base),
        options_(options),
        progress_(progress),
        store_(options.learned ? options.learned->database : options.database,
               options.learned ? ObjectStore::Mode::kReadOnly : ObjectStore::Mode::kCreate) {
    const size_t n = options.objects.size(), size = static_cast<size_t>(options.set_size);
    sets_ = (n + size - 1) / size;
    placement_.clearance = options.clearance;
    options.method.Apply(session_options_, teacher_options_);
  }

  ExperimentResult Run() {
    if (options_.learned) {
      TakeLearnedStage(*options_.learned);
      Recognise(LoadRecogniser());
    } else {
      Learn();
      Recognise(BuildRecogniser());
    }
    return std::move(result_);
  }

 private:
  void Say(const std::string& line) const {
    if (progress_) progress_(line);
  }
  size_t First(size_t set) const { return set * static_cast<size_t>(options_.set_size); }
  size_t Last(size_t set) const { return std::min(options_.objects.size(), First(set) + options_.set_size); }
  double Bearing(const sim::SceneObject& o) const {
    const Eigen::Vector3d p = head_.world_from_base.translation();
    return std::atan2(o.y - p.y(), o.x - p.x());
  }
  // The session's options under the method, for `pushes` moves.
  LearningOptions SessionOptions(int pushes, std::shared_ptr<const Recogniser> recogniser) const {
    LearningOptions lo = session_options_;
    lo.pushes = pushes;
    lo.recogniser = std::move(recogniser);
    return lo;
  }

  void Learn();
  void LearnObject(size_t set, LoadedScene& scene, SceneRenderer& renderer, const sim::MeshLibrary& library, size_t i);
  std::shared_ptr<const Recogniser> BuildRecogniser();
  // The learning stage's outputs, from a stage already run, and its recogniser as stored.
  void TakeLearnedStage(const LearnedStage& stage);
  std::shared_ptr<const Recogniser> LoadRecogniser();
  void Recognise(const std::shared_ptr<const Recogniser>& recogniser);
  LoadedScene RecognitionScene(size_t set, const sim::MeshLibrary& library) const;
  // The robot's trials in one arrangement, then the teacher's for the objects it did not reach.
  void RecogniseSet(size_t set, LoadedScene& scene, SceneRenderer& renderer,
                    const std::shared_ptr<const Recogniser>& recogniser);
  // One trial from the look at the object on: the session runs to its end, the answers recorded.
  void RecordTrial(size_t set, Trial& trial, const std::string& truth, ChosenBy chosen_by, const std::string& failure,
                   const Recogniser& recogniser);

  const Head& head_;
  const sim::Scene& base_;
  const ExperimentOptions& options_;
  const std::function<void(const std::string&)>& progress_;
  ObjectStore store_;
  size_t sets_ = 0;
  sim::RandomSceneOptions placement_;
  LearningOptions session_options_;      // under the method
  sim::TeacherOptions teacher_options_;  // under the method
  std::vector<std::string> order_;       // the recognition's order of the objects
  Timing learn_timing_, test_timing_;
  ExperimentResult result_;
};

void Protocol::Learn() {
  for (size_t set = 0; set < sets_; ++set) {
    const auto t0 = SteadyClock::now();
    const sim::MeshLibrary library(std::vector<std::string>(options_.objects.begin() + static_cast<long>(First(set)),
                                                            options_.objects.begin() + static_cast<long>(Last(set))));
    placement_.objects = static_cast<int>(Last(set) - First(set));
    LoadedScene scene = RandomScene(base_, library, options_.seed * 1000 + set, placement_);
    if (!options_.scenes_dir.empty())
      WriteSceneFile(options_.scenes_dir + "/learn_set_" + std::to_string(set + 1) + ".json", scene.scene);
    SceneRenderer renderer(scene, head_);
    result_.stage_seconds["scenes"] += SecondsSince(t0);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) LearnObject(set, scene, renderer, library, i);
  }
  result_.stage_seconds["learning: devices"] = learn_timing_.device;
  result_.stage_seconds["learning: engine"] = learn_timing_.engine;
  result_.stage_seconds["learning: untimed"] = learn_timing_.Untimed();
  result_.learning.AverageFeatures();
}

void Protocol::LearnObject(size_t set, LoadedScene& scene, SceneRenderer& renderer, const sim::MeshLibrary& library,
                           size_t i) {
  ExperimentLearned learned;
  const sim::SceneObject& object = scene.scene.objects[i];
  learned.object = object.name;
  std::array<int, kNumRepresentations> after3{};
  std::string last_failure;
  std::shared_ptr<const LearningSnapshot> end;
  {
    Trial trial(head_, base_, scene, renderer, options_.seed * 100000 + set * 100 + i,
                SessionOptions(options_.learn_pushes, nullptr), teacher_options_, learn_timing_);
    // The teacher points at the object to teach (as the window's click does): the hypothesis on
    // it, by the first view's ids; one without a hypothesis of its own is shown by a move.
    bool ready = trial.Perceive(&learned.error, /*ground_truth=*/true);
    if (ready) {
      const int chosen = HypothesisOnObject(
          trial.Last(), trial.Cameras().LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids, sim::ObjectId(i));
      learned.shown = chosen < 0;
      ready = learned.shown ? trial.Show(learned.object, &learned.error) : trial.Look(chosen, &learned.error);
    }
    if (ready) {
      auto on_step = [&](const LearningSnapshot& snap) {
        const bool after_move = snap.step == LearningStep::kReady || snap.step == LearningStep::kDone;
        if (snap.moves <= 3 && after_move) after3 = snap.accumulated;
        if (snap.message.find("not validated") != std::string::npos) last_failure = snap.message;
        if (after_move) learned.messages.push_back(snap.message);
      };
      on_step(trial.Last());  // the look
      trial.RunTo(learned.object, &learned.error, on_step);
      end = std::make_shared<LearningSnapshot>(trial.Last());
      learned.moves = end->moves;
      learned.validated_moves = end->validated_moves;
      learned.features = end->accumulated;
      learned.features_after_3 = after3;
    }
  }
  const std::string& reference = options_.objects[First(set) + LibraryIndex(library, object.mesh)];
  result_.learning.facing[ObjectName(reference)] = object.yaw - Bearing(object);
  if (end && end->object && end->object->HasViews() && learned.error.empty()) {
    const auto t0 = SteadyClock::now();
    SessionRecord record;
    record.kind = SessionKind::kSimulated;
    record.source = "experiment seed " + std::to_string(options_.seed) + ", learning set " + std::to_string(set + 1);
    record.parameters = nlohmann::json{{"method", options_.method.Name()},
                                       {"options", OptionsJson(SessionOptions(options_.learn_pushes, nullptr))}}
                            .dump();
    StoreLearnedObject(store_, *end->object, learned.object, record);
    result_.stage_seconds["database"] += SecondsSince(t0);
  } else if (learned.error.empty()) {
    learned.error = "no view was learned: no move was validated (the last: " + last_failure + ")";
  }
  char head_text[120];
  std::snprintf(head_text, sizeof head_text, "learn  set %zu/%zu  %-28s ", set + 1, sets_, learned.object.c_str());
  std::string line = head_text;
  if (learned.shown) line += "(shown by a move) ";
  line += learned.error.empty() ? std::to_string(learned.validated_moves) + " of " + std::to_string(learned.moves) +
                                      " moves validated; features " + std::to_string(learned.features[0]) + " / " +
                                      std::to_string(learned.features[1]) + " / " + std::to_string(learned.features[2])
                                : "not learned: " + learned.error;
  Say(line);
  result_.learning.objects.push_back(learned);
}

std::shared_ptr<const Recogniser> Protocol::BuildRecogniser() {
  // The vocabulary, from every learned feature.
  const auto t0 = SteadyClock::now();
  const cv::Mat descriptors = store_.AllDescriptors();
  VocabularyOptions vo;
  vo.words = std::min(options_.vocabulary_words, std::max(2, descriptors.rows / 4));
  vo.max_descriptors = std::max(vo.max_descriptors, vo.words);
  if (descriptors.rows >= vo.words) store_.SetVocabulary(Vocabulary::Build(descriptors, vo));
  store_.LearnUnknownThresholds();
  auto recogniser = std::make_shared<const Recogniser>(store_.LoadRecogniser());
  result_.stage_seconds["vocabulary"] = SecondsSince(t0);
  Say("vocabulary of " + std::to_string(recogniser->vocabulary.size()) + " words from " +
      std::to_string(descriptors.rows) + " features of " + std::to_string(result_.learning.LearnedCount()) +
      " learned objects");
  return recogniser;
}

void Protocol::TakeLearnedStage(const LearnedStage& stage) { result_.learning = stage.learning; }

std::shared_ptr<const Recogniser> Protocol::LoadRecogniser() {
  const auto t0 = SteadyClock::now();
  auto recogniser = std::make_shared<const Recogniser>(store_.LoadRecogniser());
  result_.stage_seconds["vocabulary"] = SecondsSince(t0);
  Say("recognising with " + store_.path() + ": " + std::to_string(recogniser->vocabulary.size()) + " words");
  return recogniser;
}

LoadedScene Protocol::RecognitionScene(size_t set, const sim::MeshLibrary& library) const {
  sim::RandomSceneOptions placement = placement_;
  placement.objects = static_cast<int>(Last(set) - First(set));
  // Place once to learn where each object stands, then turn it to face the head as it did.
  sim::RandomSceneOptions turned = placement;
  turned.yaw_spread = options_.yaw_spread;
  const uint64_t seed = options_.seed * 1000 + 500 + set;
  const LoadedScene where = RandomScene(base_, library, seed, placement);
  for (const auto& o : where.scene.objects) {
    const auto f = result_.learning.facing.find(ObjectName(order_[First(set) + LibraryIndex(library, o.mesh)]));
    if (f != result_.learning.facing.end()) turned.yaw[o.mesh] = f->second + Bearing(o);
  }
  return RandomScene(base_, library, seed, turned);
}

void Protocol::Recognise(const std::shared_ptr<const Recogniser>& recogniser) {
  order_ = options_.objects;
  Shuffle(order_, options_.seed * 7919 + 1);
  for (auto& rate : result_.rate) rate.assign(static_cast<size_t>(options_.test_pushes) + 1, 0.0);
  for (size_t set = 0; set < sets_; ++set) {
    const auto t0 = SteadyClock::now();
    const sim::MeshLibrary library(std::vector<std::string>(order_.begin() + static_cast<long>(First(set)),
                                                            order_.begin() + static_cast<long>(Last(set))));
    LoadedScene scene = RecognitionScene(set, library);
    if (!options_.scenes_dir.empty())
      WriteSceneFile(options_.scenes_dir + "/test_set_" + std::to_string(set + 1) + ".json", scene.scene);
    SceneRenderer renderer(scene, head_);
    result_.stage_seconds["scenes"] += SecondsSince(t0);
    RecogniseSet(set, scene, renderer, recogniser);
  }
  for (auto& rate : result_.rate)
    for (auto& x : rate) x /= std::max(1, result_.tested);
  for (auto& f : result_.features_after_last_push) f /= std::max(1, result_.tested);
  result_.stage_seconds["recognition: devices"] = test_timing_.device;
  result_.stage_seconds["recognition: engine"] = test_timing_.engine;
  result_.stage_seconds["recognition: untimed"] = test_timing_.Untimed();
}

void Protocol::RecogniseSet(size_t set, LoadedScene& scene, SceneRenderer& renderer,
                            const std::shared_ptr<const Recogniser>& recogniser) {
  const size_t n = scene.scene.objects.size();
  const LearningOptions lo = SessionOptions(options_.test_pushes, recogniser);
  std::vector<Eigen::Vector3d> looked;  // where the robot has looked in this arrangement
  std::vector<bool> tested(n, false);
  uint64_t trial_seed = options_.seed * 100000 + 50000 + set * 100;
  // Every look makes a point looked at, and the hypotheses change only when a trial moved an
  // object; the bound only guards against a scene that keeps making new ones.
  const size_t max_looks = 4 * n + 20;
  for (size_t look = 0; look < max_looks && std::find(tested.begin(), tested.end(), false) != tested.end(); ++look) {
    Trial trial(head_, base_, scene, renderer, trial_seed, lo, teacher_options_, test_timing_);
    std::string error;
    if (!trial.Perceive(&error, /*ground_truth=*/false)) break;
    const Hypothesis* choice = RobotChoice(trial.Last().hypotheses, looked, options_.looked_radius);
    if (!choice) break;
    looked.push_back(choice->centroid);
    const int choice_points = static_cast<int>(choice->points.size());
    const bool looked_there = trial.Look(choice->id, &error);  // a new snapshot: `choice` is gone
    if (looked_there) looked.push_back(trial.Last().target);
    const int seen = looked_there ? ObjectAtFixation(renderer, trial.Posture(), options_) : -1;
    if (seen < 0 || tested[static_cast<size_t>(seen)]) {
      IdleLook idle;
      idle.set = static_cast<int>(set) + 1;
      idle.hypothesis_points = choice_points;
      idle.fixation = trial.Last().target;
      idle.seen = seen < 0 ? IdleLook::Seen::kNoObject : IdleLook::Seen::kTestedObject;
      if (seen >= 0) idle.object = scene.scene.objects[static_cast<size_t>(seen)].name;
      result_.idle_looks.push_back(idle);
      continue;
    }
    tested[static_cast<size_t>(seen)] = true;
    ++trial_seed;
    RecordTrial(set, trial, scene.scene.objects[static_cast<size_t>(seen)].name, ChosenBy::kRobot, "", *recogniser);
    // The robot followed the object through its moves: where it looked last is where the object
    // it has tested now stands.
    looked.push_back(trial.Last().target);
  }
  for (size_t i = 0; i < n; ++i) {
    if (tested[i]) continue;
    // No look of the robot reached it: the teacher shows it by a move.
    Trial trial(head_, base_, scene, renderer, trial_seed++, lo, teacher_options_, test_timing_);
    const std::string& truth = scene.scene.objects[i].name;
    std::string error;
    const bool ready = trial.Perceive(&error, false) && trial.Show(truth, &error);
    RecordTrial(set, trial, truth, ChosenBy::kTeacher, ready ? "" : error, *recogniser);
  }
}

void Protocol::RecordTrial(size_t set, Trial& trial, const std::string& truth, ChosenBy chosen_by,
                           const std::string& failure, const Recogniser& recogniser) {
  // Per step, per representation: the answer (none until the step's recognition is in).
  std::vector<std::array<ExperimentTrial, kNumRepresentations>> steps(static_cast<size_t>(options_.test_pushes) + 1);
  for (size_t k = 0; k < steps.size(); ++k)
    for (size_t r = 0; r < kNumRepresentations; ++r) {
      ExperimentTrial& t = steps[k][r];
      t.object = truth;
      t.chosen_by = chosen_by;
      t.step = static_cast<int>(k);
      t.representation = static_cast<Representation>(r);
      t.answer = "none";
    }
  auto record = [&](const LearningSnapshot& snap) {
    if (snap.step != LearningStep::kReady && snap.step != LearningStep::kDone) return;
    const auto k = static_cast<size_t>(snap.moves);
    if (k >= steps.size()) return;
    for (size_t r = 0; r < kNumRepresentations; ++r) {
      ExperimentTrial& t = steps[k][r];
      t.message = snap.message;
      const auto& a = snap.recognition[r];
      if (!a) continue;
      t.answer = recogniser.AnswerName(*a);
      t.distance = a->distance;
      t.features = snap.accumulated[r];
      t.correct = t.answer == truth;
      t.unconfirmed = snap.Unconfirmed(static_cast<Representation>(r));
      t.recognised_from = RecognisedFromName(snap.recognised_from[r]);
    }
  };
  std::string error = failure;
  if (failure.empty()) {
    record(trial.Last());  // the initial hypothesis, after the look
    trial.RunTo(truth, &error, record);
  }
  std::string line = "recognise set " + std::to_string(set + 1) + "/" + std::to_string(sets_) + "  " + truth + ":";
  for (size_t k = 0; k < steps.size(); ++k) {
    line += k == 0 ? " initial" : " | " + std::to_string(k);
    for (size_t r = 0; r < kNumRepresentations; ++r) {
      const ExperimentTrial& t = steps[k][r];
      result_.rate[r][k] += t.correct;
      if (k + 1 == steps.size()) result_.features_after_last_push[r] += t.features;
      line += t.correct ? " +" : " -";
      result_.trials.push_back(t);
    }
  }
  if (chosen_by == ChosenBy::kTeacher) line += "  (shown by the teacher)";
  if (!error.empty()) line += "  (" + error + ")";
  Say(line);
  ++result_.tested;
}

}  // namespace

ExperimentResult RunExperiment(const Head& head, const sim::Scene& base, const ExperimentOptions& options,
                               const std::function<void(const std::string&)>& progress) {
  options.Check();
  return Protocol(head, base, options, progress).Run();
}

}  // namespace saccade::experiment
