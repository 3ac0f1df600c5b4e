#pragma once
// The teaching procedure for an interactive front end (docs/architecture.md, Rules, 5): a worker thread owns the
// devices, the learning session and the object database; the front end sends commands, which
// return at once, and reads an immutable state that the worker publishes after every change (one
// lock and a shared_ptr copy). The teacher is a person: the session's move request waits on the
// worker until the front end says the move is done ("I moved it"), asks the devices' own teacher
// to make it ("Move it for me", in simulation), or cancels.
//
// Nothing here knows of a window: the GUI (ui/) and the tests drive the same controller.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/session/arrangement.h"
#include "engine/session/learning.h"
#include "engine/session/recording.h"
#include "engine/store/recheck.h"
#include "engine/store/store.h"

namespace saccade {

/// The devices a controller drives. Made by a factory on the controller's worker thread (a
/// simulator's renderer owns a GL context there) and used only there.
class DeviceSet {
 public:
  virtual ~DeviceSet() = default;
  virtual const Head& head() const = 0;
  virtual HeadActuator& actuator() = 0;
  virtual FrameSource& cameras() = 0;
  /// A teacher that moves objects by itself (the simulated one), or null: a person moves them.
  virtual Teacher* automatic_teacher() { return nullptr; }
  /// One line for the device status ("simulated head, scene assets/scenes/default.json").
  virtual std::string Describe() const = 0;
  /// False when no person can move the objects the cameras see (a replayed recording): the front
  /// end then offers only the automatic teacher.
  virtual bool PersonCanMove() const { return true; }
  /// Called before every new session: devices that replay a recording start it again and set the
  /// session's recorded inputs (which hypothesis, how many moves, which filters).
  virtual void PrepareSession(LearningOptions* /*options*/) {}
  /// Writes the arrangement the cameras see now (the objects where the teacher put them) as a
  /// scene file that opens again; throws naming the file and the problem, or when these devices
  /// have no scene (a real head, a recording).
  virtual void SaveScene(const std::string& path) {
    throw std::runtime_error(path + ": these devices (" + Describe() + ") have no scene to save");
  }
  /// The table a person arranges by hand (the simulated head's), or null: a real table is arranged
  /// by the person's own hands, a recording by nobody.
  virtual Arrangement* arrangement() { return nullptr; }
  /// The head description folder the head was loaded from (written into recordings; "" when
  /// unknown: a replay then uses the shipped one).
  virtual std::string HeadDirectory() const { return ""; }
};
using DeviceFactory = std::function<std::unique_ptr<DeviceSet>()>;

/// The session's Teacher port for a person at the robot: Move() publishes the request and waits
/// until Moved(), MoveForMe() (delegated to the automatic teacher, when there is one) or Cancel().
/// While it waits, it runs the tasks scheduled for the worker (a hand moving an object on a
/// simulated table), which would otherwise wait until the session's command returns.
class InteractiveTeacher : public Teacher {
 public:
  /// The teacher MoveForMe() delegates to (null: none); it must outlive its use.
  void SetAutomatic(Teacher* automatic);
  TeacherReply Move(const TeacherRequest& request) override;
  /// Called when Move() starts waiting (with the request) and when it stops (with nullopt).
  std::function<void(const std::optional<TeacherRequest>&)> on_wait;

  /// The person moved the object. False when no move is awaited.
  bool Moved();
  /// The automatic teacher should move it. False when no move is awaited or there is none.
  bool MoveForMe();
  /// The awaited move (if any) is answered "cancelled", and so is every later one until Reset().
  void Cancel();
  void Reset();
  bool Waiting() const;

  /// Queues `task` for the worker thread: Move() runs it while it waits, RunTasks() otherwise.
  void Schedule(std::function<void()> task);
  /// Runs the queued tasks, oldest first (on the worker thread, when no move is awaited).
  void RunTasks();

 private:
  enum class Answer { kNone, kMoved, kForMe, kCancelled };
  /// Runs the queued tasks with `lock` released while each runs.
  void RunTasks(std::unique_lock<std::mutex>& lock);
  Teacher* automatic_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool waiting_ = false, cancelled_ = false;
  Answer answer_ = Answer::kNone;
  std::deque<std::function<void()>> tasks_;
};

/// What the front end shows; immutable once published.
struct ControllerState {
  uint64_t generation = 0;  ///< grows with every publication
  // Devices.
  bool devices_ready = false;
  std::string devices;  ///< DeviceSet::Describe(), or what is being opened
  bool can_move_for_teacher = false;
  bool person_can_move = true;  ///< DeviceSet::PersonCanMove
  JointState joints{};          ///< the head's last known state
  std::array<JointLimit, kNumJoints> limits{};
  /// The cameras there (forward kinematics of `joints`) and their intrinsics, for a 3-D view.
  std::array<Isometry3d, kNumCameras> world_from_cameras{};
  std::array<CameraIntrinsics, kNumCameras> intrinsics{};
  // Work.
  bool busy = false;
  std::string busy_with;    ///< what the worker is doing ("forming hypotheses", "following the move")
  double busy_seconds = 0;  ///< how long the last finished command took
  double progress = -1;     ///< of the running command, 0..1, when it knows (-1: it does not)
  /// The last command that failed and why (cleared by the next command that starts).
  std::string error;
  // The session.
  std::shared_ptr<const LearningSnapshot> snapshot;  ///< null before the first session
  uint64_t steps_run = 0;                            ///< session steps the worker has run, over all sessions
  bool waiting_for_teacher = false;
  TeacherRequest request;  ///< valid while waiting_for_teacher
  bool unsaved = false;    ///< the session learned something that is not in the database yet
  // The database.
  std::string database;  ///< its path ("" when none is open)
  std::vector<ObjectInfo> objects;
  int vocabulary_words = 0;  ///< 0: none yet (recognition by the hue histograms alone)
  std::string last_saved;    ///< the name the last session was saved under
  /// The object the operator inspects and its views (features included), oldest first.
  int64_t inspected = -1;
  std::shared_ptr<const std::vector<ViewRecord>> inspected_views;
  /// The last re-check of the database's recognition (null: none since it was opened or changed).
  std::shared_ptr<const std::vector<ConfusionMatrix>> recheck;
  // The table a person arranges by hand (DeviceSet::arrangement): null when the devices have none.
  std::shared_ptr<const TableLayout> table;
  HandMove hand_move;  ///< the last hand move (its warnings once the hand let go)
  /// Log lines, oldest first (at most `kMaxLog`).
  std::vector<std::string> log;
  static constexpr size_t kMaxLog = 400;
};

class SessionController {
 public:
  SessionController();
  ~SessionController();  ///< cancels what waits for the teacher and joins the worker
  SessionController(const SessionController&) = delete;
  SessionController& operator=(const SessionController&) = delete;

  /// The published state (safe from any thread).
  std::shared_ptr<const ControllerState> State() const;

  // Commands: each is queued for the worker and returns at once; one that fails leaves its error
  // in the state and the controller usable.
  /// Makes the devices (closing the old ones and any session); with `start`, then a new session
  /// with those options (as NewSession).
  void OpenDevices(DeviceFactory factory, std::optional<LearningOptions> start = std::nullopt);
  /// Opens (or creates) the object database; the session's recogniser is loaded from it. A
  /// damaged database is refused and nothing is written to it.
  void OpenDatabase(std::string path);
  /// Saves the simulated arrangement as it is now (DeviceSet::SaveScene) to the scene file `path`.
  void SaveScene(std::string path);
  /// A hand moves `object` on the table towards (x, y, yaw) (Arrangement::Slide); `let_go`: and
  /// lets go of it there (Arrangement::LetGo: the move's warnings). A drag sends many: a slide
  /// that has not run yet is replaced by the next one of the same object, unless it let go.
  /// Slides, and the two commands below, run on the worker as soon as it waits for the teacher
  /// or is idle (not after the session's command); the layout is published after each.
  void SlideObject(std::string object, double x, double y, double yaw, bool let_go);
  /// Puts an object of mesh reference `mesh` on the table (Arrangement::Add).
  void AddObject(std::string mesh);
  /// Takes `object` off the table (Arrangement::Remove).
  void RemoveObject(std::string object);
  /// A new session with these options (the recogniser comes from the database): the first view's
  /// peripheral hypotheses (kHypotheses).
  void NewSession(LearningOptions options);
  /// Looks at hypothesis `id` (-1: the one the session chose) and learns it: the saccade, then
  /// the moves, each waiting for the teacher, until the session is done or fails.
  void Learn(int hypothesis);
  /// The object has no hypothesis of its own: the teacher moves it once and it is found by what
  /// changed (LearningSession::FindByMotion).
  void FindByMotion();
  /// Stores what the session learned under `name` (a new object, or more views of one that has
  /// that name) and reloads the recogniser.
  void Save(std::string name);
  void Rename(int64_t object, std::string name);
  void Delete(int64_t object);
  /// Loads an object's views into the state (`inspected_views`).
  void Inspect(int64_t object);
  /// `from`'s views move to `into`, and `from` goes.
  void Merge(int64_t from, int64_t into);
  /// Writes objects (all when empty) to a portable JSON file (ObjectStore::Export).
  void Export(std::vector<int64_t> objects, std::string file);
  /// Re-checks the database's recognition (RecheckRecognition) into the state (`recheck`).
  void Recheck();
  /// Builds the vocabulary again from every stored feature (`words` at most).
  void BuildVocabulary(int words);
  /// A session paused by a device fault (LearningStep::kPaused) is tried again by the worker
  /// whenever it has had nothing to do for this long (so it goes on once the device is back);
  /// Resume() tries at once. While the device is still gone it stays paused.
  void SetResumeInterval(std::chrono::milliseconds interval);
  void Resume();
  /// Records every session from now on (engine/session/recording.h) into a new folder
  /// DIR/session-NNN (the first number not taken), replayable with `saccade replay`; "" stops.
  void RecordSessions(std::string directory);

  // Answers to the teacher's request (not queued: the worker is waiting for them).
  bool Moved() { return teacher_.Moved(); }
  bool MoveForMe() { return teacher_.MoveForMe(); }
  /// Stops the session after its current step (a move awaited is answered "cancelled").
  void Cancel();

  /// Blocks until every queued command has run (for tests and scripts; a front end never calls
  /// it on its UI thread).
  void Wait() const;

 private:
  void Post(std::string what, std::function<void()> job);
  void Run();
  void Update(const std::function<void(ControllerState&)>& change);
  void Log(const std::string& line);
  /// Into the state, and (`log`) a line of it into the log.
  void Publish(const std::shared_ptr<const LearningSnapshot>& snapshot, bool log = true);
  void RunStep();         ///< one Step() of the session, counted and published
  void LoadRecogniser();  ///< and the database's objects and vocabulary size into the state
  void StartSession(LearningOptions options);
  /// Steps the session until it is done, failed, paused, or waits for the teacher's choice.
  void ContinueLearning();
  void ResumeNow();  ///< one try of a paused session (worker)
  /// Schedules an arranging job (`what` names it in an error) for the worker: see SlideObject.
  void Arrange(std::string what, std::function<void()> job);
  void RunSlide();                                ///< the oldest queued slide (worker)
  std::shared_ptr<const TableLayout> TableNow();  ///< the arrangement's layout, or null (worker)
  void PublishTable();                            ///< it into the state (worker)
  Arrangement& TableOrThrow();                    ///< the devices' arrangement, or throws saying there is none

  // Worker-owned.
  std::unique_ptr<DeviceSet> devices_;
  std::unique_ptr<ObjectStore> store_;
  std::shared_ptr<const Recogniser> recogniser_;
  std::unique_ptr<LearningSession> session_;
  LearningOptions session_options_;
  int64_t session_id_ = -1;

  InteractiveTeacher teacher_;

  // Recording (worker-owned): the wrappers the session runs on while it records.
  std::string record_directory_;
  std::unique_ptr<RecordedDevices> recorded_;

  mutable std::mutex state_mutex_;
  std::shared_ptr<const ControllerState> state_;

  mutable std::mutex queue_mutex_;
  mutable std::condition_variable queue_cv_, idle_cv_;
  std::deque<std::pair<std::string, std::function<void()>>> queue_;
  bool running_job_ = false, stop_ = false;
  bool arranging_ = false;  // the teacher has tasks that the idle worker should run

  struct Slide {
    std::string object;
    double x = 0, y = 0, yaw = 0;
    bool let_go = false;
  };
  std::mutex slides_mutex_;
  std::deque<Slide> slides_;
  std::chrono::milliseconds resume_interval_{1000};
  std::string logged_pause_;  // worker: the pause already in the log (a retry that fails again is not logged)
  std::thread worker_;
};

}  // namespace saccade
