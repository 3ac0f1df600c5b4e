// `saccade learn`: the teaching procedure (engine/session/learning.h) on the simulated head with
// the simulated teacher, or on a recorded session; writes the overlays of every step and a JSON of
// what was confirmed.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "app/commands.h"
#include "app/output.h"
#include "devices/camera/replay.h"
#include "engine/geometry/head_model.h"
#include "engine/session/learned_views.h"
#include "engine/session/learning.h"
#include "engine/session/recording.h"
#ifdef SACCADE_HAVE_SIM
#include "devices/real/real_devices.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#endif

namespace saccade::app {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct LearnArgs {
  std::string scene, object, filter = "both", out = "saccade-learn", record, replay, head, db, name, devices;
  int pushes = 6;
  int hypothesis = -1;
  double wait_s = 120;
  uint64_t seed = 1;
};

/// The teacher at the terminal (a real head): the prompt on stdout, Enter when the object was
/// moved; a closed stdin means nobody is there.
class ConsoleTeacher : public Teacher {
 public:
  TeacherReply Move(const TeacherRequest& request) override {
    std::printf("\n  >> %s (move %d) -- press Enter when done: ", request.prompt.c_str(), request.push);
    std::fflush(stdout);
    std::string line;
    if (!std::getline(std::cin, line)) return {false, "no teacher at the terminal (stdin is closed)", ""};
    return {true, "", "the teacher pressed Enter"};
  }
};

json ReportJson(const std::optional<ValidationReport>& r) {
  if (!r) return nullptr;
  return {{"filter", FilterName(r->filter)},
          {"validated", r->validated},
          {"reason", r->reason},
          {"hypothesis_features", r->hypothesis_features},
          {"matched", r->matched},
          {"confirmed", r->confirmed.size()},
          {"candidates", r->candidates.size()},
          {"under_known_motion", r->under_known_motion},
          {"motion", Matrix(r->motion)}};
}

/// The left image of a pair with the features by state: confirmed green, candidates blue,
/// hypothesis yellow, the rest small and white; the step's message on top.
cv::Mat Overlay(const cv::Mat& image, const ViewState& view, const std::string& title) {
  cv::Mat out = image.clone();
  for (size_t i = 0; i < view.state.size(); ++i) {
    switch (view.state[i]) {
      case FeatureState::kOther:
        cv::circle(out, view.left_px[i], 2, {255, 255, 255}, 1, cv::LINE_AA);
        break;
      case FeatureState::kHypothesis:
        cv::circle(out, view.left_px[i], 3, {0, 255, 255}, cv::FILLED, cv::LINE_AA);
        break;
      case FeatureState::kCandidate:
        cv::circle(out, view.left_px[i], 3, {255, 120, 0}, cv::FILLED, cv::LINE_AA);
        break;
      case FeatureState::kConfirmed:
        cv::circle(out, view.left_px[i], 3, {0, 220, 0}, cv::FILLED, cv::LINE_AA);
        break;
    }
  }
  cv::rectangle(out, {0, 0}, {out.cols, 22}, {0, 0, 0}, cv::FILLED);
  cv::putText(out, title.substr(0, 100), {4, 15}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {255, 255, 255}, 1, cv::LINE_AA);
  return out;
}

json RepresentationJson(const AccumulatedObject& rep) {
  json points = json::array();
  for (const ObjectFeature& f : rep.Features()) {
    points.push_back({{"in_object", Vec(f.in_object)},
                      {"image", {f.image.x, f.image.y}},
                      {"first_view", f.first_view},
                      {"last_view", f.last_view},
                      {"observations", f.observations}});
  }
  json views = json::array();
  for (const auto& v : rep.Views()) views.push_back({{"view", v.view}, {"features", v.features.size()}});
  return {{"features", rep.size()}, {"views", views}, {"points", points}};
}

json RecognitionJson(const LearningSnapshot& s, const LearningOptions& options) {
  if (!options.recogniser) return nullptr;
  json out = json::object();
  for (int r = 0; r < kNumRepresentations; ++r) {
    const auto& answer = s.recognition[static_cast<size_t>(r)];
    if (!answer) continue;
    json nearest = json::array();
    for (const auto& m : answer->nearest)
      nearest.push_back({{"object", options.recogniser->Name(m.object)}, {"distance", m.distance}});
    out[RepresentationName(static_cast<Representation>(r))] = {
        {"answer", options.recogniser->AnswerName(*answer)}, {"distance", answer->distance}, {"nearest", nearest}};
  }
  return out;
}

void PrintRecognition(const LearningSnapshot& s, const LearningOptions& options) {
  if (!options.recogniser) return;
  std::string line;
  for (int r = 0; r < kNumRepresentations; ++r) {
    const auto& answer = s.recognition[static_cast<size_t>(r)];
    if (!answer) continue;
    char text[160];
    std::snprintf(text, sizeof text, "%s%s: %s (%.3f)", line.empty() ? "" : ", ",
                  RepresentationName(static_cast<Representation>(r)), options.recogniser->AnswerName(*answer).c_str(),
                  answer->distance);
    line += text;
  }
  if (!line.empty()) std::printf("             recognised as %s\n", line.c_str());
}

void RunLearn(const LearnArgs& a) {
  LearningOptions options;
  options.pushes = a.pushes;
  options.foveal_rbmf = a.filter != "sff";
  options.foveal_sff = a.filter != "rbmf";
  options.chosen_hypothesis = a.hypothesis;
  if ((!a.replay.empty()) + (!a.scene.empty()) + (!a.devices.empty()) > 1)
    throw std::invalid_argument("give one of --scene, --devices and --replay");
  if (!a.db.empty() && a.name.empty() && a.object.empty())
    throw std::invalid_argument("--db needs --name: the name the learned object is stored under");
  // The database first: a damaged one is refused before the session starts.
  std::unique_ptr<ObjectStore> store;
  if (!a.db.empty()) {
    store = std::make_unique<ObjectStore>(a.db, ObjectStore::Mode::kCreate);
    if (!store->Objects().empty()) options.recogniser = std::make_shared<const Recogniser>(store->LoadRecogniser());
  }

  Head head;
  HeadActuator* actuator = nullptr;
  FrameSource* cameras = nullptr;
  Teacher* teacher = nullptr;
  RecordingHeader header;
  std::unique_ptr<ReplayDevices> replay;
  std::string source;
#ifdef SACCADE_HAVE_SIM
  std::unique_ptr<sim::LoadedScene> scene;
  std::unique_ptr<sim::SceneRenderer> renderer;
  std::unique_ptr<sim::SimHead> sim_head;
  std::unique_ptr<sim::SimCameras> sim_cameras;
  std::unique_ptr<sim::SimTeacher> sim_teacher;
  std::unique_ptr<RealDevices> real;
  std::unique_ptr<ConsoleTeacher> console_teacher;
#endif
  if (!a.devices.empty()) {
#ifdef SACCADE_HAVE_SIM
    real = std::make_unique<RealDevices>(a.devices);
    std::printf("%s\n", real->Describe().c_str());
    head = real->head();
    console_teacher = std::make_unique<ConsoleTeacher>();
    actuator = &real->actuator();
    cameras = &real->cameras();
    teacher = console_teacher.get();
    header.head_directory =
        real->file().head_description.empty() ? DefaultHeadDirectory() : real->file().head_description;
    source = a.devices;
#else
    throw std::invalid_argument("this build has no devices: give --replay DIR");
#endif
  } else if (!a.replay.empty()) {
    replay = std::make_unique<ReplayDevices>(a.replay);
    header = replay->recording().header;
    if (const RecordedEvent* inputs = replay->Inputs()) {
      options.chosen_hypothesis = inputs->hypothesis;
      options.pushes = inputs->pushes;
      options.foveal_rbmf = inputs->rbmf;
      options.foveal_sff = inputs->sff;
      std::printf("replaying %s: hypothesis %d, %d moves, foveal filter %s\n", a.replay.c_str(), inputs->hypothesis,
                  inputs->pushes,
                  inputs->rbmf && inputs->sff ? "both"
                  : inputs->rbmf              ? "rbmf"
                                              : "sff");
    }
    const std::string head_dir = !a.head.empty() ? a.head : header.head_directory;
    head = LoadHead(head_dir.empty() ? DefaultHeadDirectory() : head_dir);
    head.world_from_base = header.world_from_base;
    actuator = &replay->head();
    cameras = &replay->cameras();
    teacher = &replay->teacher();
    source = a.replay;
  } else {
#ifdef SACCADE_HAVE_SIM
    if (a.scene.empty()) throw std::invalid_argument("give --scene FILE (or --devices FILE, or --replay DIR)");
    if (a.object.empty()) throw std::invalid_argument("give --object NAME: the object the teacher will move");
    const std::string head_dir = a.head.empty() ? DefaultHeadDirectory() : a.head;
    head = LoadHead(head_dir);
    scene = std::make_unique<sim::LoadedScene>(sim::LoadSceneFile(a.scene, head.model));
    head.world_from_base = scene->scene.WorldFromHeadBase();
    int index = -1;
    std::string names;
    for (size_t i = 0; i < scene->scene.objects.size(); ++i) {
      names += (i ? ", " : "") + scene->scene.objects[i].name;
      if (scene->scene.objects[i].name == a.object) index = static_cast<int>(i);
    }
    if (index < 0)
      throw std::invalid_argument(a.scene + ": there is no object '" + a.object + "' (there are: " + names + ")");
    // The teacher points at the object: the hypothesis nearest its middle is learned.
    const auto bounds = scene->meshes[static_cast<size_t>(index)]->Bounds();
    options.use_target_hint = true;
    options.target_hint = scene->WorldFromObject(static_cast<size_t>(index)) * bounds.center().cast<double>();
    renderer = std::make_unique<sim::SceneRenderer>(*scene, head);
    sim_head = std::make_unique<sim::SimHead>(head.model, scene->scene.joints);
    sim_cameras = std::make_unique<sim::SimCameras>(*renderer, *sim_head, false);
    sim_teacher = std::make_unique<sim::SimTeacher>(*scene, *renderer, head, *sim_head, a.object, a.seed);
    actuator = sim_head.get();
    cameras = sim_cameras.get();
    teacher = sim_teacher.get();
    header.head_directory = fs::absolute(head_dir).string();
    source = a.scene;
#else
    throw std::invalid_argument("this build has no simulator: give --replay DIR");
#endif
  }
  header.initial = actuator->State();
  header.limits = actuator->Limits();
  header.world_from_base = head.world_from_base;
  std::unique_ptr<RecordedDevices> recorded;
  if (!a.record.empty()) {
    recorded = std::make_unique<RecordedDevices>(a.record, header, *cameras, *actuator, *teacher);
    cameras = &recorded->cameras();
    actuator = &recorded->head();
    teacher = &recorded->teacher();
  }

  fs::create_directories(a.out);
  LearningSession session(head, *actuator, *cameras, *teacher, options);
  json moves = json::array();
  json initial_recognition = nullptr;
  int step = 0;
  std::shared_ptr<const LearningSnapshot> s = session.Snapshot();
  auto paused_since = std::chrono::steady_clock::now();
  while (s->step != LearningStep::kDone && s->step != LearningStep::kFailed) {
    const bool was_paused = s->step == LearningStep::kPaused;
    if (was_paused) {
      // A device fault: try again every second until it is back, for --wait seconds at most.
      if (std::chrono::steady_clock::now() - paused_since > std::chrono::duration<double>(a.wait_s))
        throw std::runtime_error("paused for " + std::to_string(static_cast<int>(a.wait_s)) +
                                 " s and the device did not come back: " + s->error);
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    s = session.Step();
    if (s->step == LearningStep::kPaused) {
      if (!was_paused) {
        paused_since = std::chrono::steady_clock::now();
        std::printf("[   paused    ] %s\n", s->message.c_str());
        std::fflush(stdout);
      }
      continue;
    }
    ++step;
    if (recorded && s->step == LearningStep::kHypotheses)
      recorded->recorder().Inputs(s->chosen, options.pushes, options.foveal_rbmf, options.foveal_sff);
    std::printf("[%2d %-10s] %s\n", step, StepName(s->step), s->message.c_str());
    std::fflush(stdout);
    char prefix[64];
    std::snprintf(prefix, sizeof(prefix), "%02d_%s", step, StepName(s->step));
    const auto& images = s->frames.images;
    if (!images[Index(CameraId::kPeripheralLeft)].empty()) {  // (none when the cameras gave no frames)
      WritePng(fs::path(a.out) / (std::string(prefix) + "_peripheral.png"),
               Overlay(images[Index(CameraId::kPeripheralLeft)], s->peripheral, s->message));
      if (!s->foveal.state.empty())
        WritePng(fs::path(a.out) / (std::string(prefix) + "_foveal.png"),
                 Overlay(images[Index(CameraId::kFovealLeft)], s->foveal, s->message));
    }
    if ((s->step == LearningStep::kReady || s->step == LearningStep::kDone) &&
        s->moves > static_cast<int>(moves.size())) {
      json timings = json::array();
      for (const auto& t : s->timings) timings.push_back({{"stage", t.name}, {"ms", t.ms}, {"device", t.device}});
      moves.push_back(
          {{"move", s->moves},
           {"validated", session.Object().validated.back()},
           {"motion_source", s->motion_source == MotionSource::kNone ? "" : MotionSourceName(s->motion_source)},
           {"tracking", ReportJson(s->tracking)},
           {"peripheral", ReportJson(s->peripheral_validation)},
           {"foveal_rbmf", ReportJson(s->foveal_rbmf)},
           {"foveal_sff", ReportJson(s->foveal_sff)},
           {"accumulated",
            {{"peripheral", s->accumulated[0]}, {"foveal_rbmf", s->accumulated[1]}, {"foveal_sff", s->accumulated[2]}}},
           {"recognition", RecognitionJson(*s, options)},
           {"timings", timings}});
    }
    if (options.recogniser && s->step == LearningStep::kReady && s->moves == 0)
      initial_recognition = RecognitionJson(*s, options);
    PrintRecognition(*s, options);
  }
  json reps = json::object();
  for (int r = 0; r < kNumRepresentations; ++r)
    reps[RepresentationName(static_cast<Representation>(r))] =
        RepresentationJson(session.Object().representations[static_cast<size_t>(r)]);
  const json doc = {{"object", a.object},
                    {"source", source},
                    {"filter", options.foveal_rbmf && options.foveal_sff ? "both"
                               : options.foveal_rbmf                     ? "rbmf"
                                                                         : "sff"},
                    {"pushes", options.pushes},
                    {"state", StepName(s->step)},
                    {"error", s->error},
                    {"validated_moves", s->validated_moves},
                    {"chosen_hypothesis", s->chosen},
                    {"world_from_object", Matrix(session.Object().world_from_object)},
                    {"initial_recognition", initial_recognition},
                    {"moves", moves},
                    {"representations", reps}};
  const fs::path json_path = fs::path(a.out) / "learned.json";
  std::ofstream(json_path) << doc.dump(1) << "\n";
  if (s->step == LearningStep::kFailed) throw std::runtime_error(s->error + " (see " + json_path.string() + ")");
  if (s->validated_moves == 0)
    throw std::runtime_error("no move was validated: nothing was learned (see " + json_path.string() + ")");
  std::printf("learned in %d of %d moves: %d peripheral, %d foveal RBMF, %d foveal SFF features; %s\n",
              s->validated_moves, s->moves, s->accumulated[0], s->accumulated[1], s->accumulated[2],
              fs::absolute(json_path).string().c_str());
  if (store) {
    const std::string name = a.name.empty() ? a.object : a.name;
    if (name.empty()) throw std::invalid_argument("--db needs --name (the object's name)");
    SessionRecord record;
    record.kind = !a.devices.empty() ? SessionKind::kDevices
                  : a.replay.empty() ? SessionKind::kSimulated
                                     : SessionKind::kReplay;
    record.source = fs::absolute(a.replay.empty() ? source : a.replay).string();
    record.parameters =
        json{{"object", a.object}, {"filter", a.filter}, {"seed", a.seed}, {"options", OptionsJson(options)}}.dump();
    const size_t n = StoreLearnedObject(*store, session.Object(), name, record).views;
    store->LearnUnknownThresholds();
    std::printf("stored %zu views of \"%s\" in %s%s\n", n, name.c_str(), a.db.c_str(),
                store->LoadVocabulary() ? ""
                                        : " (no vocabulary yet: recognition uses the hue histograms until "
                                          "`saccade db vocabulary` builds one)");
  }
}

}  // namespace

void RegisterLearnCommand(CLI::App& app, std::vector<Command>& commands) {
  auto* sub = app.add_subcommand("learn", "Learn an object: hypotheses, saccade, the teacher's moves, validation");
  sub->footer(
      "\nOn a scene (--scene, --object) the simulated teacher moves the named object and the session learns\n"
      "the peripheral hypothesis nearest it. On a real head (--devices) the teacher presses Enter after\n"
      "each move; a device fault pauses the session, which tries again every second and gives up after\n"
      "--wait seconds.\n"
      "Writes to --out, per step, the left peripheral and foveal images with the features by state\n"
      "(NN_<step>_peripheral.png, NN_<step>_foveal.png: confirmed green, candidates blue, hypothesis\n"
      "yellow, the rest white) and learned.json (per move: validated or not, the view that found the\n"
      "motion, each filter's report, the accumulated counts, the stage timings; per representation the\n"
      "features in the object's frame with their image positions and first and last views).\n"
      "--record writes a recording (lossless images, joint states, head moves, the teacher's moves) that\n"
      "`saccade replay` and `saccade gui --replay` run again; a folder holding one is refused.\n"
      "--db recognises the object (the initial hypothesis, then its accumulated features after every move:\n"
      "initial_recognition and per move recognition in learned.json) and stores what was learned; a\n"
      "damaged database is refused before the session starts.\n"
      "Exit status 1 when the session stops on an error or no move was validated.");
  auto a = std::make_shared<LearnArgs>();
  sub->add_option("--scene", a->scene, "scene file (JSON) of the simulated head");
  sub->add_option("--devices", a->devices,
                  "device file (JSON) of a real head: its controller and cameras; the teacher answers at the terminal");
  sub->add_option("--hypothesis", a->hypothesis,
                  "the peripheral hypothesis to learn (default: as --object shows, or "
                  "the largest)");
  sub->add_option("--wait", a->wait_s, "seconds a session paused by a device fault waits for it to come back")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  sub->add_option("--object", a->object, "name of the object in the scene that the teacher moves");
  sub->add_option("--pushes", a->pushes, "teacher moves")->capture_default_str()->check(CLI::Range(1, 100));
  sub->add_option("--filter", a->filter, "foveal validation: rbmf, sff or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"rbmf", "sff", "both"}));
  sub->add_option("--seed", a->seed, "seed of the simulated teacher's moves")->capture_default_str();
  sub->add_option("--head", a->head, "head description directory (default: the shipped one, or the recording's)");
  sub->add_option("--out", a->out, "output directory")->capture_default_str();
  sub->add_option("--record", a->record, "record the session (images, joint states, events) to this new folder");
  sub->add_option("--replay", a->replay, "replay a recorded session instead of the simulator");
  sub->add_option("--db", a->db,
                  "object database: recognise the object with what it holds, then store what was learned (created "
                  "when missing)");
  sub->add_option("--name", a->name, "the learned object's name in the database (default: --object)");
  commands.push_back({sub, [a] { RunLearn(*a); }});

  auto* replay = app.add_subcommand(
      "replay",
      "Re-run the engine on a recorded session (saccade learn --record DIR) headlessly and print the results");
  replay->footer(
      "\nThe recorded images, head and teacher answer the session, also in a build without the simulator;\n"
      "the same build gives the same learned.json. A session that asks for something the recording does\n"
      "not hold (another posture) stops with the event where it diverged.");
  auto r = std::make_shared<LearnArgs>();
  r->out = "saccade-replay";
  replay->add_option("DIR", r->replay, "the recording")->required();
  replay->add_option("--out", r->out, "output directory (overlays and learned.json)")->capture_default_str();
  replay->add_option("--head", r->head, "head description directory (default: the recording's)");
  replay->add_option("--db", r->db, "object database: recognise with it, then store what was learned");
  replay->add_option("--name", r->name, "the learned object's name in the database");
  commands.push_back({replay, [r] { RunLearn(*r); }});
}

}  // namespace saccade::app
