// The controller that a front end drives (engine/session/controller.h), over stand-in devices and
// without any window: the interactive teacher waits for the person's answer, commands return at
// once and run in order on the worker, a command that fails leaves its error in the state and the
// controller usable, devices that cannot be made leave the open ones, and a damaged database is
// refused without being written. (The whole procedure through the window: tests/ui/.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include "engine/session/controller.h"
#include "tests/engine/stand_in_devices.h"
#include "tests/support/scratch_dir.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

using stand_in::NoiseCameras;
using stand_in::StillHead;

struct CountingTeacher : Teacher {
  int moves = 0;
  TeacherReply Move(const TeacherRequest&) override {
    ++moves;
    return {true, "", "moved by the stand-in"};
  }
};

class NoiseDevices : public DeviceSet {
 public:
  explicit NoiseDevices(std::string name) : name_(std::move(name)), head_(LoadHead(DefaultHeadDirectory())) {
    head_.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38);
    actuator_ = std::make_unique<StillHead>(head_.model);
    cameras_ = std::make_unique<NoiseCameras>(*actuator_);
  }
  const Head& head() const override { return head_; }
  HeadActuator& actuator() override { return *actuator_; }
  FrameSource& cameras() override { return *cameras_; }
  std::string Describe() const override { return name_; }
  NoiseCameras& noise() { return *cameras_; }

 private:
  std::string name_;
  Head head_;
  std::unique_ptr<StillHead> actuator_;
  std::unique_ptr<NoiseCameras> cameras_;
};

/// Waits (up to 5 s) until the teacher is waiting for an answer.
bool WaitUntilWaiting(const InteractiveTeacher& teacher) {
  for (int i = 0; i < 500 && !teacher.Waiting(); ++i) std::this_thread::sleep_for(10ms);
  return teacher.Waiting();
}

TEST(InteractiveTeacher, WaitsForThePersonsAnswer) {
  CountingTeacher automatic;
  InteractiveTeacher teacher;
  EXPECT_FALSE(teacher.Moved()) << "no move is awaited";
  std::vector<bool> waits;
  teacher.on_wait = [&](const std::optional<TeacherRequest>& r) { waits.push_back(r.has_value()); };

  // "I moved it".
  auto moved = std::async(std::launch::async, [&] { return teacher.Move({1, {}, "move it"}); });
  ASSERT_TRUE(WaitUntilWaiting(teacher));
  EXPECT_EQ(moved.wait_for(50ms), std::future_status::timeout) << "Move() returned before the answer";
  EXPECT_FALSE(teacher.MoveForMe()) << "there is no automatic teacher yet";
  EXPECT_TRUE(teacher.Moved());
  EXPECT_TRUE(moved.get().ok);
  EXPECT_EQ(automatic.moves, 0);
  EXPECT_EQ(waits, (std::vector<bool>{true, false}));

  // "Move it for me": the automatic teacher makes the move.
  teacher.SetAutomatic(&automatic);
  auto for_me = std::async(std::launch::async, [&] { return teacher.Move({2, {}, "move it"}); });
  ASSERT_TRUE(WaitUntilWaiting(teacher));
  EXPECT_TRUE(teacher.MoveForMe());
  const TeacherReply reply = for_me.get();
  EXPECT_TRUE(reply.ok);
  EXPECT_EQ(reply.note, "moved by the stand-in");
  EXPECT_EQ(automatic.moves, 1);

  // Cancel: the awaited move and every later one, until Reset.
  auto cancelled = std::async(std::launch::async, [&] { return teacher.Move({3, {}, "move it"}); });
  ASSERT_TRUE(WaitUntilWaiting(teacher));
  teacher.Cancel();
  const TeacherReply no = cancelled.get();
  EXPECT_FALSE(no.ok);
  EXPECT_NE(no.error.find("cancelled"), std::string::npos);
  EXPECT_FALSE(teacher.Move({4, {}, ""}).ok) << "a cancelled teacher must not wait again";
  teacher.Reset();
  auto again = std::async(std::launch::async, [&] { return teacher.Move({5, {}, ""}); });
  ASSERT_TRUE(WaitUntilWaiting(teacher));
  EXPECT_TRUE(teacher.Moved());
  EXPECT_TRUE(again.get().ok);
}

// While it waits for the person, the teacher runs what is scheduled for the worker (a hand's
// moves on a simulated table) on the waiting thread; a task scheduled before the answer runs
// before Move() returns.
TEST(InteractiveTeacher, RunsTheScheduledTasksWhileItWaits) {
  InteractiveTeacher teacher;
  std::thread::id ran_on;
  std::atomic<int> ran{0};
  std::promise<std::thread::id> mover_id;
  auto moved = std::async(std::launch::async, [&] {
    mover_id.set_value(std::this_thread::get_id());
    return teacher.Move({1, {}, "move it"});
  });
  const std::thread::id mover = mover_id.get_future().get();
  ASSERT_TRUE(WaitUntilWaiting(teacher));
  teacher.Schedule([&] {
    ran_on = std::this_thread::get_id();
    ++ran;
  });
  for (int i = 0; i < 500 && ran == 0; ++i) std::this_thread::sleep_for(2ms);
  EXPECT_EQ(ran, 1) << "a task scheduled while it waits runs then";
  EXPECT_EQ(ran_on, mover) << "on the thread that waits (the worker)";
  EXPECT_EQ(moved.wait_for(20ms), std::future_status::timeout) << "a task is no answer";
  // A task and the answer at once: the task first.
  bool task_done_at_return = false;
  teacher.Schedule([&] {
    std::this_thread::sleep_for(30ms);
    ++ran;
  });
  teacher.Moved();
  EXPECT_TRUE(moved.get().ok);
  task_done_at_return = ran == 2;
  EXPECT_TRUE(task_done_at_return);
  // Not waiting: the tasks wait for RunTasks().
  teacher.Schedule([&] { ++ran; });
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(ran, 2);
  teacher.RunTasks();
  EXPECT_EQ(ran, 3);
}

TEST(SessionController, AFailedCommandLeavesItsErrorAndTheControllerUsable) {
  SessionController controller;
  controller.Learn(0);  // no session yet
  controller.Wait();
  EXPECT_NE(controller.State()->error.find("no session"), std::string::npos) << controller.State()->error;

  // Devices that cannot be made: the error names the problem; nothing is open.
  controller.OpenDevices(
      []() -> std::unique_ptr<DeviceSet> { throw std::runtime_error("/dev/ttyACM0: no such device"); });
  controller.Wait();
  EXPECT_FALSE(controller.State()->devices_ready);
  EXPECT_NE(controller.State()->error.find("/dev/ttyACM0"), std::string::npos) << controller.State()->error;

  // Good devices, then bad ones: the good ones stay open.
  controller.OpenDevices([] { return std::make_unique<NoiseDevices>("noise A"); });
  controller.Wait();
  EXPECT_TRUE(controller.State()->devices_ready);
  EXPECT_TRUE(controller.State()->error.empty()) << controller.State()->error;
  controller.OpenDevices([]() -> std::unique_ptr<DeviceSet> { throw std::runtime_error("scene.json: bad"); });
  controller.Wait();
  EXPECT_TRUE(controller.State()->devices_ready);
  EXPECT_EQ(controller.State()->devices, "noise A");

  // A session over a view without objects stops with the reason, published in the state.
  LearningOptions bad;
  bad.pushes = 0;
  controller.NewSession(bad);
  controller.Wait();
  EXPECT_NE(controller.State()->error.find("pushes"), std::string::npos) << controller.State()->error;
  EXPECT_EQ(controller.State()->snapshot, nullptr) << "refused options started a session";
  controller.NewSession({});
  controller.Wait();
  const auto s = controller.State();
  ASSERT_NE(s->snapshot, nullptr);
  EXPECT_EQ(s->snapshot->step, LearningStep::kFailed);
  EXPECT_NE(s->snapshot->error.find("no object hypotheses"), std::string::npos) << s->snapshot->error;
  EXPECT_FALSE(s->busy);
  EXPECT_GT(s->log.size(), 0u);

  // Nothing learned and no database: saving says so.
  controller.Save("box");
  controller.Wait();
  EXPECT_NE(controller.State()->error.find("no database is open"), std::string::npos) << controller.State()->error;
}

TEST(SessionController, CommandsReturnAtOnceAndTheStateGrows) {
  SessionController controller;
  const uint64_t g0 = controller.State()->generation;
  // Devices that open only when the test lets them: the commands after it must return while the
  // worker is held (if one waited for the worker, the test would never get to let it go).
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  controller.OpenDevices([gate] {
    gate.wait();
    return std::make_unique<NoiseDevices>("slow");
  });
  controller.NewSession({});
  controller.Learn(0);
  // The state is readable, and says the worker is busy, while it works.
  bool saw_busy = false;
  for (int i = 0; i < 500 && !saw_busy; ++i) {
    saw_busy = controller.State()->busy && controller.State()->busy_with == "opening the devices";
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_TRUE(saw_busy);
  release.set_value();
  controller.Wait();
  EXPECT_GT(controller.State()->generation, g0);
  EXPECT_EQ(controller.State()->devices, "slow");
  ASSERT_NE(controller.State()->snapshot, nullptr);
  // The commands ran in order: the session existed (and had stopped) when Learn ran.
  EXPECT_NE(controller.State()->error.find("not choosing an object"), std::string::npos) << controller.State()->error;
}

TEST(SessionController, ADamagedDatabaseIsRefusedAndNotWritten) {
  const fs::path dir = test::ProcessScratchDir("saccade_controller_");
  const fs::path damaged = dir / "damaged.db";
  const std::string junk = "this is no database, only some text that happens to be here";
  std::ofstream(damaged) << junk;
  SessionController controller;
  controller.OpenDatabase((dir / "good.db").string());
  controller.Wait();
  EXPECT_TRUE(controller.State()->error.empty()) << controller.State()->error;
  controller.OpenDatabase(damaged.string());
  controller.Wait();
  const auto s = controller.State();
  EXPECT_NE(s->error.find("damaged.db"), std::string::npos) << s->error;
  EXPECT_EQ(fs::path(s->database).filename(), "good.db") << "the open database was replaced";
  std::ifstream in(damaged);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, junk);
  fs::remove_all(dir);
}

TEST(SessionController, ASessionPausedByADeviceFaultGoesOnWhenTheDeviceIsBack) {
  SessionController controller;
  controller.SetResumeInterval(20ms);
  NoiseCameras* cameras = nullptr;
  controller.OpenDevices([&cameras] {
    auto d = std::make_unique<NoiseDevices>("noise");
    cameras = &d->noise();
    cameras->unplugged = true;
    return d;
  });
  controller.NewSession({});
  controller.Wait();
  auto s = controller.State();
  ASSERT_NE(s->snapshot, nullptr);
  EXPECT_EQ(s->snapshot->step, LearningStep::kPaused);
  EXPECT_NE(s->snapshot->error.find("/dev/video2 disappeared"), std::string::npos) << s->snapshot->error;
  // The worker tries again on its own; while the camera is gone the session stays paused, and the
  // pause is logged once, not at every try.
  std::this_thread::sleep_for(200ms);
  s = controller.State();
  EXPECT_EQ(s->snapshot->step, LearningStep::kPaused);
  int logged = 0;
  for (const auto& line : s->log) logged += line.find("[paused]") != std::string::npos;
  EXPECT_EQ(logged, 1);
  // Back: the interrupted grab runs without any command, and the session goes on (to the noise
  // view's "no object hypotheses").
  cameras->unplugged = false;
  for (int i = 0; i < 250 && controller.State()->snapshot->step == LearningStep::kPaused; ++i)
    std::this_thread::sleep_for(20ms);
  s = controller.State();
  EXPECT_EQ(s->snapshot->step, LearningStep::kFailed) << s->snapshot->message;
  EXPECT_NE(s->snapshot->error.find("no object hypotheses"), std::string::npos) << s->snapshot->error;
}

/// A table a hand arranges, as the simulated head's, over stand-in devices: it records the slides
/// it is asked for and moves the object there (nothing is in the way).
class TableDevices : public NoiseDevices, public Arrangement {
 public:
  TableDevices() : NoiseDevices("table") { objects_ = {{"box", "builtin:tea_box", 0.8, 0.0, 0.0, {}}}; }
  std::string Describe() const override { return "table, " + std::to_string(objects_.size()) + " objects"; }
  Arrangement* arrangement() override { return this; }
  TableLayout Layout() const override {
    TableLayout layout;
    layout.min = {0.4, -0.7};
    layout.max = {1.3, 0.7};
    layout.objects = objects_;
    return layout;
  }
  HandMove Slide(const std::string& object, double x, double y, double yaw) override {
    const int i = Layout().Find(object);
    if (i < 0) throw std::invalid_argument("the table has no object named '" + object + "'");
    slides.push_back({x, y});
    objects_[static_cast<size_t>(i)].x = x;
    objects_[static_cast<size_t>(i)].y = y;
    objects_[static_cast<size_t>(i)].yaw = yaw;
    HandMove move;
    move.object = object;
    move.x = x, move.y = y, move.yaw = yaw;
    return move;
  }
  HandMove LetGo(const std::string& object) override {
    ++let_go;
    const TableObject& o = objects_[static_cast<size_t>(Layout().Find(object))];
    HandMove move;
    move.object = object;
    move.x = o.x, move.y = o.y, move.yaw = o.yaw;
    move.warnings = {"moved far"};
    return move;
  }
  std::string Add(const std::string& mesh) override {
    objects_.push_back({"new", mesh, 1.0, 0.3, 0.0, {}});
    return "new";
  }
  void Remove(const std::string& object) override { objects_.erase(objects_.begin() + Layout().Find(object)); }

  std::vector<Eigen::Vector2d> slides;  // the targets asked for
  int let_go = 0;

 private:
  std::vector<TableObject> objects_;
};

TEST(SessionController, AHandsSlidesRunOnTheWorkerTheLatestFirstAndTheTableIsPublished) {
  SessionController controller;
  // Devices that say they are open only when the test lets them: the slides sent meanwhile queue
  // up behind the worker's command.
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  TableDevices* table = nullptr;
  controller.OpenDevices([gate, &table] {
    gate.wait();
    auto d = std::make_unique<TableDevices>();
    table = d.get();
    return d;
  });
  for (int i = 0; i < 500 && controller.State()->busy_with != "opening the devices"; ++i)
    std::this_thread::sleep_for(2ms);
  for (int i = 1; i <= 50; ++i) controller.SlideObject("box", 0.8, 0.001 * i, 0, false);
  controller.SlideObject("box", 0.8, 0.06, 0, true);  // let go: not replaced by a later slide
  controller.SlideObject("box", 0.8, 0.07, 0, false);
  release.set_value();
  controller.Wait();
  std::shared_ptr<const ControllerState> s;
  for (int i = 0; i < 500; ++i, std::this_thread::sleep_for(2ms)) {
    s = controller.State();
    if (s->table && s->table->objects.size() == 1 && std::abs(s->table->objects[0].y - 0.07) < 1e-12) break;
  }
  ASSERT_NE(table, nullptr);
  ASSERT_TRUE(s->table) << "the devices' table is published";
  EXPECT_NEAR(s->table->objects[0].y, 0.07, 1e-12) << "the last slide made";
  // The 50 slides and the let-go after them, none of which had run, became the let-go; the slide
  // after the let-go is one of its own.
  ASSERT_EQ(table->slides.size(), 2u);
  EXPECT_NEAR(table->slides[0].y(), 0.06, 1e-12);
  EXPECT_NEAR(table->slides[1].y(), 0.07, 1e-12);
  EXPECT_EQ(table->let_go, 1);
  EXPECT_FALSE(s->hand_move.let_go) << "the last slide did not let go";
  EXPECT_TRUE(s->error.empty()) << s->error;
  const bool warned = std::any_of(s->log.begin(), s->log.end(), [](const std::string& l) {
    return l.find("warning: moved far") != std::string::npos;
  });
  EXPECT_TRUE(warned) << "the let-go's warning is in the log";

  // An object the table does not have: the error is in the state, the controller goes on.
  controller.SlideObject("no such object", 1, 0, 0, true);
  controller.AddObject("builtin:soup_can");
  for (int i = 0; i < 500 && !(controller.State()->table && controller.State()->table->objects.size() == 2); ++i)
    std::this_thread::sleep_for(2ms);
  s = controller.State();
  EXPECT_NE(s->error.find("no object named 'no such object'"), std::string::npos) << s->error;
  ASSERT_EQ(s->table->objects.size(), 2u);
  EXPECT_EQ(s->table->objects[1].mesh, "builtin:soup_can");
  EXPECT_EQ(s->devices, "table, 2 objects") << "the devices' line follows the table";
  controller.RemoveObject("box");
  for (int i = 0; i < 500 && controller.State()->table->objects.size() != 1; ++i) std::this_thread::sleep_for(2ms);
  EXPECT_EQ(controller.State()->table->objects[0].name, "new");

  // Devices without a table say so.
  controller.OpenDevices([] { return std::make_unique<NoiseDevices>("no table"); });
  controller.Wait();
  EXPECT_EQ(controller.State()->table, nullptr);
  controller.SlideObject("box", 1, 0, 0, true);
  for (int i = 0; i < 500 && controller.State()->error.empty(); ++i) std::this_thread::sleep_for(2ms);
  EXPECT_NE(controller.State()->error.find("no table to arrange"), std::string::npos) << controller.State()->error;
}

}  // namespace
}  // namespace saccade
