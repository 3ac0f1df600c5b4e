// `saccade experiment`: the paper's Table I on the simulator (devices/sim/experiment.h), with its
// outputs: results.json, table.md, recognition.png, a confusion matrix per representation.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "app/commands.h"
#include "app/output.h"
#include "devices/sim/experiment.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "engine/util/data_dir.h"

namespace saccade::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ExperimentArgs {
  std::string objects, out = "saccade-experiment", select, head;
  uint64_t seed = 1;
  int count = 20, set_size = 5, learn_pushes = 6, test_pushes = 3;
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

const char* kRepNames[] = {"peripheral", "foveal_rbmf", "foveal_sff"};
const char* kRepTitles[] = {"peripheral", "foveal (RBMF)", "foveal (SFF)"};

// Three rates over the steps: axes, grid, one polyline per representation, a legend.
cv::Mat Plot(const sim::ExperimentResult& r) {
  const int w = 720, h = 440, left = 70, right = 50, top = 40, bottom = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t steps = r.rate[0].size();
  auto px = [&](size_t k, double v) {
    const double x = left + (steps > 1 ? static_cast<double>(k) / (steps - 1) : 0.0) * (w - left - right);
    const double y = top + (1.0 - v) * (h - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  for (int t = 0; t <= 10; ++t) {
    const double v = t / 10.0;
    cv::line(img, px(0, v), px(steps - 1, v), cv::Scalar(225, 225, 225), 1);
    char label[16];
    std::snprintf(label, sizeof label, "%d%%", t * 10);
    cv::putText(img, label, px(0, v) + cv::Point(-55, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
  }
  for (size_t k = 0; k < steps; ++k) {
    const std::string label = k == 0 ? "initial" : "push " + std::to_string(k);
    cv::putText(img, label, px(k, 0) + cv::Point(-25, 25), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 40), 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, px(0, 1), px(steps - 1, 0), cv::Scalar(0, 0, 0), 1);
  const cv::Scalar colours[] = {cv::Scalar(40, 140, 240), cv::Scalar(200, 90, 30), cv::Scalar(60, 170, 60)};
  for (int rep = 0; rep < 3; ++rep) {
    for (size_t k = 0; k + 1 < steps; ++k)
      cv::line(img, px(k, r.rate[rep][k]), px(k + 1, r.rate[rep][k + 1]), colours[rep], 2, cv::LINE_AA);
    for (size_t k = 0; k < steps; ++k) cv::circle(img, px(k, r.rate[rep][k]), 4, colours[rep], cv::FILLED, cv::LINE_AA);
    cv::line(img, cv::Point(left + 20 + rep * 210, 22), cv::Point(left + 50 + rep * 210, 22), colours[rep], 2);
    cv::putText(img, kRepTitles[rep], cv::Point(left + 56 + rep * 210, 27), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "recognition rate", cv::Point(8, h - 12), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return img;
}

void RunExperiment(const ExperimentArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!sim::HaveDisplay())
    throw std::runtime_error("the simulator renders through an X display: none is set (DISPLAY); use xvfb-run -a");
  sim::ExperimentOptions options;
  options.objects = ObjectFolders(a);
  options.seed = a.seed;
  options.set_size = a.set_size;
  options.learn_pushes = a.learn_pushes;
  options.test_pushes = a.test_pushes;
  fs::create_directories(a.out);
  options.database = (fs::path(a.out) / "objects.db").string();
  options.scenes_dir = (fs::path(a.out) / "scenes").string();
  fs::create_directories(options.scenes_dir);
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(options.database + suffix);
  const std::string head_dir = a.head.empty() ? DefaultHeadDirectory() : a.head;
  Head head = LoadHead(head_dir);
  const sim::Scene base = sim::ReadSceneFile(AssetsDir() + "/scenes/ycb_five.json", head.model);
  head.world_from_base = base.WorldFromHeadBase();
  std::printf("experiment: %zu objects, seed %llu, into %s\n", options.objects.size(),
              static_cast<unsigned long long>(a.seed), a.out.c_str());
  std::fflush(stdout);
  const sim::ExperimentResult r = sim::RunExperiment(head, base, options, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<std::string> names;
  for (const auto& ref : options.objects) names.push_back(fs::path(ref).filename().string());
  json rates = json::object(), features = json::object(), learned_features = json::object(), features3 = json::object(),
       confusion = json::object();
  for (int rep = 0; rep < 3; ++rep) {
    rates[kRepNames[rep]] = r.rate[static_cast<size_t>(rep)];
    features[kRepNames[rep]] = r.features_after_last_push[static_cast<size_t>(rep)];
    learned_features[kRepNames[rep]] = r.features_learned[static_cast<size_t>(rep)];
    features3[kRepNames[rep]] = r.features_after_3[static_cast<size_t>(rep)];
  }
  json trials = json::array();
  std::array<std::map<std::string, std::map<std::string, int>>, 3> matrix;
  for (const auto& t : r.trials) {
    const int rep = static_cast<int>(t.representation);
    trials.push_back({{"object", t.object},
                      {"step", t.step},
                      {"representation", kRepNames[rep]},
                      {"truth", t.object},
                      {"answer", t.answer},
                      {"distance", t.distance},
                      {"features", t.features},
                      {"correct", t.correct},
                      {"unconfirmed", t.unconfirmed},
                      {"message", t.message}});
    if (t.step >= 1) matrix[static_cast<size_t>(rep)][t.object][t.answer] += 1;  // after the moves
  }
  for (int rep = 0; rep < 3; ++rep) confusion[kRepNames[rep]] = matrix[static_cast<size_t>(rep)];
  json learned = json::array();
  for (const auto& l : r.learned)
    learned.push_back(
        {{"object", l.object},
         {"moves", l.moves},
         {"validated_moves", l.validated_moves},
         {"shown_by_a_move", l.shown},
         {"messages", l.messages},
         {"features", {{"peripheral", l.features[0]}, {"foveal_rbmf", l.features[1]}, {"foveal_sff", l.features[2]}}},
         {"features_after_3",
          {{"peripheral", l.features_after_3[0]},
           {"foveal_rbmf", l.features_after_3[1]},
           {"foveal_sff", l.features_after_3[2]}}},
         {"error", l.error}});
  const json doc = {{"protocol",
                     {{"objects", names},
                      {"seed", a.seed},
                      {"set_size", options.set_size},
                      {"learn_pushes", options.learn_pushes},
                      {"test_pushes", options.test_pushes},
                      {"vocabulary_words", options.vocabulary_words},
                      {"clearance_m", options.clearance}}},
                    {"recognition_rate", rates},
                    {"features_after_last_push", features},
                    {"learning_features_after_last_push", learned_features},
                    {"learning_features_after_3_pushes", features3},
                    {"tested", r.tested},
                    {"learned", learned},
                    {"confusion_after_pushes", confusion},
                    {"trials", trials},
                    {"stage_seconds", r.stage_seconds},
                    {"wall_seconds", wall}};
  std::ofstream(fs::path(a.out) / "results.json") << doc.dump(1) << "\n";

  // table.md, laid out like the paper's Table I.
  std::ostringstream md;
  md << "| representation | initial hypothesis";
  for (int k = 1; k <= options.test_pushes; ++k) md << " | push " << k;
  md << " | features after " << options.test_pushes << " pushes | learned features after " << options.learn_pushes
     << " pushes (after 3) |\n|---";
  for (int k = 0; k <= options.test_pushes + 2; ++k) md << "|---";
  md << "|\n";
  for (int rep = 0; rep < 3; ++rep) {
    md << "| " << kRepTitles[rep];
    for (double x : r.rate[static_cast<size_t>(rep)]) {
      char cell[16];
      std::snprintf(cell, sizeof cell, "%.0f %%", 100 * x);
      md << " | " << cell;
    }
    char cell[80];
    std::snprintf(cell, sizeof cell, "%.1f | %.1f (%.1f)", r.features_after_last_push[static_cast<size_t>(rep)],
                  r.features_learned[static_cast<size_t>(rep)], r.features_after_3[static_cast<size_t>(rep)]);
    md << " | " << cell << " |\n";
  }
  {
    // How many right answers after a push came from the view the head looked at, the object's
    // motion not being confirmed (the session's recognise_unconfirmed fallback).
    std::array<std::vector<int>, 3> fallback;
    for (auto& f : fallback) f.assign(static_cast<size_t>(options.test_pushes) + 1, 0);
    for (const auto& t : r.trials)
      if (t.unconfirmed && t.correct) ++fallback[static_cast<size_t>(t.representation)][static_cast<size_t>(t.step)];
    md << "\nRight answers after each push from an unconfirmed view (the object's motion not confirmed: what the "
          "head looked at was recognised):";
    for (int rep = 1; rep < 3; ++rep) {
      md << (rep == 1 ? " " : "; ") << kRepTitles[rep];
      for (int k = 1; k <= options.test_pushes; ++k)
        md << (k == 1 ? " " : " / ") << fallback[static_cast<size_t>(rep)][static_cast<size_t>(k)];
    }
    md << ".\n";
  }
  md << "\n" << r.tested << " objects recognised, seed " << a.seed << ", " << static_cast<int>(wall) << " s.\n";
  std::ofstream(fs::path(a.out) / "table.md") << md.str();
  WritePng(fs::path(a.out) / "recognition.png", Plot(r));
  // Confusion matrices (after the pushes): rows truth, columns answers.
  for (int rep = 0; rep < 3; ++rep) {
    std::ofstream csv(fs::path(a.out) / (std::string("confusion_") + kRepNames[rep] + ".csv"));
    std::vector<std::string> cols = names;
    cols.push_back("unknown");
    cols.push_back("none");
    csv << "truth";
    for (const auto& c : cols) csv << "," << c;
    csv << "\n";
    for (const auto& t : names) {
      csv << t;
      for (const auto& c : cols) {
        const auto& row = matrix[static_cast<size_t>(rep)][t];
        const auto it = row.find(c);
        csv << "," << (it == row.end() ? 0 : it->second);
      }
      csv << "\n";
    }
  }
  std::printf("\n%s\nwall time %.0f s; stages:", md.str().c_str(), wall);
  for (const auto& [stage, s] : r.stage_seconds) std::printf(" %s %.1f s;", stage.c_str(), s);
  std::printf("\nwritten to %s\n", fs::absolute(a.out).string().c_str());
}

}  // namespace

void RegisterExperimentCommand(CLI::App& app, std::vector<Command>& commands) {
  auto* sub = app.add_subcommand("experiment",
                                 "the paper's Table I on the simulator: learn 20 objects in sets of 5 (6 teacher moves "
                                 "each), then recognise them in new arrangements over 3 moves");
  auto a = std::make_shared<ExperimentArgs>();
  sub->add_option("--objects", a->objects, "folder of objects in the YCB layout (NAME/textured.obj)")->required();
  sub->add_option("--seed", a->seed, "seed of the arrangements and the teacher's moves")->capture_default_str();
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
  commands.push_back({sub, [a] { RunExperiment(*a); }});
}

}  // namespace saccade::app
