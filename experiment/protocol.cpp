#include "devices/sim/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learned_views.h"
#include "engine/store/store.h"

namespace saccade::sim {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// The hypothesis a teacher pointing at object `id` indicates: of those whose points mostly show
// it, the largest; else the one with most points on it (at least 3). -1 when none.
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

// Where the sessions' wall time goes: the devices' stages (renders, the teacher), the engine's,
// and what no stage of a snapshot timed (the session's own bookkeeping, the experiment's).
struct Timing {
  double device = 0, engine = 0, wall = 0;
  void Add(const LearningSnapshot& s) {
    for (const auto& t : s.timings) (t.device ? device : engine) += t.ms / 1000.0;
  }
  double Untimed() const { return std::max(0.0, wall - device - engine); }
};

// A session on `scene` about the object at `index`: hypotheses, the object's hypothesis chosen,
// then Run to the end; `on_step` sees every snapshot after the choice.
template <typename OnStep>
std::shared_ptr<const LearningSnapshot> Teach(const Head& head, const Scene& base, LoadedScene& scene,
                                              SceneRenderer& renderer, size_t index, uint64_t seed,
                                              LearningOptions options, Timing& timing, std::string* error, bool* shown,
                                              OnStep on_step) {
  const auto t0 = Clock::now();
  struct AddWall {
    Timing& timing;
    Clock::time_point t0;
    ~AddWall() { timing.wall += Seconds(t0); }
  } add_wall{timing, t0};
  SimHead actuator(head.model, base.joints);
  SimCameras cameras(renderer, actuator);
  const std::string name = scene.scene.objects[index].name;
  SimTeacher teacher(scene, renderer, head, actuator, name, seed);
  LearningSession session(head, actuator, cameras, teacher, options);
  auto s = session.Step();
  timing.Add(*s);
  if (s->step != LearningStep::kHypotheses) {
    *error = s->error;
    return nullptr;
  }
  const int chosen = HypothesisOnObject(*s, cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids,
                                        static_cast<uint16_t>(index + 2));
  cameras.SetGroundTruth(false);  // the ids of the first view choose the object; no grab after it is scored
  if (chosen >= 0) {
    session.Choose(chosen);
  } else {
    // No hypothesis of its own (plain, small, or half hidden): the teacher moves it once to show
    // it, and the session finds it by what changed.
    *shown = true;
    if (!session.FindByMotion()) {
      s = session.Snapshot();
      timing.Add(*s);
      *error = s->step == LearningStep::kFailed
                   ? s->error
                   : "no peripheral hypothesis on it, and its move was not seen (" + s->message + ")";
      return nullptr;
    }
    timing.Add(*session.Snapshot());
  }
  while (s->step != LearningStep::kDone && s->step != LearningStep::kFailed) {
    s = session.Step();
    timing.Add(*s);
    on_step(*s);
  }
  if (s->step == LearningStep::kFailed) *error = s->error;
  return s;
}

size_t LibraryIndex(const MeshLibrary& library, const std::string& reference) {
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

void ExperimentOptions::Check() const {
  if (objects.empty()) throw std::invalid_argument("experiment: no objects");
  if (set_size < 1) throw std::invalid_argument("experiment: set_size must be at least 1");
  if (learn_pushes < 1 || test_pushes < 1) throw std::invalid_argument("experiment: pushes must be at least 1");
  if (vocabulary_words < 2) throw std::invalid_argument("experiment: vocabulary_words must be at least 2");
  if (!(clearance >= 0)) throw std::invalid_argument("experiment: clearance must not be negative");
  if (database.empty()) throw std::invalid_argument("experiment: no database file");
  if (std::filesystem::exists(database))
    throw std::invalid_argument(database + ": exists already (the experiment makes a new database)");
}

ExperimentResult RunExperiment(const Head& head, const Scene& base, const ExperimentOptions& options,
                               const std::function<void(const std::string&)>& progress) {
  options.Check();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  ExperimentResult result;
  ObjectStore store(options.database, ObjectStore::Mode::kCreate);
  const size_t n = options.objects.size();
  const size_t sets = (n + static_cast<size_t>(options.set_size) - 1) / static_cast<size_t>(options.set_size);
  RandomSceneOptions placement;
  placement.clearance = options.clearance;

  // Learning: the objects in their order, in sets.
  Timing learn_timing;
  // Each object's yaw at the end of its learning, relative to the head's line of sight to it.
  std::map<std::string, double> facing;
  const Eigen::Vector3d head_position = head.world_from_base.translation();
  auto bearing = [&](const SceneObject& o) { return std::atan2(o.y - head_position.y(), o.x - head_position.x()); };
  for (size_t set = 0; set < sets; ++set) {
    auto t0 = Clock::now();
    const size_t first = set * static_cast<size_t>(options.set_size), last = std::min(n, first + options.set_size);
    const MeshLibrary library(std::vector<std::string>(options.objects.begin() + static_cast<long>(first),
                                                       options.objects.begin() + static_cast<long>(last)));
    placement.objects = static_cast<int>(last - first);
    LoadedScene scene = RandomScene(base, library, options.seed * 1000 + set, placement);
    if (!options.scenes_dir.empty())
      WriteSceneFile(options.scenes_dir + "/learn_set_" + std::to_string(set + 1) + ".json", scene.scene);
    SceneRenderer renderer(scene, head);
    result.stage_seconds["scenes"] += Seconds(t0);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      ExperimentLearned learned;
      learned.object = scene.scene.objects[i].name;
      LearningOptions lo;
      lo.pushes = options.learn_pushes;
      std::string error;
      std::array<int, kNumRepresentations> after3{};
      std::string last_failure;
      const auto s =
          Teach(head, base, scene, renderer, i, options.seed * 100000 + set * 100 + i, lo, learn_timing, &error,
                &learned.shown, [&](const LearningSnapshot& snap) {
                  if (snap.moves <= 3 && (snap.step == LearningStep::kReady || snap.step == LearningStep::kDone))
                    after3 = snap.accumulated;
                  if (snap.message.find("not validated") != std::string::npos) last_failure = snap.message;
                  if (snap.step == LearningStep::kReady || snap.step == LearningStep::kDone)
                    learned.messages.push_back(snap.message);
                });
      if (s) {
        learned.moves = s->moves;
        learned.validated_moves = s->validated_moves;
        learned.features = s->accumulated;
        learned.features_after_3 = after3;
      }
      learned.error = error;
      facing[options.objects[first + LibraryIndex(library, scene.scene.objects[i].mesh)]] =
          scene.scene.objects[i].yaw - bearing(scene.scene.objects[i]);
      if (s && s->object && s->object->HasViews() && error.empty()) {
        t0 = Clock::now();
        SessionRecord record;
        record.kind = "simulated";
        record.source = "experiment seed " + std::to_string(options.seed) + ", learning set " + std::to_string(set + 1);
        record.parameters = "{\"pushes\": " + std::to_string(options.learn_pushes) + "}";
        store.AddObject(learned.object, SessionViewRecords(*s->object, store.AddSession(record)));
        result.stage_seconds["database"] += Seconds(t0);
      } else if (learned.error.empty()) {
        learned.error = "no view was learned: no move was validated (the last: " + last_failure + ")";
      }
      char head_text[120];
      std::snprintf(head_text, sizeof head_text, "learn  set %zu/%zu  %-28s ", set + 1, sets, learned.object.c_str());
      std::string line = head_text;
      if (learned.shown) line += "(shown by a move) ";
      line += learned.error.empty()
                  ? std::to_string(learned.validated_moves) + " of " + std::to_string(learned.moves) +
                        " moves validated; features " + std::to_string(learned.features[0]) + " / " +
                        std::to_string(learned.features[1]) + " / " + std::to_string(learned.features[2])
                  : "not learned: " + learned.error;
      say(line);
      result.learned.push_back(learned);
    }
  }
  result.stage_seconds["learning: devices"] = learn_timing.device;
  result.stage_seconds["learning: engine"] = learn_timing.engine;
  result.stage_seconds["learning: untimed"] = learn_timing.Untimed();
  int learned_n = 0;
  for (const auto& l : result.learned) {
    if (!l.error.empty()) continue;
    ++learned_n;
    for (int r = 0; r < kNumRepresentations; ++r) {
      result.features_learned[static_cast<size_t>(r)] += l.features[static_cast<size_t>(r)];
      result.features_after_3[static_cast<size_t>(r)] += l.features_after_3[static_cast<size_t>(r)];
    }
  }
  for (int r = 0; r < kNumRepresentations; ++r) {
    if (learned_n == 0) break;
    result.features_learned[static_cast<size_t>(r)] /= learned_n;
    result.features_after_3[static_cast<size_t>(r)] /= learned_n;
  }

  // The vocabulary, from every learned feature.
  auto t0 = Clock::now();
  const cv::Mat descriptors = store.AllDescriptors();
  VocabularyOptions vo;
  vo.words = std::min(options.vocabulary_words, std::max(2, descriptors.rows / 4));
  vo.max_descriptors = std::max(vo.max_descriptors, vo.words);
  if (descriptors.rows >= vo.words) store.SetVocabulary(Vocabulary::Build(descriptors, vo));
  store.LearnUnknownThresholds();
  const auto recogniser = std::make_shared<const Recogniser>(store.LoadRecogniser());
  result.stage_seconds["vocabulary"] = Seconds(t0);
  say("vocabulary of " + std::to_string(recogniser->vocabulary.size()) + " words from " +
      std::to_string(descriptors.rows) + " features of " + std::to_string(learned_n) + " learned objects");

  // Recognition: every object, in new random sets and positions.
  std::vector<std::string> order = options.objects;
  Shuffle(order, options.seed * 7919 + 1);
  for (auto& rate : result.rate) rate.assign(static_cast<size_t>(options.test_pushes) + 1, 0.0);
  Timing test_timing;
  for (size_t set = 0; set < sets; ++set) {
    t0 = Clock::now();
    const size_t first = set * static_cast<size_t>(options.set_size), last = std::min(n, first + options.set_size);
    const MeshLibrary library(
        std::vector<std::string>(order.begin() + static_cast<long>(first), order.begin() + static_cast<long>(last)));
    placement.objects = static_cast<int>(last - first);
    // Place once to learn where each object stands, then turn it to face the head as it did.
    RandomSceneOptions turned = placement;
    turned.yaw_spread = options.yaw_spread;
    {
      const LoadedScene where = RandomScene(base, library, options.seed * 1000 + 500 + set, placement);
      for (const auto& o : where.scene.objects) {
        const auto f = facing.find(order[first + LibraryIndex(library, o.mesh)]);
        if (f != facing.end()) turned.yaw[o.mesh] = f->second + bearing(o);
      }
    }
    LoadedScene scene = RandomScene(base, library, options.seed * 1000 + 500 + set, turned);
    if (!options.scenes_dir.empty())
      WriteSceneFile(options.scenes_dir + "/test_set_" + std::to_string(set + 1) + ".json", scene.scene);
    SceneRenderer renderer(scene, head);
    result.stage_seconds["scenes"] += Seconds(t0);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      const std::string truth = scene.scene.objects[i].name;
      LearningOptions lo;
      lo.pushes = options.test_pushes;
      lo.recogniser = recogniser;
      // Per step, per representation: the answer (none until the step's recognition is in).
      std::vector<std::array<ExperimentTrial, kNumRepresentations>> steps(static_cast<size_t>(options.test_pushes) + 1);
      for (size_t k = 0; k < steps.size(); ++k)
        for (int r = 0; r < kNumRepresentations; ++r)
          steps[k][static_cast<size_t>(r)] = {
              truth, static_cast<int>(k), static_cast<Representation>(r), "none", 0, 0, false, false, ""};
      std::string error;
      bool shown = false;
      Teach(head, base, scene, renderer, i, options.seed * 100000 + 50000 + set * 100 + i, lo, test_timing, &error,
            &shown, [&](const LearningSnapshot& snap) {
              if (snap.step != LearningStep::kReady && snap.step != LearningStep::kDone) return;
              const auto k = static_cast<size_t>(snap.moves);
              if (k >= steps.size()) return;
              for (int r = 0; r < kNumRepresentations; ++r) {
                steps[k][static_cast<size_t>(r)].message = snap.message;
                const auto& a = snap.recognition[static_cast<size_t>(r)];
                if (!a) continue;
                ExperimentTrial& t = steps[k][static_cast<size_t>(r)];
                t.answer = recogniser->AnswerName(*a);
                t.distance = a->distance;
                t.features = snap.accumulated[static_cast<size_t>(r)];
                t.correct = t.answer == truth;
                t.unconfirmed = snap.recognition_unconfirmed[static_cast<size_t>(r)];
              }
            });
      std::string line = "recognise set " + std::to_string(set + 1) + "/" + std::to_string(sets) + "  " + truth + ":";
      for (size_t k = 0; k < steps.size(); ++k) {
        line += k == 0 ? " initial" : " | " + std::to_string(k);
        for (int r = 0; r < kNumRepresentations; ++r) {
          const ExperimentTrial& t = steps[k][static_cast<size_t>(r)];
          result.rate[static_cast<size_t>(r)][k] += t.correct;
          if (k + 1 == steps.size()) result.features_after_last_push[static_cast<size_t>(r)] += t.features;
          line += t.correct ? " +" : " -";
          result.trials.push_back(t);
        }
      }
      if (shown) line += "  (shown by a move)";
      if (!error.empty()) line += "  (" + error + ")";
      say(line);
      ++result.tested;
    }
  }
  for (auto& rate : result.rate)
    for (auto& x : rate) x /= std::max(1, result.tested);
  for (auto& f : result.features_after_last_push) f /= std::max(1, result.tested);
  result.stage_seconds["recognition: devices"] = test_timing.device;
  result.stage_seconds["recognition: engine"] = test_timing.engine;
  result.stage_seconds["recognition: untimed"] = test_timing.Untimed();
  return result;
}

}  // namespace saccade::sim
