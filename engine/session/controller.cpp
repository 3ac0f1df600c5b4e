#include "engine/session/controller.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "engine/session/learned_views.h"

namespace saccade {

// ---- InteractiveTeacher ----------------------------------------------------------------------

void InteractiveTeacher::SetAutomatic(Teacher* automatic) {
  std::lock_guard lock(mutex_);
  automatic_ = automatic;
}

TeacherReply InteractiveTeacher::Move(const TeacherRequest& request) {
  std::unique_lock lock(mutex_);
  if (cancelled_) return {false, "the move was cancelled", ""};
  waiting_ = true;
  answer_ = Answer::kNone;
  const auto notify = on_wait;
  lock.unlock();
  if (notify) notify(request);
  lock.lock();
  for (;;) {
    cv_.wait(lock, [&] { return answer_ != Answer::kNone || cancelled_ || !tasks_.empty(); });
    // Before the answer: a hand's last move, scheduled before "I moved it", is made first.
    RunTasks(lock);
    if (answer_ != Answer::kNone || cancelled_) break;
  }
  const Answer answer = cancelled_ ? Answer::kCancelled : answer_;
  waiting_ = false;
  answer_ = Answer::kNone;
  Teacher* automatic = automatic_;
  lock.unlock();
  if (notify) notify(std::nullopt);
  switch (answer) {
    case Answer::kMoved:
      return {true, "", "the teacher says the object was moved"};
    case Answer::kForMe:
      if (automatic) return automatic->Move(request);
      return {false, "no teacher can move the object for you here", ""};
    default:
      return {false, "the move was cancelled", ""};
  }
}

bool InteractiveTeacher::Moved() {
  std::lock_guard lock(mutex_);
  if (!waiting_ || answer_ != Answer::kNone) return false;
  answer_ = Answer::kMoved;
  cv_.notify_all();
  return true;
}

bool InteractiveTeacher::MoveForMe() {
  std::lock_guard lock(mutex_);
  if (!waiting_ || !automatic_ || answer_ != Answer::kNone) return false;
  answer_ = Answer::kForMe;
  cv_.notify_all();
  return true;
}

void InteractiveTeacher::Cancel() {
  std::lock_guard lock(mutex_);
  cancelled_ = true;
  cv_.notify_all();
}

void InteractiveTeacher::Reset() {
  std::lock_guard lock(mutex_);
  cancelled_ = false;
}

bool InteractiveTeacher::Waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

void InteractiveTeacher::Schedule(std::function<void()> task) {
  std::lock_guard lock(mutex_);
  tasks_.push_back(std::move(task));
  cv_.notify_all();
}

void InteractiveTeacher::RunTasks() {
  std::unique_lock lock(mutex_);
  RunTasks(lock);
}

void InteractiveTeacher::RunTasks(std::unique_lock<std::mutex>& lock) {
  while (!tasks_.empty()) {
    std::function<void()> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task();
    lock.lock();
  }
}

// ---- SessionController -----------------------------------------------------------------------

SessionController::SessionController() : state_(std::make_shared<ControllerState>()) {
  teacher_.on_wait = [this](const std::optional<TeacherRequest>& request) {
    Update([&](ControllerState& s) {
      s.waiting_for_teacher = request.has_value();
      if (request) {
        s.request = *request;
        s.busy_with = "waiting for the teacher";
      } else {
        s.busy_with = "following the move";
      }
    });
    if (request) Log("move " + std::to_string(request->push) + ": " + request->prompt);
  };
  worker_ = std::thread([this] { Run(); });
}

SessionController::~SessionController() {
  {
    std::lock_guard lock(queue_mutex_);
    stop_ = true;
    queue_.clear();
  }
  queue_cv_.notify_all();
  teacher_.Cancel();
  worker_.join();
  // The session refers to the devices (and the recording wrappers to both): they go first.
  session_.reset();
  recorded_.reset();
  devices_.reset();
}

std::shared_ptr<const ControllerState> SessionController::State() const {
  std::lock_guard lock(state_mutex_);
  return state_;
}

void SessionController::Update(const std::function<void(ControllerState&)>& change) {
  std::lock_guard lock(state_mutex_);
  auto next = std::make_shared<ControllerState>(*state_);
  change(*next);
  ++next->generation;
  state_ = std::move(next);
}

void SessionController::Log(const std::string& line) {
  spdlog::info("{}", line);
  Update([&](ControllerState& s) {
    s.log.push_back(line);
    if (s.log.size() > ControllerState::kMaxLog)
      s.log.erase(s.log.begin(), s.log.begin() + static_cast<long>(s.log.size() - ControllerState::kMaxLog));
  });
}

void SessionController::Post(std::string what, std::function<void()> job) {
  {
    std::lock_guard lock(queue_mutex_);
    if (stop_) return;
    queue_.emplace_back(std::move(what), std::move(job));
  }
  queue_cv_.notify_all();
}

void SessionController::Wait() const {
  std::unique_lock lock(queue_mutex_);
  idle_cv_.wait(lock, [&] { return queue_.empty() && !running_job_; });
}

void SessionController::Run() {
  for (;;) {
    std::pair<std::string, std::function<void()>> job;
    {
      std::unique_lock lock(queue_mutex_);
      const auto wake = [&] { return stop_ || !queue_.empty() || arranging_; };
      if (session_ && session_->Current() == LearningStep::kPaused) {
        // A paused session is tried again when nothing else is asked for a while.
        if (!queue_cv_.wait_for(lock, resume_interval_, wake))
          queue_.emplace_back("resuming the session", [this] { ResumeNow(); });
      } else {
        queue_cv_.wait(lock, wake);
      }
      if (stop_) break;
      if (arranging_) {
        // A hand's moves on the table: they run between commands (and while a move is awaited).
        arranging_ = false;
        lock.unlock();
        teacher_.RunTasks();
        continue;
      }
      job = std::move(queue_.front());
      queue_.pop_front();
      running_job_ = true;
    }
    Update([&](ControllerState& s) {
      s.busy = true;
      s.busy_with = job.first;
      s.progress = -1;
      s.error.clear();
    });
    const auto t0 = std::chrono::steady_clock::now();
    std::string error;
    try {
      job.second();
    } catch (const std::exception& e) {
      error = e.what();
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!error.empty()) Log("error: " + error);
    Update([&](ControllerState& s) {
      s.busy = false;
      s.busy_with.clear();
      s.progress = -1;
      s.busy_seconds = seconds;
      s.waiting_for_teacher = false;
      if (!error.empty()) s.error = job.first + ": " + error;
    });
    {
      std::lock_guard lock(queue_mutex_);
      running_job_ = false;
    }
    idle_cv_.notify_all();
  }
  std::lock_guard lock(queue_mutex_);
  running_job_ = false;
  idle_cv_.notify_all();
}

void SessionController::RunStep() {
  const auto snapshot = session_->Step();
  Update([](ControllerState& s) { ++s.steps_run; });
  Publish(snapshot);
}

void SessionController::Publish(const std::shared_ptr<const LearningSnapshot>& snapshot, bool log) {
  const JointState joints = devices_ ? devices_->actuator().State() : JointState{};
  // The simulated teacher's moves change the table too.
  std::shared_ptr<const TableLayout> layout = TableNow();
  Update([&](ControllerState& s) {
    s.table = std::move(layout);
    s.snapshot = snapshot;
    s.joints = joints;
    if (devices_) {
      s.world_from_cameras = devices_->head().WorldFromCameras(joints);
      s.intrinsics = devices_->head().intrinsics;
    }
    s.unsaved = snapshot && snapshot->validated_moves > 0 && session_id_ < 0;
  });
  if (!snapshot || !log) return;
  if (snapshot->step == LearningStep::kPaused) {
    if (snapshot->error == logged_pause_) return;  // tried again, still gone: said already
    logged_pause_ = snapshot->error;
  } else {
    logged_pause_.clear();
  }
  std::string line = std::string("[") + StepName(snapshot->step) + "] " + snapshot->message;
  if (snapshot->step == LearningStep::kFailed && snapshot->message.find(snapshot->error) == std::string::npos)
    line += ": " + snapshot->error;
  Log(line);
  if (recogniser_) {
    for (int r = 0; r < kNumRepresentations; ++r) {
      const auto& answer = snapshot->recognition[static_cast<size_t>(r)];
      if (answer)
        Log(std::string("  recognised (") + RepresentationName(static_cast<Representation>(r)) +
            "): " + recogniser_->AnswerName(*answer));
    }
  }
}

void SessionController::LoadRecogniser() {
  // Called after every change of the database (the last re-check no longer holds). The database is
  // read here, outside the state's lock, which the UI thread takes every frame; the vocabulary is
  // read once, with the recogniser when there is one.
  std::vector<ObjectInfo> objects = store_ ? store_->Objects() : std::vector<ObjectInfo>{};
  recogniser_.reset();
  int words = 0;
  if (store_ && !objects.empty()) {
    recogniser_ = std::make_shared<const Recogniser>(store_->LoadRecogniser());
    words = recogniser_->vocabulary.size();
  } else if (store_) {
    const auto vocabulary = store_->LoadVocabulary();
    words = vocabulary ? vocabulary->size() : 0;
  }
  const std::string path = store_ ? store_->path() : "";
  Update([&](ControllerState& s) {
    s.recheck.reset();
    s.database = path;
    s.objects = std::move(objects);
    s.vocabulary_words = words;
  });
}

void SessionController::OpenDevices(DeviceFactory factory, std::optional<LearningOptions> start) {
  Post("opening the devices", [this, factory = std::move(factory), start = std::move(start)] {
    // The new devices first: when they cannot be made, the old ones and their session stay.
    auto fresh = factory();
    if (!fresh) throw std::runtime_error("no devices were made");
    session_.reset();
    recorded_.reset();
    teacher_.SetAutomatic(nullptr);
    devices_ = std::move(fresh);
    Update([&](ControllerState& s) {
      s.snapshot.reset();
      s.unsaved = false;
    });
    teacher_.SetAutomatic(devices_->automatic_teacher());
    const std::string description = devices_->Describe();
    Update([&](ControllerState& s) {
      s.devices_ready = true;
      s.devices = description;
      s.can_move_for_teacher = devices_->automatic_teacher() != nullptr;
      s.person_can_move = devices_->PersonCanMove();
      s.joints = devices_->actuator().State();
      s.limits = devices_->actuator().Limits();
      s.world_from_cameras = devices_->head().WorldFromCameras(s.joints);
      s.intrinsics = devices_->head().intrinsics;
    });
    PublishTable();
    Log("devices: " + description);
    if (start) StartSession(*start);
  });
}

void SessionController::OpenDatabase(std::string path) {
  Post("opening the database", [this, path = std::move(path)] {
    // A damaged or newer database throws here, before anything is replaced: the open one stays.
    auto store = std::make_unique<ObjectStore>(path, ObjectStore::Mode::kCreate);
    store_ = std::move(store);
    Update([&](ControllerState& s) {
      s.inspected = -1;
      s.inspected_views.reset();
    });
    LoadRecogniser();
    Log("database: " + path + " (" + std::to_string(store_->Objects().size()) + " objects)");
  });
}

void SessionController::SaveScene(std::string path) {
  Post("saving the scene", [this, path = std::move(path)] {
    if (!devices_) throw std::runtime_error("no devices are open");
    devices_->SaveScene(path);
    Log("scene saved to " + path);
  });
}

void SessionController::Arrange(std::string what, std::function<void()> job) {
  teacher_.Schedule([this, what = std::move(what), job = std::move(job)] {
    try {
      job();
    } catch (const std::exception& e) {
      Log("error: " + std::string(e.what()));
      Update([&](ControllerState& s) { s.error = what + ": " + e.what(); });
    }
  });
  {
    std::lock_guard lock(queue_mutex_);
    arranging_ = true;
  }
  queue_cv_.notify_all();
}

Arrangement& SessionController::TableOrThrow() {
  if (!devices_) throw std::runtime_error("no devices are open");
  Arrangement* table = devices_->arrangement();
  if (!table) throw std::runtime_error("these devices (" + devices_->Describe() + ") have no table to arrange by hand");
  return *table;
}

std::shared_ptr<const TableLayout> SessionController::TableNow() {
  Arrangement* table = devices_ ? devices_->arrangement() : nullptr;
  return table ? std::make_shared<const TableLayout>(table->Layout()) : nullptr;
}

void SessionController::PublishTable() {
  std::shared_ptr<const TableLayout> layout = TableNow();
  // (The devices' line counts the objects.)
  const std::string description = devices_ ? devices_->Describe() : "";
  Update([&](ControllerState& s) {
    s.table = std::move(layout);
    if (s.devices_ready) s.devices = description;
  });
}

void SessionController::SlideObject(std::string object, double x, double y, double yaw, bool let_go) {
  {
    std::lock_guard lock(slides_mutex_);
    if (!slides_.empty() && !slides_.back().let_go && slides_.back().object == object) {
      slides_.back() = {std::move(object), x, y, yaw, let_go};
      return;  // its task is queued already
    }
    slides_.push_back({std::move(object), x, y, yaw, let_go});
  }
  Arrange("moving the object by hand", [this] { RunSlide(); });
}

void SessionController::RunSlide() {
  Slide slide;
  {
    std::lock_guard lock(slides_mutex_);
    if (slides_.empty()) return;
    slide = std::move(slides_.front());
    slides_.pop_front();
  }
  Arrangement& table = TableOrThrow();
  HandMove move = table.Slide(slide.object, slide.x, slide.y, slide.yaw);
  if (slide.let_go) {
    HandMove let_go = table.LetGo(slide.object);
    move.let_go = true;
    move.warnings = std::move(let_go.warnings);
    move.left_view = let_go.left_view;
  }
  Update([&](ControllerState& s) { s.hand_move = move; });
  PublishTable();
  if (!slide.let_go) return;
  char line[200];
  std::snprintf(line, sizeof line, "moved '%s' by hand to (%.3f, %.3f) m, %.1f deg", move.object.c_str(), move.x,
                move.y, move.yaw * 180 / M_PI);
  Log(line + (move.stopped_by.empty() ? std::string() : "; it stopped at " + move.stopped_by));
  for (const std::string& w : move.warnings) Log("  warning: " + w);
}

void SessionController::AddObject(std::string mesh) {
  Arrange("putting an object on the table", [this, mesh = std::move(mesh)] {
    const std::string name = TableOrThrow().Add(mesh);
    PublishTable();
    Log("put '" + name + "' (" + mesh + ") on the table");
  });
}

void SessionController::RemoveObject(std::string object) {
  Arrange("taking an object away", [this, object = std::move(object)] {
    TableOrThrow().Remove(object);
    PublishTable();
    Log("took '" + object + "' off the table");
  });
}

void SessionController::NewSession(LearningOptions options) {
  Post("forming hypotheses", [this, options = std::move(options)] { StartSession(options); });
}

void SessionController::RecordSessions(std::string directory) {
  Post("recording sessions", [this, directory = std::move(directory)] {
    record_directory_ = directory;
    Log(directory.empty() ? "sessions are not recorded" : "new sessions are recorded in " + directory);
  });
}

void SessionController::StartSession(LearningOptions options) {
  if (!devices_) throw std::runtime_error("no devices are open");
  session_.reset();
  recorded_.reset();
  devices_->PrepareSession(&options);
  options.Check();
  HeadActuator* actuator = &devices_->actuator();
  FrameSource* cameras = &devices_->cameras();
  Teacher* teacher = &teacher_;
  if (!record_directory_.empty()) {
    namespace fs = std::filesystem;
    std::string folder;
    for (int n = 1; folder.empty() || fs::exists(folder); ++n) {
      char name[32];
      std::snprintf(name, sizeof name, "session-%03d", n);
      folder = (fs::path(record_directory_) / name).string();
    }
    const RecordingHeader header{actuator->State(), actuator->Limits(), devices_->HeadDirectory(),
                                 devices_->head().world_from_base};
    recorded_ = std::make_unique<RecordedDevices>(folder, header, *cameras, *actuator, *teacher);
    cameras = &recorded_->cameras();
    actuator = &recorded_->head();
    teacher = &recorded_->teacher();
    Log("recording the session in " + folder);
  }
  teacher_.Reset();
  session_id_ = -1;
  options.recogniser = recogniser_;
  session_options_ = options;
  Update([&](ControllerState& s) {
    s.busy_with = "forming hypotheses";
    s.last_saved.clear();
  });
  session_ = std::make_unique<LearningSession>(devices_->head(), *actuator, *cameras, *teacher, options);
  // The teacher sees a move's verdict as soon as the fovea has it; the step's own snapshot, with
  // the peripheral view, follows (and is the one logged).
  session_->OnFovealResult([this](std::shared_ptr<const LearningSnapshot> snapshot) { Publish(snapshot, false); });
  RunStep();
}

void SessionController::Learn(int hypothesis) {
  Post("looking at the object", [this, hypothesis] {
    if (!session_) throw std::runtime_error("no session: start one first");
    if (session_->Current() != LearningStep::kHypotheses)
      throw std::runtime_error("the session is not choosing an object now (start a new session)");
    if (hypothesis >= 0 && !session_->Choose(hypothesis))
      throw std::runtime_error("there is no hypothesis " + std::to_string(hypothesis));
    if (recorded_)  // what a replay must choose again
      recorded_->recorder().Inputs(session_->Snapshot()->chosen, session_options_.pushes, session_options_.foveal_rbmf,
                                   session_options_.foveal_sff);
    ContinueLearning();
  });
}

void SessionController::ContinueLearning() {
  for (;;) {
    const LearningStep now = session_->Current();
    if (now != LearningStep::kHypotheses && now != LearningStep::kReady && now != LearningStep::kTracked) return;
    const char* what = now == LearningStep::kTracked ? "validating the move" : "looking at the object";
    Update([&](ControllerState& s) { s.busy_with = what; });
    RunStep();
  }
}

void SessionController::SetResumeInterval(std::chrono::milliseconds interval) {
  {
    std::lock_guard lock(queue_mutex_);
    resume_interval_ = interval;
  }
  queue_cv_.notify_all();
}

void SessionController::Resume() {
  Post("resuming the session", [this] { ResumeNow(); });
}

void SessionController::ResumeNow() {
  if (!session_ || session_->Current() != LearningStep::kPaused) return;
  RunStep();
  // Back in the procedure: a session interrupted while it learned goes on learning; one that is
  // back to choosing the object (interrupted before the choice) waits for the choice again.
  if (session_->Current() != LearningStep::kHypotheses) ContinueLearning();
}

void SessionController::FindByMotion() {
  Post("finding the object by its move", [this] {
    if (!session_) throw std::runtime_error("no session: start one first");
    const bool found = session_->FindByMotion();
    Publish(session_->Snapshot());
    if (!found && session_->Current() != LearningStep::kFailed) throw std::runtime_error(session_->Snapshot()->message);
  });
}

void SessionController::Cancel() { teacher_.Cancel(); }

void SessionController::Save(std::string name) {
  Post("saving the object", [this, name = std::move(name)] {
    if (name.empty()) throw std::invalid_argument("give the object a name");
    if (!store_) throw std::runtime_error("no database is open");
    if (!session_ || session_->Snapshot()->validated_moves == 0)
      throw std::runtime_error("nothing was learned yet: no move was validated");
    if (session_id_ >= 0)
      throw std::runtime_error("this session is saved already (as \"" + State()->last_saved + "\")");
    SessionRecord record;
    record.source = devices_ ? devices_->Describe() : "";
    record.parameters = nlohmann::json{{"options", OptionsJson(session_options_)}}.dump();
    record.kind = devices_ && devices_->automatic_teacher() ? SessionKind::kSimulated : SessionKind::kDevices;
    // One object per name: more views of it when it exists.
    const StoredObject stored = StoreLearnedObject(*store_, session_->Object(), name, record);
    const size_t n = stored.views;
    store_->LearnUnknownThresholds();
    session_id_ = stored.session;
    LoadRecogniser();
    Update([&](ControllerState& s) {
      s.unsaved = false;
      s.last_saved = name;
    });
    Log("saved " + std::to_string(n) + " views of \"" + name + "\" in " + store_->path());
  });
}

void SessionController::Rename(int64_t object, std::string name) {
  Post("renaming", [this, object, name = std::move(name)] {
    if (!store_) throw std::runtime_error("no database is open");
    if (name.empty()) throw std::invalid_argument("give the object a name");
    store_->Rename(object, name);
    LoadRecogniser();
    Log("renamed object " + std::to_string(object) + " to \"" + name + "\"");
  });
}

void SessionController::Delete(int64_t object) {
  Post("deleting", [this, object] {
    if (!store_) throw std::runtime_error("no database is open");
    store_->Delete(object);
    Update([&](ControllerState& s) {
      if (s.inspected == object) s.inspected = -1, s.inspected_views.reset();
    });
    store_->LearnUnknownThresholds();
    LoadRecogniser();
    Log("deleted object " + std::to_string(object));
  });
}

void SessionController::Inspect(int64_t object) {
  Post("loading the object's views", [this, object] {
    if (!store_) throw std::runtime_error("no database is open");
    auto views = std::make_shared<const std::vector<ViewRecord>>(store_->Views(object, true));
    Update([&](ControllerState& s) {
      s.inspected = object;
      s.inspected_views = views;
    });
  });
}

void SessionController::Merge(int64_t from, int64_t into) {
  Post("merging", [this, from, into] {
    if (!store_) throw std::runtime_error("no database is open");
    if (from == into) throw std::invalid_argument("an object cannot be merged into itself");
    store_->Merge(from, into);
    store_->LearnUnknownThresholds();
    Update([&](ControllerState& s) {
      if (s.inspected == from) s.inspected = -1, s.inspected_views.reset();
    });
    LoadRecogniser();
    Log("merged object " + std::to_string(from) + " into " + std::to_string(into));
  });
}

void SessionController::Export(std::vector<int64_t> objects, std::string file) {
  Post("exporting", [this, objects = std::move(objects), file = std::move(file)] {
    if (!store_) throw std::runtime_error("no database is open");
    if (file.empty()) throw std::invalid_argument("give the file to export to");
    store_->Export(objects, file);
    Log("exported " + (objects.empty() ? std::string("every object") : std::to_string(objects.size()) + " object(s)") +
        " to " + file);
  });
}

void SessionController::Recheck() {
  Post("re-checking recognition", [this] {
    if (!store_) throw std::runtime_error("no database is open");
    auto matrices = std::make_shared<const std::vector<ConfusionMatrix>>(RecheckRecognition(
        *store_, {}, [this](double done) { Update([&](ControllerState& s) { s.progress = done; }); }));
    std::string line = "re-check:";
    for (const ConfusionMatrix& m : *matrices)
      line += " " + m.representation + " " + std::to_string(m.correct) + "/" + std::to_string(m.queries);
    Update([&](ControllerState& s) { s.recheck = matrices; });
    Log(line);
  });
}

void SessionController::BuildVocabulary(int words) {
  Post("building the vocabulary", [this, words] {
    if (!store_) throw std::runtime_error("no database is open");
    VocabularyOptions options;
    options.words = words;
    options.Check();
    const cv::Mat all = store_->AllDescriptors();
    if (all.rows < words)
      throw std::runtime_error("only " + std::to_string(all.rows) + " stored features for a vocabulary of " +
                               std::to_string(words) + " words");
    store_->SetVocabulary(Vocabulary::Build(all, options));
    store_->LearnUnknownThresholds();
    LoadRecogniser();
    Log("vocabulary: " + std::to_string(words) + " words from " + std::to_string(all.rows) + " features");
  });
}

}  // namespace saccade
