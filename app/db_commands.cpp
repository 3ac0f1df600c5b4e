// `saccade db ...`: the object database from the command line (learn from photographs,
// recognise, list, show, rename, merge, delete, export, import, vocabulary).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>

#include "app/commands.h"
#include "engine/recognition/image_views.h"
#include "engine/store/recheck.h"
#include "engine/store/store.h"

namespace saccade::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Photograph {
  std::string path, label;
};

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".bmp";
}

// A sort key that orders the numbers in a name by value ("obj9" before "obj10").
std::vector<std::pair<long, std::string>> NaturalKey(const std::string& s) {
  std::vector<std::pair<long, std::string>> k;
  std::string text;
  for (size_t i = 0; i < s.size();) {
    if (std::isdigit(static_cast<unsigned char>(s[i]))) {
      size_t j = i;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      k.emplace_back(std::stol(s.substr(i, std::min<size_t>(j - i, 15))), text);
      text.clear();
      i = j;
    } else {
      text += s[i++];
    }
  }
  k.emplace_back(-1, text);
  return k;
}

// DIR/<label>/*.png, or with `pattern` the files of DIR whose name matches it wholly, labelled by
// its first group.
std::vector<Photograph> FindPhotographs(const std::string& dir, const std::string& pattern) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder");
  std::vector<Photograph> out;
  if (!pattern.empty()) {
    std::regex re;
    try {
      re = std::regex(pattern, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw std::runtime_error("--pattern '" + pattern + "': " + e.what());
    }
    if (re.mark_count() < 1) throw std::runtime_error("--pattern '" + pattern + "' needs a group for the label");
    for (const auto& e : fs::directory_iterator(dir)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && std::regex_match(name, m, re)) out.push_back({e.path().string(), m[1].str()});
    }
  } else {
    for (const auto& d : fs::directory_iterator(dir)) {
      if (!d.is_directory()) continue;
      for (const auto& e : fs::directory_iterator(d.path()))
        if (e.is_regular_file() && IsImageFile(e.path()))
          out.push_back({e.path().string(), d.path().filename().string()});
    }
  }
  // Natural order: by label, then by the file name's numbers.
  std::sort(out.begin(), out.end(), [&](const Photograph& a, const Photograph& b) {
    const auto ka = NaturalKey(a.label), kb = NaturalKey(b.label);
    if (ka != kb) return ka < kb;
    return NaturalKey(a.path) < NaturalKey(b.path);
  });
  if (out.empty())
    throw std::runtime_error(dir + ": no photographs found" +
                             (pattern.empty() ? std::string(" (expected DIR/<label>/*.png)")
                                              : " whose name matches --pattern '" + pattern + "'"));
  return out;
}

// Features of every photograph (in parallel), and with `thumbnails` each one's thumbnail; throws
// naming the first unreadable one.
std::vector<ImageView> ExtractAll(const std::vector<Photograph>& photos, const ImageViewOptions& options,
                                  std::vector<cv::Mat>* thumbnails = nullptr) {
  std::vector<ImageView> views(photos.size());
  std::vector<std::string> errors(photos.size());
  if (thumbnails) thumbnails->assign(photos.size(), cv::Mat());
  cv::parallel_for_(cv::Range(0, static_cast<int>(photos.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      cv::Mat img = cv::imread(photos[i].path, cv::IMREAD_COLOR);
      if (img.empty()) {
        errors[i] = photos[i].path + ": cannot be read as an image";
        continue;
      }
      try {
        views[i] = ExtractImageView(img, options);
        if (thumbnails) (*thumbnails)[i] = Thumbnail(img, views[i].image, options.hue.ellipse_sigmas);
      } catch (const std::exception& e) {
        errors[i] = photos[i].path + ": " + e.what();
      }
    }
  });
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
  return views;
}

ObjectInfo RequireObject(const ObjectStore& store, const std::string& name) {
  const auto o = store.FindObject(name);
  if (!o) throw std::runtime_error(store.path() + ": no object named \"" + name + "\"");
  return *o;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct LearnArgs {
  std::string db, dir, pattern;
  int words = 500;
  bool rebuild = false;
};

void RunLearnImages(const LearnArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto photos = FindPhotographs(a.dir, a.pattern);
  // An existing database is checked (and a damaged one refused) before the photographs are read;
  // a new one is made only once they all could be.
  std::unique_ptr<ObjectStore> opened;
  if (fs::exists(a.db)) opened = std::make_unique<ObjectStore>(a.db, ObjectStore::Mode::kReadWrite);
  const ImageViewOptions options;
  std::printf("%zu photographs in %s: extracting features...\n", photos.size(), a.dir.c_str());
  std::fflush(stdout);
  std::vector<cv::Mat> thumbnails;
  const auto views = ExtractAll(photos, options, &thumbnails);
  const double extract_s = Seconds(t0);
  if (!opened) opened = std::make_unique<ObjectStore>(a.db, ObjectStore::Mode::kCreate);
  ObjectStore& store = *opened;
  // The vocabulary: the store's, or built now from everything stored and these photographs.
  double vocabulary_s = 0;
  auto vocabulary = store.LoadVocabulary();
  if (!vocabulary || a.rebuild) {
    const auto tv = std::chrono::steady_clock::now();
    cv::Mat all = store.AllDescriptors();
    for (const auto& v : views) all.push_back(v.descriptors);
    VocabularyOptions vo;
    vo.words = a.words;
    if (all.rows < vo.words)
      throw std::runtime_error("only " + std::to_string(all.rows) + " features for a vocabulary of " +
                               std::to_string(vo.words) + " words: use --words with fewer");
    std::printf("building a vocabulary of %d words from %d descriptors...\n", vo.words, all.rows);
    std::fflush(stdout);
    store.SetVocabulary(Vocabulary::Build(all, vo));
    vocabulary_s = Seconds(tv);
  }
  SessionRecord session;
  session.kind = SessionKind::kImages;
  session.source = fs::absolute(a.dir).string();
  session.parameters = json{{"pattern", a.pattern}, {"min_side", options.min_side}}.dump();
  const int64_t session_id = store.AddSession(session);
  std::map<std::string, std::vector<ViewRecord>> by_label;
  size_t features = 0;
  for (size_t i = 0; i < photos.size(); ++i) {
    ViewRecord v;
    v.session = session_id;
    v.representation = "image";
    v.source = photos[i].path;
    v.descriptors = views[i].descriptors;
    v.image = views[i].image;
    v.colour = views[i].colour;
    v.appearance.hue = views[i].hue;
    v.thumbnail = thumbnails[i];
    features += v.descriptors.rows;
    by_label[photos[i].label].push_back(std::move(v));
  }
  int added = 0, extended = 0;
  for (auto& [label, vs] : by_label) {
    if (const auto o = store.ObjectNamed(label)) {
      store.AddViews(o->id, std::move(vs));
      ++extended;
    } else {
      store.AddObject(label, std::move(vs));
      ++added;
    }
  }
  store.LearnUnknownThresholds();
  const double threshold = store.UnknownThreshold("image");
  std::printf(
      "learned %zu views (%zu features, %.1f per view) of %zu objects (%d new, %d extended) into %s\n"
      "vocabulary: %d words; unknown threshold (leave-one-out): %.3f\n"
      "time: %.1f s (features %.1f s, vocabulary %.1f s)\n",
      photos.size(), features, static_cast<double>(features) / photos.size(), by_label.size(), added, extended,
      a.db.c_str(), store.LoadVocabulary()->size(), threshold, Seconds(t0), extract_s, vocabulary_s);
}

struct RecognizeArgs {
  std::string db, dir, pattern, representation = "image";
  bool as_json = false, no_unknown = false;
  int k = 1;
  double bof_weight = RecognitionOptions{}.bof_weight;
};

void RunRecognize(const RecognizeArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  ObjectStore store(a.db, ObjectStore::Mode::kReadOnly);
  const auto photos = FindPhotographs(a.dir, a.pattern);
  const auto vocabulary = store.LoadVocabulary();
  const RecognitionIndex index = store.Index(a.representation);
  if (index.empty()) throw std::runtime_error(a.db + ": no views of representation \"" + a.representation + "\"");
  RecognitionOptions o;
  o.k = a.k;
  o.bof_weight = a.bof_weight;
  o.unknown_threshold = a.no_unknown ? -1 : store.UnknownThreshold(a.representation);
  o.Check();
  std::map<int64_t, std::string> names;
  for (const auto& obj : store.Objects()) names[obj.id] = obj.name;
  std::set<std::string> known;
  for (const auto& [id, n] : names) known.insert(n);
  const auto views = ExtractAll(photos, ImageViewOptions{});
  const auto t1 = std::chrono::steady_clock::now();
  json answers = json::array();
  std::map<std::string, std::map<std::string, int>> confusion;
  int correct = 0, known_n = 0, known_ok = 0, unknown_n = 0, unknown_ok = 0;
  for (size_t i = 0; i < photos.size(); ++i) {
    const Appearance q = Describe(vocabulary ? *vocabulary : Vocabulary(), views[i].descriptors, views[i].hue);
    const auto r = index.Recognise(q, o);
    const std::string answer = r.unknown ? "unknown" : (r.object >= 0 ? names[r.object] : "unknown");
    const bool is_known = known.count(photos[i].label) > 0;
    const bool ok = is_known ? answer == photos[i].label : answer == "unknown";
    correct += ok;
    (is_known ? known_n : unknown_n) += 1;
    (is_known ? known_ok : unknown_ok) += ok;
    confusion[photos[i].label][answer] += 1;
    json nearest = json::array();
    for (const auto& m : r.nearest)
      nearest.push_back({{"object", names[m.object]}, {"distance", m.distance}, {"bof", m.bof}, {"hue", m.hue}});
    answers.push_back({{"image", photos[i].path},
                       {"truth", photos[i].label},
                       {"answer", answer},
                       {"correct", ok},
                       {"distance", r.distance},
                       {"nearest", nearest}});
  }
  const double query_ms = 1000 * Seconds(t1) / photos.size();
  const double accuracy = static_cast<double>(correct) / photos.size();
  if (a.as_json) {
    json c = json::object();
    for (const auto& [truth, row] : confusion) c[truth] = row;
    json out = {{"database", a.db},
                {"representation", a.representation},
                {"images", photos.size()},
                {"accuracy", accuracy},
                {"known", {{"images", known_n}, {"correct", known_n ? double(known_ok) / known_n : 0.0}}},
                {"unknown", {{"images", unknown_n}, {"rejected", unknown_n ? double(unknown_ok) / unknown_n : 0.0}}},
                {"unknown_threshold", o.unknown_threshold},
                {"confusion", c},
                {"answers", answers},
                {"ms_per_query", query_ms}};
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  for (const auto& ans : answers)
    if (!ans["correct"].get<bool>())
      std::printf("%s: %s, answered %s (distance %.3f)\n", ans["image"].get<std::string>().c_str(),
                  ans["truth"].get<std::string>().c_str(), ans["answer"].get<std::string>().c_str(),
                  ans["distance"].get<double>());
  std::printf("confusion (truth: answers):\n");
  for (const auto& [truth, row] : confusion) {
    std::printf("  %s:", truth.c_str());
    for (const auto& [ans, n] : row) std::printf(" %s %d", ans.c_str(), n);
    std::printf("\n");
  }
  std::printf("accuracy %.2f %% (%d of %zu); known objects %d of %d correct; unknown %d of %d answered unknown\n",
              100 * accuracy, correct, photos.size(), known_ok, known_n, unknown_ok, unknown_n);
  std::printf("unknown threshold %.3f; %.2f ms per query (features excluded); total %.1f s\n", o.unknown_threshold,
              query_ms, Seconds(t0));
}

void RunList(const std::string& db, bool as_json) {
  ObjectStore store(db, ObjectStore::Mode::kReadOnly);
  auto objects = store.Objects();
  std::sort(objects.begin(), objects.end(),
            [](const ObjectInfo& a, const ObjectInfo& b) { return NaturalKey(a.name) < NaturalKey(b.name); });
  const auto vocabulary = store.LoadVocabulary();
  if (as_json) {
    json out = json::array();
    for (const auto& o : objects)
      out.push_back(
          {{"id", o.id}, {"name", o.name}, {"views", o.views}, {"features", o.features}, {"created", o.created}});
    std::printf("%s\n", json{{"objects", out}, {"vocabulary", vocabulary ? vocabulary->size() : 0}}.dump(2).c_str());
    return;
  }
  std::printf("%-6s %-32s %6s %9s  %s\n", "id", "name", "views", "features", "created");
  for (const auto& o : objects)
    std::printf("%-6lld %-32s %6d %9d  %s\n", static_cast<long long>(o.id), o.name.c_str(), o.views, o.features,
                o.created.c_str());
  std::printf("%zu objects; vocabulary: %s\n", objects.size(),
              vocabulary ? (std::to_string(vocabulary->size()) + " words").c_str() : "none yet");
}

void RunShow(const std::string& db, const std::string& name, bool as_json, const std::string& thumbnails) {
  ObjectStore store(db, ObjectStore::Mode::kReadOnly);
  const ObjectInfo o = RequireObject(store, name);
  const auto views = store.Views(o.id, false);
  if (!thumbnails.empty()) fs::create_directories(thumbnails);
  json out = {{"id", o.id}, {"name", o.name}, {"created", o.created}, {"views", json::array()}};
  for (const auto& v : views) {
    json jv = {{"id", v.id},
               {"representation", v.representation},
               {"accumulated", v.accumulated},
               {"step", v.step},
               {"features", v.appearance.features},
               {"source", v.source},
               {"hue", v.appearance.hue}};
    if (v.session >= 0)
      if (const auto s = store.Session(v.session))
        jv["session"] = {{"kind", SessionKindName(s->kind)},
                         {"source", s->source},
                         {"parameters", json::parse(s->parameters, nullptr, false)}};
    if (!thumbnails.empty() && !v.thumbnail.empty()) {
      const std::string file = (fs::path(thumbnails) / ("view_" + std::to_string(v.id) + ".png")).string();
      if (!cv::imwrite(file, v.thumbnail)) throw std::runtime_error(file + ": cannot be written");
      jv["thumbnail"] = file;
    }
    out["views"].push_back(std::move(jv));
  }
  if (as_json) {
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  std::printf("%s (id %lld): %d views, %d features, learned %s\n", o.name.c_str(), static_cast<long long>(o.id),
              o.views, o.features, o.created.c_str());
  for (const auto& v : out["views"])
    std::printf("  view %lld: %s%s, step %d, %d features%s%s\n", static_cast<long long>(v["id"].get<int64_t>()),
                v["representation"].get<std::string>().c_str(), v["accumulated"].get<bool>() ? " (accumulated)" : "",
                v["step"].get<int>(), v["features"].get<int>(), v["source"].get<std::string>().empty() ? "" : ", from ",
                v["source"].get<std::string>().c_str());
}

}  // namespace

void RegisterDbCommands(CLI::App& app, std::vector<Command>& commands) {
  CLI::App* db = app.add_subcommand("db", "the object database: learn from photographs, recognise, review, edit");
  db->require_subcommand(1);

  auto* learn = db->add_subcommand("learn-images", "learn objects from photographs, DIR/<label>/*.png");
  learn->footer(
      "\nEvery photograph becomes a view of its label's object (an existing label gets more views). The\n"
      "vocabulary is built when the database has none; the unknown thresholds are learned again. Nothing\n"
      "is written when a photograph cannot be read.");
  auto la = std::make_shared<LearnArgs>();
  learn->add_option("--db", la->db, "database file (created when missing)")->required();
  learn->add_option("--dir", la->dir, "folder of photographs")->required();
  learn->add_option(
      "--pattern", la->pattern,
      "instead of DIR/<label>/: the files of DIR whose name matches this regular expression, "
      "labelled by its first group, e.g. 'obj([0-9]+)__([0-9]*[02468])?0\\.png' (COIL-100 training views)");
  learn->add_option("--words", la->words, "vocabulary size when one is built")->check(CLI::Range(2, 100000));
  learn->add_flag("--rebuild-vocabulary", la->rebuild, "build the vocabulary again from all stored features");
  commands.push_back({learn, [la] { RunLearnImages(*la); }});

  auto* rec =
      db->add_subcommand("recognize", "recognise photographs, DIR/<label>/*.png; prints accuracy and confusion");
  rec->footer(
      "\nPrints the wrong answers, the confusion matrix and the accuracy; a photograph whose label the\n"
      "database does not hold is right when answered \"unknown\". --json: the accuracy, the confusion\n"
      "matrix, each photograph's answer with its distance and nearest objects, and the time per query.");
  auto ra = std::make_shared<RecognizeArgs>();
  rec->add_option("--db", ra->db, "database file")->required();
  rec->add_option("--dir", ra->dir, "folder of photographs")->required();
  rec->add_option("--pattern", ra->pattern, "as for learn-images");
  rec->add_option("--representation", ra->representation, "the stored views to compare with")
      ->check(CLI::IsMember({"image", "peripheral", "foveal_rbmf", "foveal_sff"}));
  rec->add_option("--k", ra->k, "nearest views that vote")->check(CLI::Range(1, 100));
  rec->add_option("--bof-weight", ra->bof_weight, "weight of the bag of features (hue: 1 - it)")
      ->check(CLI::Range(0.0, 1.0));
  rec->add_flag("--no-unknown", ra->no_unknown, "never answer unknown");
  rec->add_flag("--json", ra->as_json, "print JSON: accuracy, confusion matrix, every answer");
  commands.push_back({rec, [ra] { RunRecognize(*ra); }});

  auto path = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  auto* list = db->add_subcommand("list", "list the learned objects");
  list->add_option("--db", *path, "database file")->required();
  list->add_flag("--json", *as_json, "print JSON");
  commands.push_back({list, [path, as_json] { RunList(*path, *as_json); }});

  auto name = std::make_shared<std::string>();
  auto other = std::make_shared<std::string>();
  auto thumbs = std::make_shared<std::string>();
  auto* show = db->add_subcommand("show", "one object's views, features and histograms");
  show->add_option("--db", *path, "database file")->required();
  show->add_option("object", *name, "name (or id)")->required();
  show->add_option("--thumbnails", *thumbs, "write the views' thumbnails into this folder");
  show->add_flag("--json", *as_json, "print JSON");
  commands.push_back({show, [=] { RunShow(*path, *name, *as_json, *thumbs); }});

  auto* rename = db->add_subcommand("rename", "rename an object");
  rename->add_option("--db", *path, "database file")->required();
  rename->add_option("object", *name, "name (or id)")->required();
  rename->add_option("new-name", *other, "its new name")->required();
  commands.push_back({rename, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kReadWrite);
                        store.Rename(RequireObject(store, *name).id, *other);
                        std::printf("renamed %s to %s\n", name->c_str(), other->c_str());
                      }});

  auto* merge = db->add_subcommand("merge", "move all views of one object into another and delete the first");
  merge->add_option("--db", *path, "database file")->required();
  merge->add_option("from", *name, "the object to merge (name or id)")->required();
  merge->add_option("into", *other, "the object that receives its views")->required();
  commands.push_back({merge, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kReadWrite);
                        const auto from = RequireObject(store, *name), into = RequireObject(store, *other);
                        store.Merge(from.id, into.id);
                        store.LearnUnknownThresholds();
                        std::printf("merged %s (%d views) into %s\n", from.name.c_str(), from.views, into.name.c_str());
                      }});

  auto* del = db->add_subcommand("delete", "delete an object with its views");
  del->add_option("--db", *path, "database file")->required();
  del->add_option("object", *name, "name (or id)")->required();
  commands.push_back({del, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kReadWrite);
                        const auto o = RequireObject(store, *name);
                        store.Delete(o.id);
                        store.LearnUnknownThresholds();
                        std::printf("deleted %s (%d views)\n", o.name.c_str(), o.views);
                      }});

  auto names = std::make_shared<std::vector<std::string>>();
  auto file = std::make_shared<std::string>();
  auto* exp = db->add_subcommand("export", "write objects (all, or those named) to a portable JSON file");
  exp->add_option("--db", *path, "database file")->required();
  exp->add_option("--out", *file, "file to write")->required();
  exp->add_option("objects", *names, "names (or ids); all when none");
  commands.push_back({exp, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kReadOnly);
                        std::vector<int64_t> ids;
                        for (const auto& n : *names) ids.push_back(RequireObject(store, n).id);
                        store.Export(ids, *file);
                        std::printf("exported %zu objects to %s\n", ids.empty() ? store.Objects().size() : ids.size(),
                                    file->c_str());
                      }});

  exp->footer(
      "\nThe objects with their views, features, hue histograms, thumbnails and sessions, as one JSON file\n"
      "that `saccade db import` reads.");
  auto* imp = db->add_subcommand("import", "add the objects of an exported file (all or none)");
  imp->footer(
      "\nOn any problem (a malformed file, a name already taken) nothing is added. The bags of features are\n"
      "computed again under the receiving database's vocabulary.");
  imp->add_option("--db", *path, "database file (created when missing)")->required();
  imp->add_option("--in", *file, "exported file")->required()->check(CLI::ExistingFile);
  commands.push_back({imp, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kCreate);
                        const auto ids = store.Import(*file);
                        store.LearnUnknownThresholds();
                        std::printf("imported %zu objects from %s\n", ids.size(), file->c_str());
                      }});

  auto recheck_json = std::make_shared<bool>(false);
  auto* recheck = db->add_subcommand(
      "recheck", "recognise every stored view of one move against the other sessions' views: confusion matrices");
  recheck->footer(
      "\nPer representation, each stored view of one move is recognised against the views of the other\n"
      "sessions (or photographs) only, with the learned unknown thresholds; prints how many were right and\n"
      "the confusion matrix (rows: the truth; columns: the objects, then \"unknown\"). A view whose object\n"
      "has no other session is counted as not checkable.");
  recheck->add_option("--db", *path, "database file")->required();
  recheck->add_flag("--json", *recheck_json, "print JSON");
  commands.push_back({recheck, [=] {
                        const ObjectStore store(*path, ObjectStore::Mode::kReadOnly);
                        json out = json::array();
                        for (const ConfusionMatrix& m : RecheckRecognition(store)) {
                          out.push_back({{"representation", m.representation},
                                         {"labels", m.labels},
                                         {"counts", m.counts},
                                         {"queries", m.queries},
                                         {"correct", m.correct},
                                         {"skipped", m.skipped},
                                         {"accuracy", m.Accuracy()}});
                          if (*recheck_json) continue;
                          std::printf("%s: %d of %d views recognised (%.1f %%), %d without another session\n",
                                      m.representation.c_str(), m.correct, m.queries, 100 * m.Accuracy(), m.skipped);
                          for (size_t t = 0; t < m.counts.size(); ++t) {
                            std::printf("  %-24s", m.labels[t].c_str());
                            for (int n : m.counts[t]) std::printf(" %4d", n);
                            std::printf("\n");
                          }
                        }
                        if (*recheck_json) std::printf("%s\n", out.dump(2).c_str());
                      }});

  auto words = std::make_shared<int>(500);
  auto* voc = db->add_subcommand("vocabulary", "build the vocabulary again from all stored features");
  voc->add_option("--db", *path, "database file")->required();
  voc->add_option("--words", *words, "vocabulary size")->check(CLI::Range(2, 100000));
  commands.push_back({voc, [=] {
                        ObjectStore store(*path, ObjectStore::Mode::kReadWrite);
                        const cv::Mat all = store.AllDescriptors();
                        VocabularyOptions vo;
                        vo.words = *words;
                        store.SetVocabulary(Vocabulary::Build(all, vo));
                        store.LearnUnknownThresholds();
                        std::printf("vocabulary of %d words from %d descriptors\n", vo.words, all.rows);
                      }});
}

}  // namespace saccade::app
