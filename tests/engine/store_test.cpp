// The object database: round trips, refusals of damaged or foreign files, transactions under
// SIGKILL, export and import.

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "engine/store/recheck.h"
#include "engine/store/store.h"
#include "tests/support/scratch_dir.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name) {
  const fs::path dir = test::ProcessScratchDir("saccade_store_test_");
  const fs::path p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + "-wal");
  fs::remove(p.string() + "-shm");
  return p.string();
}

std::string Bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

ViewRecord RandomView(std::mt19937& rng, int n, const std::string& representation = "foveal_rbmf") {
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_real_distribution<float> u(0, 1);
  ViewRecord v;
  v.representation = representation;
  v.step = 2;
  v.source = "test";
  v.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n * 128; ++i) v.descriptors.ptr<float>()[i] = static_cast<float>(byte(rng));
  // Each draw in turn, the last argument first: the order of a call's arguments is unspecified
  // (GCC and clang differ).
  auto draw = [&rng](auto& d, int n_values) {
    std::array<decltype(d(rng)), 3> values{};
    for (int k = n_values - 1; k >= 0; --k) values[static_cast<size_t>(k)] = d(rng);
    return values;
  };
  for (int i = 0; i < n; ++i) {
    const auto image = draw(u, 2);
    const auto position = draw(u, 3);
    const auto colour = draw(byte, 3);
    v.image.emplace_back(640 * image[0], 480 * image[1]);
    v.position.emplace_back(position[0], position[1], position[2]);
    v.colour.emplace_back(colour[0], colour[1], colour[2]);
  }
  v.appearance.hue.assign(32, 1.0f / 32);
  v.thumbnail = cv::Mat(20, 30, CV_8UC3, cv::Scalar(10, 200, 30));
  return v;
}

TEST(ObjectStore, KeepsObjectsViewsFeaturesAndSessionsAcrossReopening) {
  const std::string path = Scratch("roundtrip.db");
  std::mt19937 rng(1);
  const ViewRecord a = RandomView(rng, 40), b = RandomView(rng, 7, "peripheral");
  int64_t id, session;
  {
    ObjectStore store(path, ObjectStore::Mode::kCreate);
    session = store.AddSession({-1, SessionKind::kSimulated, "scene.json", R"({"pushes":3})", ""});
    ViewRecord a2 = a;
    a2.session = session;
    id = store.AddObject("mug", {a2, b});
  }
  ObjectStore store(path, ObjectStore::Mode::kReadOnly);
  const auto objects = store.Objects();
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].name, "mug");
  EXPECT_EQ(objects[0].views, 2);
  EXPECT_EQ(objects[0].features, 47);
  const auto views = store.Views(id, true);
  ASSERT_EQ(views.size(), 2u);
  const ViewRecord& v = views[0];
  EXPECT_EQ(v.representation, "foveal_rbmf");
  EXPECT_EQ(v.session, session);
  EXPECT_EQ(v.step, 2);
  EXPECT_EQ(cv::norm(v.descriptors, a.descriptors, cv::NORM_INF), 0);
  ASSERT_EQ(v.image.size(), a.image.size());
  for (size_t i = 0; i < v.image.size(); ++i) {
    EXPECT_FLOAT_EQ(v.image[i].x, a.image[i].x);
    EXPECT_FLOAT_EQ(v.position[i].z(), a.position[i].z());
    EXPECT_EQ(v.colour[i], a.colour[i]);
  }
  EXPECT_EQ(v.appearance.hue, a.appearance.hue);
  EXPECT_TRUE(v.appearance.bof.empty());  // no vocabulary yet
  ASSERT_FALSE(v.thumbnail.empty());
  EXPECT_EQ(v.thumbnail.at<cv::Vec3b>(5, 5), cv::Vec3b(10, 200, 30));
  EXPECT_EQ(store.Session(session)->source, "scene.json");
  EXPECT_THROW(store.AddObject("cup", {}), StoreError);  // read-only
}

TEST(SessionKind, EachHasOneNameThatReadsBackAndTheStoreKeepsIt) {
  const std::string path = Scratch("kinds.db");
  ObjectStore store(path, ObjectStore::Mode::kCreate);
  for (SessionKind k : {SessionKind::kImages, SessionKind::kSimulated, SessionKind::kReplay, SessionKind::kDevices}) {
    EXPECT_EQ(SessionKindFromName(SessionKindName(k)), k);
    const int64_t id = store.AddSession({-1, k, "source", "{}", ""});
    EXPECT_EQ(store.Session(id)->kind, k);
  }
  EXPECT_EQ(SessionKindFromName("real"), SessionKind::kDevices);  // as 0.1's CLI wrote a real head's
  EXPECT_FALSE(SessionKindFromName("robot"));
}

TEST(ObjectStore, ComputesBagsOfFeaturesUnderItsVocabularyAndRecomputesThemWhenItChanges) {
  const std::string path = Scratch("vocabulary.db");
  std::mt19937 rng(2);
  ObjectStore store(path, ObjectStore::Mode::kCreate);
  const int64_t id = store.AddObject("box", {RandomView(rng, 50)});
  EXPECT_TRUE(store.Views(id, false)[0].appearance.bof.empty());
  const cv::Mat all = store.AllDescriptors();
  ASSERT_EQ(all.rows, 50);
  VocabularyOptions o;
  o.words = 5;
  const Vocabulary v5 = Vocabulary::Build(all, o);
  store.SetVocabulary(v5);
  auto views = store.Views(id, true);
  EXPECT_EQ(views[0].appearance.bof, v5.Histogram(views[0].descriptors));
  const int64_t id2 = store.AddObject("can", {RandomView(rng, 30)});
  EXPECT_EQ(store.Views(id2, false)[0].appearance.bof.size(), 5u);
  o.words = 8;
  store.SetVocabulary(Vocabulary::Build(store.AllDescriptors(), o));
  EXPECT_EQ(store.Views(id, false)[0].appearance.bof.size(), 8u);
  EXPECT_EQ(store.Views(id2, false)[0].appearance.bof.size(), 8u);
  EXPECT_EQ(store.LoadVocabulary()->Fingerprint(), Vocabulary::Build(store.AllDescriptors(), o).Fingerprint());
  // The index recognises a stored view as its object.
  const auto index = store.Index("foveal_rbmf");
  EXPECT_EQ(index.size(), 2u);
  EXPECT_EQ(index.Recognise(store.Views(id2, false)[0].appearance, RecognitionOptions{}).object, id2);
}

TEST(ObjectStore, RenamesMergesAndDeletes) {
  const std::string path = Scratch("edit.db");
  std::mt19937 rng(3);
  ObjectStore store(path, ObjectStore::Mode::kCreate);
  const int64_t a = store.AddObject("a", {RandomView(rng, 5)});
  const int64_t b = store.AddObject("b", {RandomView(rng, 6), RandomView(rng, 7)});
  EXPECT_THROW(store.AddObject("a", {RandomView(rng, 5)}), StoreError);
  EXPECT_EQ(store.Objects().size(), 2u);  // the failed add left nothing behind
  EXPECT_THROW(store.Rename(a, "b"), StoreError);
  store.Rename(a, "apple");
  EXPECT_TRUE(store.FindObject("apple"));
  EXPECT_FALSE(store.FindObject("a"));
  EXPECT_EQ(store.FindObject(std::to_string(b))->name, "b");
  store.Merge(b, a);
  auto objects = store.Objects();
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].views, 3);
  EXPECT_EQ(objects[0].features, 18);
  store.Delete(a);
  EXPECT_TRUE(store.Objects().empty());
  EXPECT_EQ(store.AllDescriptors().rows, 0);  // features went with their views
  EXPECT_THROW(store.Delete(a), StoreError);
}

// Each refused file is named with its problem and left byte for byte as it was.
void ExpectRefused(const std::string& path, const std::string& problem) {
  const std::string before = Bytes(path);
  for (auto mode : {ObjectStore::Mode::kReadWrite, ObjectStore::Mode::kCreate, ObjectStore::Mode::kReadOnly}) {
    try {
      ObjectStore store(path, mode);
      ADD_FAILURE() << path << " was opened";
    } catch (const StoreError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find(problem), std::string::npos) << m;
    }
  }
  EXPECT_EQ(Bytes(path), before);
  EXPECT_FALSE(fs::exists(path + "-wal"));
}

std::string MakeDatabase(const std::string& name, int objects) {
  const std::string path = Scratch(name);
  std::mt19937 rng(4);
  {
    ObjectStore store(path, ObjectStore::Mode::kCreate);
    for (int i = 0; i < objects; ++i) store.AddObject("o" + std::to_string(i), {RandomView(rng, 60)});
  }
  // Checkpointed on close: the file alone holds everything.
  EXPECT_FALSE(fs::exists(path + "-wal"));
  return path;
}

TEST(ObjectStore, RefusesGarbageEmptyTruncatedForeignAndNewerFiles) {
  const std::string garbage = Scratch("garbage.db");
  std::ofstream(garbage) << "this is not a database, just some text\n";
  ExpectRefused(garbage, "not an SQLite database");

  const std::string empty = Scratch("empty.db");
  std::ofstream(empty).flush();
  ExpectRefused(empty, "empty");

  const std::string truncated = MakeDatabase("truncated.db", 20);
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  ExpectRefused(truncated, "truncated");

  // A page in the middle overwritten with noise.
  const std::string damaged = MakeDatabase("damaged.db", 20);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(damaged) / 2));
    std::mt19937 rng(5);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(rng()));
  }
  ExpectRefused(damaged, "damaged");

  const std::string foreign = Scratch("foreign.db");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES(1);", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  ExpectRefused(foreign, "another program");

  const std::string newer = MakeDatabase("newer.db", 1);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(newer.c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "PRAGMA journal_mode = DELETE; PRAGMA user_version = 2;", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  ExpectRefused(newer, "newer Saccade");

  EXPECT_THROW(ObjectStore(Scratch("missing.db"), ObjectStore::Mode::kReadWrite), StoreError);
}

TEST(ObjectStore, ExportsAndImportsObjectsAsAPortableFile) {
  std::mt19937 rng(6);
  const std::string src_path = Scratch("export_src.db"), dst_path = Scratch("export_dst.db");
  const std::string file = Scratch("objects.json");
  ObjectStore src(src_path, ObjectStore::Mode::kCreate);
  const int64_t s = src.AddSession({-1, SessionKind::kImages, "/photos", "{}", ""});
  ViewRecord v1 = RandomView(rng, 12);
  v1.session = s;
  ViewRecord v2 = RandomView(rng, 3, "image");
  v2.position.clear();
  const int64_t a = src.AddObject("kettle", {v1, v2});
  src.AddObject("spoon", {RandomView(rng, 4)});
  src.Export({a}, file);

  ObjectStore dst(dst_path, ObjectStore::Mode::kCreate);
  VocabularyOptions o;
  o.words = 4;
  dst.SetVocabulary(Vocabulary::Build(src.AllDescriptors(), o));
  const auto ids = dst.Import(file);
  ASSERT_EQ(ids.size(), 1u);
  const auto in = dst.Views(ids[0], true), out = src.Views(a, true);
  ASSERT_EQ(in.size(), out.size());
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(in[i].representation, out[i].representation);
    EXPECT_EQ(cv::norm(in[i].descriptors, out[i].descriptors, cv::NORM_INF), 0);
    EXPECT_EQ(in[i].position.size(), out[i].position.size());
    EXPECT_EQ(in[i].appearance.hue, out[i].appearance.hue);
    EXPECT_EQ(in[i].appearance.bof.size(), 4u);  // recomputed under the destination's vocabulary
    EXPECT_EQ(in[i].thumbnail.size(), out[i].thumbnail.size());
  }
  EXPECT_EQ(dst.Session(in[0].session)->source, "/photos");
  EXPECT_LT(in[1].session, 0);
  // Importing again: the name is taken; nothing is imported.
  EXPECT_THROW(dst.Import(file), StoreError);
  EXPECT_EQ(dst.Objects().size(), 1u);
  // A damaged file names itself and imports nothing.
  std::string text = Bytes(file);
  const std::string broken = Scratch("broken.json");
  std::ofstream(broken) << text.substr(0, text.size() / 2);
  try {
    dst.Import(broken);
    ADD_FAILURE() << "a truncated file was imported";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(broken), std::string::npos);
  }
  text.replace(text.find("\"foveal_rbmf\""), 13, "\"tentacle\"");
  std::ofstream(broken, std::ios::trunc) << text;
  EXPECT_THROW(dst.Import(broken), StoreError);
  EXPECT_EQ(dst.Objects().size(), 1u);
}

// A child writes objects (each in its own transaction) and reports each commit through a pipe;
// it is killed with SIGKILL in the middle. Every object it reported is there, whole.
TEST(ObjectStore, SigkillWhileWritingLosesNothingCommitted) {
  const std::string path = Scratch("killed.db");
  { ObjectStore create(path, ObjectStore::Mode::kCreate); }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    try {
      ObjectStore store(path, ObjectStore::Mode::kReadWrite);
      std::mt19937 rng(7);
      for (int i = 0;; ++i) {
        std::vector<ViewRecord> views;
        for (int k = 0; k < 3; ++k) views.push_back(RandomView(rng, 100));
        store.AddObject("object " + std::to_string(i), views);
        if (write(fds[1], &i, sizeof i) != sizeof i) _exit(3);
      }
    } catch (...) {
      _exit(2);
    }
  }
  close(fds[1]);
  int last = -1, got = 0;
  while (got < 25 && read(fds[0], &last, sizeof last) == sizeof last) ++got;
  // Kill it a little after a commit, while it writes the next object.
  usleep(3000);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  while (read(fds[0], &last, sizeof last) == sizeof last) ++got;
  close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer ended by itself, status " << status;
  ASSERT_EQ(got, last + 1);

  ObjectStore store(path, ObjectStore::Mode::kReadWrite);  // opens, quick_check passes
  const auto objects = store.Objects();
  EXPECT_GE(static_cast<int>(objects.size()), got);  // committed ones (and perhaps one not yet reported)
  EXPECT_LE(static_cast<int>(objects.size()), got + 1);
  for (int i = 0; i < got; ++i) {
    const auto o = store.FindObject("object " + std::to_string(i));
    ASSERT_TRUE(o) << "committed object " << i << " lost";
    EXPECT_EQ(o->views, 3);
    EXPECT_EQ(o->features, 300);
  }
  for (const auto& o : objects) EXPECT_EQ(o.features, 300) << o.name << " is incomplete";
  store.AddObject("after the crash", {});
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

/// A view whose hue histogram is concentrated in bin `bin` (with a little of every other bin).
ViewRecord HueView(std::mt19937& rng, int bin, bool accumulated) {
  ViewRecord v = RandomView(rng, 5);
  v.accumulated = accumulated;
  std::uniform_real_distribution<float> u(0, 0.02f);
  float sum = 0;
  for (size_t i = 0; i < v.appearance.hue.size(); ++i) sum += v.appearance.hue[i] = u(rng) + (i == size_t(bin));
  for (float& h : v.appearance.hue) h /= sum;
  return v;
}

TEST(RecheckRecognition, LeavesEachSessionOutAndCountsTheAnswers) {
  const std::string path = Scratch("recheck.db");
  std::mt19937 rng(3);
  ObjectStore store(path, ObjectStore::Mode::kCreate);
  // Three objects of distinct colours, each from two sessions of two moves (and the accumulation).
  const char* names[] = {"red", "green", "blue"};
  for (int o = 0; o < 3; ++o) {
    int64_t id = -1;
    for (int session = 0; session < 2; ++session) {
      const int64_t sid = store.AddSession({-1, SessionKind::kSimulated, names[o], "{}", ""});
      std::vector<ViewRecord> views;
      for (int move = 0; move < 3; ++move) {
        views.push_back(HueView(rng, 8 * o, move == 2));
        views.back().session = sid;
      }
      if (id < 0)
        id = store.AddObject(names[o], std::move(views));
      else
        store.AddViews(id, std::move(views));
    }
  }
  // One more of the red's colour from one session only: it cannot be checked, and it is what the
  // red's views may be taken for.
  const int64_t sid = store.AddSession({-1, SessionKind::kSimulated, "lookalike", "{}", ""});
  std::vector<ViewRecord> views{HueView(rng, 0, false), HueView(rng, 0, false)};
  for (auto& v : views) v.session = sid;
  store.AddObject("lookalike", std::move(views));

  std::vector<double> progress;
  const auto matrices = RecheckRecognition(store, {}, [&](double done) { progress.push_back(done); });
  // One step per recording (7 sessions), rising to 1.
  ASSERT_EQ(progress.size(), 7u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
  ASSERT_EQ(matrices.size(), 1u);
  const ConfusionMatrix& m = matrices[0];
  EXPECT_EQ(m.representation, "foveal_rbmf");
  // The objects as the store lists them (by name), then "unknown".
  ASSERT_EQ(m.labels, (std::vector<std::string>{"blue", "green", "lookalike", "red", "unknown"}));
  const size_t blue = 0, green = 1, lookalike = 2, red = 3;
  // Per object 2 sessions x 2 moves; the accumulated views are not queried; the lookalike's two
  // views have no other recording.
  EXPECT_EQ(m.queries, 12);
  EXPECT_EQ(m.skipped, 2);
  // Green and blue are told apart from everything; red is red or the lookalike (same colour).
  EXPECT_EQ(m.counts[green][green], 4);
  EXPECT_EQ(m.counts[blue][blue], 4);
  EXPECT_EQ(m.counts[red][red] + m.counts[red][lookalike], 4);
  EXPECT_EQ(m.correct, 8 + m.counts[red][red]);
  EXPECT_NEAR(m.Accuracy(), m.correct / 12.0, 1e-12);
  int total = 0;
  for (const auto& r : m.counts)
    for (int n : r) total += n;
  EXPECT_EQ(total, m.queries);
}

}  // namespace
}  // namespace saccade
