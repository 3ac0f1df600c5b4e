// `saccade gui` (and `saccade` alone): the teaching program's window on the simulated head. The
// devices are made on the controller's worker thread, where the simulator's renderer keeps its own
// offscreen GL context; the window's context stays on the UI thread.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "app/commands.h"
#include "devices/camera/replay.h"
#include "devices/real/real_devices.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_devices.h"
#include "engine/session/controller.h"
#include "engine/util/data_dir.h"
#include "ui/gui.h"

namespace saccade::app {
namespace {
namespace fs = std::filesystem;

struct GuiArgs {
  std::string scene, db, head, status, replay, devices, record;
  uint64_t seed = 1;
  int pushes = 3;
  double resume_s = 1.0;
  int width = 1280, height = 800;
};

/// A recorded session replayed (devices/camera/replay.h): the recorded frames, head and teacher
/// ("Replay the move"); every new session starts the recording again with its recorded inputs.
class ReplayDeviceSet : public DeviceSet {
 public:
  ReplayDeviceSet(const std::string& directory, const std::string& head_dir)
      : directory_(directory), replay_(directory) {
    const RecordingHeader& header = replay_.recording().header;
    const std::string dir = !head_dir.empty()                ? head_dir
                            : !header.head_directory.empty() ? header.head_directory
                                                             : DefaultHeadDirectory();
    head_ = LoadHead(dir);
    head_.world_from_base = header.world_from_base;
  }
  const Head& head() const override { return head_; }
  HeadActuator& actuator() override { return replay_.head(); }
  FrameSource& cameras() override { return replay_.cameras(); }
  Teacher* automatic_teacher() override { return &replay_.teacher(); }
  bool PersonCanMove() const override { return false; }
  void PrepareSession(LearningOptions* options) override {
    replay_.Rewind();
    if (const RecordedEvent* inputs = replay_.Inputs()) {
      options->chosen_hypothesis = inputs->hypothesis;
      options->pushes = inputs->pushes;
      options->foveal_rbmf = inputs->rbmf;
      options->foveal_sff = inputs->sff;
    }
  }
  std::string HeadDirectory() const override { return replay_.recording().header.head_directory; }
  std::string Describe() const override {
    return "recording " + directory_ + " (" + std::to_string(replay_.recording().events.size()) + " events)";
  }

 private:
  std::string directory_;
  ReplayDevices replay_;
  Head head_;
};

/// A real head from a device file (devices/real): the person at the robot moves the objects.
class RealDeviceSet : public DeviceSet {
 public:
  explicit RealDeviceSet(const std::string& file) : real_(file) {}
  const Head& head() const override { return real_.head(); }
  HeadActuator& actuator() override { return real_.actuator(); }
  FrameSource& cameras() override { return real_.cameras(); }
  std::string Describe() const override { return real_.Describe(); }
  std::string HeadDirectory() const override {
    return real_.file().head_description.empty() ? DefaultHeadDirectory() : real_.file().head_description;
  }

 private:
  RealDevices real_;
};

/// The database a user's sessions go to when none is given: $XDG_DATA_HOME/saccade/objects.db
/// (~/.local/share/saccade/objects.db).
std::string DefaultDatabase() {
  fs::path dir;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg)
    dir = xdg;
  else if (const char* home = std::getenv("HOME"); home && *home)
    dir = fs::path(home) / ".local" / "share";
  else
    dir = fs::current_path();
  dir /= "saccade";
  fs::create_directories(dir);
  return (dir / "objects.db").string();
}

void RunGuiCommand(const GuiArgs& a) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw std::runtime_error(
        "no X display (DISPLAY is not set): the window and the simulator's renderer need one; run it on a desktop, "
        "or under xvfb-run -a -s \"-screen 0 1280x800x24\"");
  const std::string scene = a.scene.empty() ? (fs::path(AssetsDir()) / "scenes" / "default.json").string() : a.scene;
  const std::string head_dir = a.head.empty() ? DefaultHeadDirectory() : a.head;
  const uint64_t seed = a.seed;
  ui::GuiOptions options;
  options.width = a.width;
  options.height = a.height;
  options.session.pushes = a.pushes;
  options.scene = scene;
  options.status_file = a.status;
  options.scene_devices = [head_dir, seed](const std::string& file) -> DeviceFactory {
    return [file, head_dir, seed] { return std::make_unique<sim::SimDeviceSet>(file, head_dir, seed); };
  };
  if ((!a.replay.empty()) + (!a.scene.empty()) + (!a.devices.empty()) > 1)
    throw std::invalid_argument("give one of --scene, --devices and --replay");
  SessionController controller;
  controller.OpenDatabase(a.db.empty() ? DefaultDatabase() : a.db);
  if (!a.record.empty()) controller.RecordSessions(a.record);
  controller.SetResumeInterval(std::chrono::milliseconds(static_cast<long>(1000 * a.resume_s)));
  if (!a.devices.empty()) {
    const std::string file = a.devices;
    options.scene.clear();
    controller.OpenDevices([file] { return std::make_unique<RealDeviceSet>(file); }, options.session);
  } else if (!a.replay.empty()) {
    const std::string replay = a.replay, head = a.head;
    options.scene.clear();
    controller.OpenDevices([replay, head] { return std::make_unique<ReplayDeviceSet>(replay, head); }, options.session);
  } else {
    controller.OpenDevices(options.scene_devices(scene), options.session);
  }
  const int status = ui::RunGui(controller, options);
  if (status != 0) throw std::runtime_error("the window could not be opened");
}

}  // namespace

void RegisterGuiCommand(CLI::App& app, std::vector<Command>& commands) {
  auto* sub = app.add_subcommand("gui", "The teaching program's window (the default when no command is given)");
  sub->footer(
      "\nOn the simulated head (--scene), a real head (--devices) or a recording (--replay). Without an X\n"
      "display it says so and exits with status 1. The window is described in docs/guide.md.");
  auto a = std::make_shared<GuiArgs>();
  sub->add_option("--scene", a->scene, "scene file of the simulated head (default: the shipped default scene)");
  sub->add_option("--devices", a->devices,
                  "device file (JSON) of a real head: its controller and cameras (see `saccade devices list`)");
  sub->add_option("--replay", a->replay,
                  "a recorded session (saccade learn --record DIR) instead of the simulator: its frames, head and "
                  "teacher; each new session replays it from the start");
  sub->add_option("--record", a->record,
                  "record every session into a new folder DIR/session-NNN (replay one with `saccade replay`)");
  sub->add_option("--db", a->db, "object database (default: $XDG_DATA_HOME/saccade/objects.db; created when missing)");
  sub->add_option("--head", a->head, "head description directory (default: the shipped one)");
  sub->add_option("--seed", a->seed, "seed of the simulated teacher's moves")->capture_default_str();
  sub->add_option("--pushes", a->pushes, "teacher moves per session (the parameters tab changes it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  sub->add_option("--resume-every", a->resume_s,
                  "seconds between tries of a session paused by a device fault (\"Try again now\" tries at once)")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  sub->add_option("--width", a->width, "window width")->capture_default_str()->check(CLI::Range(640, 8192));
  sub->add_option("--height", a->height, "window height")->capture_default_str()->check(CLI::Range(480, 8192));
  sub->add_option("--status", a->status,
                  "rewrite FILE with a JSON of what the window shows whenever it changes (for scripts and tests)");
  commands.push_back({sub, [a] { RunGuiCommand(*a); }});
}

void RunDefaultGui() { RunGuiCommand(GuiArgs{}); }

}  // namespace saccade::app
