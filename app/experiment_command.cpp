// `saccade experiment`: the paper's Table I on the simulator (experiment/protocol.h). One seed
// writes results.json, table.md, recognition.png and a confusion matrix per representation;
// several (--seeds) run each seed in a process of its own into OUT/seed-N, --jobs at a time, and
// pool them into aggregate.json, table.md and recognition.png (experiment/aggregate.h).
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "app/commands.h"
#include "app/output.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "engine/util/data_dir.h"
#include "experiment/aggregate.h"
#include "experiment/protocol.h"
#include "experiment/report.h"
#include "experiment/results.h"

extern char** environ;

namespace saccade::app {
namespace fs = std::filesystem;
using namespace saccade::experiment;

namespace {

struct ExperimentArgs {
  std::string objects, out = "saccade-experiment", select, head, seeds, learned;
  uint64_t seed = 1;
  int count = 20, set_size = 5, learn_pushes = 6, test_pushes = 3, jobs = 0;
  bool paper = false;
  std::vector<std::string> without;
};

std::vector<std::string> SplitNames(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The object folders: those named by --select (in that order), or the first `count` by name.
std::vector<std::string> ObjectFolders(const ExperimentArgs& a) {
  if (!fs::is_directory(a.objects)) throw std::runtime_error(a.objects + ": not a folder");
  std::vector<std::string> all;
  for (const auto& e : fs::directory_iterator(a.objects))
    if (e.is_directory() && fs::exists(e.path() / "textured.obj")) all.push_back(e.path().filename().string());
  std::sort(all.begin(), all.end());
  std::vector<std::string> names;
  if (!a.select.empty()) {
    names = SplitNames(a.select);
    for (const auto& n : names)
      if (!std::binary_search(all.begin(), all.end(), n))
        throw std::runtime_error(a.objects + ": no object folder '" + n + "' with a textured.obj");
    if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
      throw std::runtime_error("--select names an object twice");
  } else {
    if (static_cast<int>(all.size()) < a.count)
      throw std::runtime_error(a.objects + ": " + std::to_string(all.size()) + " object folders with a textured.obj, " +
                               std::to_string(a.count) + " needed");
    names.assign(all.begin(), all.begin() + a.count);
  }
  std::vector<std::string> refs;
  for (const auto& n : names) refs.push_back(fs::absolute(fs::path(a.objects) / n).lexically_normal().string());
  return refs;
}

Method MethodOf(const ExperimentArgs& a) {
  Method method = a.paper ? Method::Paper() : Method();
  for (const auto& name : a.without) {
    const auto addition = AdditionFromName(name);
    if (!addition) {
      std::string known;
      for (const AdditionInfo& info : Additions()) known += std::string(known.empty() ? "" : ", ") + info.name;
      throw std::runtime_error("--without: no addition '" + name + "' (there are " + known + ")");
    }
    method.TurnOff(*addition);
  }
  return method;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

std::vector<uint64_t> SeedList(const std::string& text) {
  std::vector<uint64_t> seeds;
  for (const auto& item : SplitNames(text)) {
    size_t used = 0;
    uint64_t seed = 0;
    try {
      seed = std::stoull(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || item[0] == '-') throw std::runtime_error("--seeds: '" + item + "' is not a seed");
    if (std::find(seeds.begin(), seeds.end(), seed) != seeds.end())
      throw std::runtime_error("--seeds: seed " + item + " comes twice");
    seeds.push_back(seed);
  }
  if (seeds.empty()) throw std::runtime_error("--seeds: no seed");
  return seeds;
}

void WriteSeedOutputs(const fs::path& out, const SeedRun& run) {
  WriteText(out / "results.json", ToJson(run).dump(1) + "\n");
  WriteText(out / "table.md", SeedTable(run));
  WritePng(out / "recognition.png", SeedPlot(run));
  for (Representation r : {Representation::kPeripheral, Representation::kFovealRbmf, Representation::kFovealSff})
    WriteText(out / (std::string("confusion_") + RepresentationName(r) + ".csv"), ConfusionCsv(run, r));
}

// The learning stage of an earlier run of the same protocol and seed (its output folder), for the
// recognition stage to run on again.
LearnedStage ReadLearnedStage(const fs::path& dir, const ExperimentOptions& options) {
  const std::string results = (dir / "results.json").string();
  const SeedRun run = ReadSeedRun(results);
  const ExperimentOptions& was = run.options;
  std::vector<std::string> names;
  for (const auto& ref : options.objects) names.push_back(ObjectName(ref));
  auto differs = [&](const char* what, const std::string& then, const std::string& now) {
    return std::runtime_error(results + ": learned with " + what + " " + then + ", not " + now +
                              " (--learned needs the same objects, seed, set size and learning moves)");
  };
  if (was.objects != names) throw differs("other objects:", JoinNames(was.objects), JoinNames(names));
  if (was.seed != options.seed) throw differs("seed", std::to_string(was.seed), std::to_string(options.seed));
  if (was.set_size != options.set_size)
    throw differs("sets of", std::to_string(was.set_size), std::to_string(options.set_size));
  if (was.learn_pushes != options.learn_pushes)
    throw differs("learning moves", std::to_string(was.learn_pushes), std::to_string(options.learn_pushes));
  if (run.result.learning.facing.empty())
    throw std::runtime_error(results + ": no 'learned_facing_rad' (how each object faced the head after learning)");
  LearnedStage stage;
  stage.database = (dir / "objects.db").string();
  stage.method = was.method;
  stage.learning = run.result.learning;
  return stage;
}

void RunOneSeed(const ExperimentArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!sim::HaveDisplay())
    throw std::runtime_error("the simulator renders through an X display: none is set (DISPLAY); use xvfb-run -a");
  ExperimentOptions options;
  options.objects = ObjectFolders(a);
  options.seed = a.seed;
  options.set_size = a.set_size;
  options.learn_pushes = a.learn_pushes;
  options.test_pushes = a.test_pushes;
  options.method = MethodOf(a);
  if (!a.learned.empty()) options.learned = ReadLearnedStage(a.learned, options);
  fs::create_directories(a.out);
  if (!options.learned) {
    options.database = (fs::path(a.out) / "objects.db").string();
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(options.database + suffix);
  }
  options.scenes_dir = (fs::path(a.out) / "scenes").string();
  fs::create_directories(options.scenes_dir);
  const std::string head_dir = a.head.empty() ? DefaultHeadDirectory() : a.head;
  Head head = LoadHead(head_dir);
  const sim::Scene base = sim::ReadSceneFile(AssetsDir() + "/scenes/ycb_five.json", head.model);
  head.world_from_base = base.WorldFromHeadBase();
  std::printf("experiment: %zu objects, seed %llu, method %s, into %s\n", options.objects.size(),
              static_cast<unsigned long long>(a.seed), options.method.Name().c_str(), a.out.c_str());
  std::fflush(stdout);
  SeedRun run;
  run.result = RunExperiment(head, base, options, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.options = options;
  run.options.objects.clear();
  for (const auto& ref : options.objects) run.options.objects.push_back(ObjectName(ref));
  WriteSeedOutputs(a.out, run);
  std::printf("\n%s\nwall time %.0f s; stages:", SeedTable(run).c_str(), run.wall_seconds);
  for (const auto& [stage, s] : run.result.stage_seconds) std::printf(" %s %.1f s;", stage.c_str(), s);
  std::printf("\nwritten to %s\n", fs::absolute(a.out).string().c_str());
}

// The command line of one seed's run: this command's options with --seed instead of --seeds.
std::vector<std::string> SeedCommand(const ExperimentArgs& a, uint64_t seed, const fs::path& out) {
  std::vector<std::string> argv{"/proc/self/exe", "experiment",
                                "--objects",      a.objects,
                                "--seed",         std::to_string(seed),
                                "--out",          out.string(),
                                "--set-size",     std::to_string(a.set_size),
                                "--learn-pushes", std::to_string(a.learn_pushes),
                                "--test-pushes",  std::to_string(a.test_pushes)};
  if (!a.select.empty())
    argv.insert(argv.end(), {"--select", a.select});
  else
    argv.insert(argv.end(), {"--count", std::to_string(a.count)});
  if (!a.head.empty()) argv.insert(argv.end(), {"--head", a.head});
  if (a.paper) argv.push_back("--paper");
  for (const auto& w : a.without) argv.insert(argv.end(), {"--without", w});
  if (!a.learned.empty())
    argv.insert(argv.end(), {"--learned", (fs::path(a.learned) / ("seed-" + std::to_string(seed))).string()});
  return argv;
}

// A seed's process, its output read line by line.
struct SeedProcess {
  uint64_t seed = 0;
  pid_t pid = -1;
  int fd = -1;
  std::string pending;                  // a line not finished yet
  std::vector<std::string> last_lines;  // for the message when it fails
};

SeedProcess Spawn(const std::vector<std::string>& args, uint64_t seed) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("experiment: pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  std::vector<char*> argv;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  SeedProcess p;
  p.seed = seed;
  const int error = posix_spawn(&p.pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (error != 0) {
    close(fds[0]);
    throw std::runtime_error(std::string("experiment: cannot start the run of a seed: ") + std::strerror(error));
  }
  p.fd = fds[0];
  return p;
}

// Reads what is there; false at the end of the output.
bool ReadLines(SeedProcess& p) {
  char buffer[4096];
  const ssize_t n = read(p.fd, buffer, sizeof buffer);
  if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
  if (n > 0) p.pending.append(buffer, static_cast<size_t>(n));
  size_t end;
  while ((end = p.pending.find('\n')) != std::string::npos || (n <= 0 && !p.pending.empty())) {
    const std::string line = p.pending.substr(0, end);
    p.pending.erase(0, end == std::string::npos ? std::string::npos : end + 1);
    std::printf("seed %-4llu %s\n", static_cast<unsigned long long>(p.seed), line.c_str());
    p.last_lines.push_back(line);
    if (p.last_lines.size() > 5) p.last_lines.erase(p.last_lines.begin());
  }
  std::fflush(stdout);
  return n > 0;
}

// Runs every seed, `jobs` at a time; the seeds that failed, with their last lines.
std::vector<std::string> RunSeedProcesses(const ExperimentArgs& a, const std::vector<uint64_t>& seeds, int jobs) {
  std::vector<std::string> failures;
  std::vector<SeedProcess> running;
  size_t next = 0;
  while (next < seeds.size() || !running.empty()) {
    while (next < seeds.size() && static_cast<int>(running.size()) < jobs) {
      const fs::path out = fs::path(a.out) / ("seed-" + std::to_string(seeds[next]));
      running.push_back(Spawn(SeedCommand(a, seeds[next], out), seeds[next]));
      ++next;
    }
    std::vector<pollfd> fds;
    for (const auto& p : running) fds.push_back({p.fd, POLLIN, 0});
    if (poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR)
      throw std::runtime_error(std::string("experiment: poll: ") + std::strerror(errno));
    for (size_t i = running.size(); i-- > 0;) {
      if (fds[i].revents == 0 || ReadLines(running[i])) continue;
      SeedProcess& p = running[i];
      close(p.fd);
      int status = 0;
      waitpid(p.pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::string why = "seed " + std::to_string(p.seed) + " failed";
        if (!p.last_lines.empty()) why += ": " + p.last_lines.back();
        failures.push_back(why);
      }
      running.erase(running.begin() + static_cast<long>(i));
    }
  }
  return failures;
}

void RunSeeds(const ExperimentArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!sim::HaveDisplay())
    throw std::runtime_error("the simulator renders through an X display: none is set (DISPLAY); use xvfb-run -a");
  const std::vector<uint64_t> seeds = SeedList(a.seeds);
  ObjectFolders(a);  // refused here, before any seed starts, when the objects are not there
  const Method method = MethodOf(a);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  fs::create_directories(a.out);
  std::printf("experiment: %zu seeds, method %s, %d at a time, into %s\n", seeds.size(), method.Name().c_str(), jobs,
              a.out.c_str());
  std::fflush(stdout);
  const std::vector<std::string> failures = RunSeedProcesses(a, seeds, jobs);
  if (!failures.empty()) {
    std::string text;
    for (const auto& f : failures) text += (text.empty() ? "" : "; ") + f;
    throw std::runtime_error("experiment: " + text);
  }
  std::vector<SeedRun> runs;
  for (uint64_t seed : seeds)
    runs.push_back(ReadSeedRun((fs::path(a.out) / ("seed-" + std::to_string(seed)) / "results.json").string()));
  const Aggregate aggregate = Pool(runs);
  nlohmann::json doc = ToJson(aggregate);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  doc["aggregate_wall_seconds"] = wall;
  WriteText(fs::path(a.out) / "aggregate.json", doc.dump(1) + "\n");
  const std::string table = AggregateTable(aggregate);
  WriteText(fs::path(a.out) / "table.md", table);
  WritePng(fs::path(a.out) / "recognition.png", AggregatePlot(aggregate));
  std::printf("\n%s\nwall time %.0f s\nwritten to %s\n", table.c_str(), wall, fs::absolute(a.out).string().c_str());
}

std::string AdditionsHelp() {
  std::string text = "turn off one of the additions to the paper's method (repeatable):";
  for (const AdditionInfo& info : Additions()) text += std::string("\n  ") + info.name + ": " + info.meaning;
  return text;
}

}  // namespace

void RegisterExperimentCommand(CLI::App& app, std::vector<Command>& commands) {
  auto* sub = app.add_subcommand("experiment",
                                 "the paper's Table I on the simulator: learn 20 objects in sets of 5 (6 teacher moves "
                                 "each), then recognise them in new arrangements over 3 moves");
  sub->footer(
      "\nOne seed writes to --out results.json (every trial, who chose it, the looks, the method),\n"
      "table.md, recognition.png, the confusion matrices and the arrangements. --seeds runs each seed into\n"
      "DIR/seed-N/ and pools them into aggregate.json, table.md and recognition.png with 95 % intervals.\n"
      "--paper runs the paper's method alone; --without NAME turns one addition off (docs/method.md).\n"
      "--learned DIR recognises again on the objects an earlier run learned (its objects.db), in the same\n"
      "arrangements: one recognition against another (--without NAME) on one learning.\n"
      "The protocol and the figures: docs/evaluation.md.");
  auto a = std::make_shared<ExperimentArgs>();
  sub->add_option("--objects", a->objects, "folder of objects in the YCB layout (NAME/textured.obj)")->required();
  auto* seed =
      sub->add_option("--seed", a->seed, "seed of the arrangements and the teacher's moves")->capture_default_str();
  sub->add_option("--seeds", a->seeds,
                  "several seeds, N,N,...: each runs into OUT/seed-N, and OUT/aggregate.json, table.md and "
                  "recognition.png pool them with 95 % intervals (development seeds 1-5, check seeds 101-105)")
      ->excludes(seed);
  sub->add_option("--jobs", a->jobs, "with --seeds: seeds run at a time (default: the cores)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--out", a->out, "output folder")->capture_default_str();
  sub->add_option("--select", a->select, "the objects, NAME,NAME,... (default: the first 20 folders by name)");
  sub->add_option("--head", a->head, "head description directory (default: the shipped one)");
  sub->add_option("--count", a->count, "objects without --select: the first COUNT folders by name")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--set-size", a->set_size, "objects on the table at a time")
      ->capture_default_str()
      ->check(CLI::Range(1, 10));
  sub->add_option("--learn-pushes", a->learn_pushes, "teacher moves per object while learning")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  sub->add_option("--test-pushes", a->test_pushes, "teacher moves per object while recognising")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  sub->add_flag("--paper", a->paper, "the paper's method alone: every addition below off");
  sub->add_option("--learned", a->learned,
                  "an earlier run's output folder (of the same objects, seed, set size and learning moves; with "
                  "--seeds, holding seed-N for each): recognise again on its learned objects, without learning");
  sub->add_option("--without", a->without, AdditionsHelp())->delimiter(',');
  commands.push_back({sub, [a] {
                        if (a->seeds.empty())
                          RunOneSeed(*a);
                        else
                          RunSeeds(*a);
                      }});
}

}  // namespace saccade::app
