// Objects taught in one simulated arrangement, stored in the object database, and recognised by
// the session in another arrangement (the paper's section VI on the simulator). Needs an X
// display and the YCB data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learned_views.h"
#include "engine/session/learning.h"
#include "engine/store/store.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {

namespace fs = std::filesystem;

// The foveal answers of snapshots, counted.
struct FovealAnswers {
  int answered = 0, right = 0, unconfirmed = 0;
  void Add(const LearningSnapshot& s, const std::string& truth, const Recogniser& recogniser) {
    for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff}) {
      const auto& a = s.recognition[static_cast<size_t>(r)];
      answered += a.has_value();
      right += a && recogniser.Name(a->object) == truth;
      unconfirmed += s.Unconfirmed(r);
    }
  }
};

// The simulated teacher for the first `moves` pushes; then a teacher who moves nothing.
struct StillAfter : Teacher {
  StillAfter(Teacher& first, int moves) : first_(first), moves_(moves) {}
  TeacherReply Move(const TeacherRequest& request) override {
    if (request.push <= moves_) return first_.Move(request);
    return {true, "", "moved nothing"};
  }
  Teacher& first_;
  int moves_;
};

struct Taught {
  std::string name;
  std::shared_ptr<const LearningSnapshot> last;
};

// What a test changes of the session's options, and after how many pushes the teacher stops
// moving anything (0: never).
struct SessionChanges {
  bool recognise_unconfirmed = true;
  int recognition_min_confirmed = LearningOptions{}.recognition_min_confirmed;
  bool segment_every_view = LearningOptions{}.segment_every_view;
  int still_after = 0;
};

// Teaches every object of `scene`, in turn: the hypothesis whose majority it is when it has one
// (the largest), else the one the session finds when the teacher moves it (FindByMotion);
// `on_step` sees every snapshot after that.
template <typename OnStep>
std::vector<Taught> TeachAll(const test::YcbScenes& setup, LoadedScene& scene, uint64_t seed, int pushes,
                             std::shared_ptr<const Recogniser> recogniser, OnStep on_step,
                             Teacher* teacher_instead = nullptr, const SessionChanges& changes = {}) {
  SceneRenderer renderer(scene, setup.head);
  std::vector<Taught> out;
  for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
    SimHead actuator(setup.head.model, setup.base.joints);
    SimCameras cameras(renderer, actuator);
    LearningOptions options;
    options.pushes = pushes;
    options.recogniser = recogniser;
    options.recognise_unconfirmed = changes.recognise_unconfirmed;
    options.recognition_min_confirmed = changes.recognition_min_confirmed;
    options.segment_every_view = changes.segment_every_view;
    const std::string name = scene.scene.objects[i].name;
    SimTeacher sim_teacher(scene, renderer, setup.head, actuator, name, seed * 100 + i);
    StillAfter still(sim_teacher, changes.still_after);
    Teacher& teacher = changes.still_after > 0 ? static_cast<Teacher&>(still) : sim_teacher;
    LearningSession session(setup.head, actuator, cameras, teacher_instead ? *teacher_instead : teacher, options);
    auto s = session.Step();
    if (s->step != LearningStep::kHypotheses) continue;
    const cv::Mat ids = cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids;
    int chosen = -1;
    for (const Hypothesis& h : s->hypotheses) {  // largest first
      const uint16_t majority =
          test::MajorityId(ids, h.points, [&](int k) { return s->peripheral.left_px[static_cast<size_t>(k)]; });
      if (majority == ObjectId(i) && chosen < 0) chosen = h.id;
    }
    if (chosen < 0 && teacher_instead) continue;  // (FindByMotion needs a teacher who moves it)
    if (chosen >= 0 ? !session.Choose(chosen) : !session.FindByMotion()) continue;
    while (s->step != LearningStep::kDone && s->step != LearningStep::kFailed) {
      s = session.Step();
      on_step(name, *s);
    }
    if (s->step == LearningStep::kDone) out.push_back({name, s});
  }
  return out;
}

TEST(RecognitionOnSimulatedYcbScenes, ObjectsLearnedInOneArrangementAreRecognisedInAnother) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const std::vector<std::string> refs = test::YcbMeshReferences(ycb);
  // Five textured objects: the boxes and cans after the first (the coffee can is hard to separate).
  const MeshLibrary set({refs[1], refs[2], refs[3], refs[4], refs[5]});
  RandomSceneOptions placement;
  placement.objects = 5;
  const std::string path = (test::ProcessScratchDir("saccade_recognition_sim_") / "objects.db").string();
  fs::remove(path);

  // Learning: 3 moves each, stored as the session gives them.
  LoadedScene first = RandomScene(setup.base, set, 610, placement);
  ObjectStore store(path, ObjectStore::Mode::kCreate);
  int stored = 0;
  for (const Taught& t : TeachAll(setup, first, 610, 3, nullptr, [](const std::string&, const LearningSnapshot&) {})) {
    if (t.last->validated_moves == 0) continue;
    const int64_t session = store.AddSession({-1, SessionKind::kSimulated, "random scene 610", "{}", ""});
    const auto views = SessionViewRecords(*t.last->object, session);
    // Per representation: one view per learned view, and an accumulation of each kind of view
    // (confirmed features, segments) it has.
    for (int r = 0; r < kNumRepresentations; ++r) {
      const auto rep = static_cast<Representation>(r);
      const auto& v = t.last->object->views[static_cast<size_t>(r)];
      int in_records = 0, accumulated = 0;
      for (const auto& rec : views)
        if (rec.representation == RepresentationName(rep)) (rec.accumulated ? accumulated : in_records) += 1;
      EXPECT_EQ(in_records, static_cast<int>(v.size()));
      const bool features = std::any_of(v.begin(), v.end(), [](const LearnedView& x) { return !x.segment; });
      const bool segments = std::any_of(v.begin(), v.end(), [](const LearnedView& x) { return x.segment; });
      EXPECT_EQ(accumulated, int{features} + int{segments});
      for (const LearnedView& acc : AccumulatedViews(*t.last->object, rep)) {
        if (acc.segment) continue;
        EXPECT_EQ(acc.descriptors.rows, t.last->accumulated[static_cast<size_t>(r)]);
      }
    }
    store.AddObject(t.name, views);
    ++stored;
    std::printf("[ learned ] %s: %d of 3 moves validated; %d / %d / %d features\n", t.name.c_str(),
                t.last->validated_moves, t.last->accumulated[0], t.last->accumulated[1], t.last->accumulated[2]);
  }
  ASSERT_GE(stored, 3) << "too few objects were learned to test recognition";
  VocabularyOptions vo;
  vo.words = 200;
  store.SetVocabulary(Vocabulary::Build(store.AllDescriptors(), vo));
  store.LearnUnknownThresholds();
  const auto recogniser = std::make_shared<const Recogniser>(store.LoadRecogniser());
  std::set<std::string> known;
  for (const auto& o : store.Objects()) known.insert(o.name);

  // Recognition in another arrangement of the same objects, after the saccade and after 1 move.
  LoadedScene second = RandomScene(setup.base, set, 611, placement);
  const LoadedScene second_before = second;  // the teacher's moves change `second`
  std::array<int, kNumRepresentations> initial_ok{}, moved_ok{};
  int initial_n = 0, moved_n = 0, few_confirmed = 0, by_moved_part = 0;
  const int min_confirmed = LearningOptions{}.recognition_min_confirmed;
  TeachAll(setup, second, 611, 1, recogniser, [&](const std::string& truth, const LearningSnapshot& s) {
    if (!known.count(truth)) return;
    const bool initial = s.step == LearningStep::kReady && s.moves == 0;
    const bool moved = s.step == LearningStep::kDone && s.validated_moves == 1;
    if (!initial && !moved) return;
    (initial ? initial_n : moved_n) += 1;
    std::string line;
    for (int r = 0; r < kNumRepresentations; ++r) {
      const auto& a = s.recognition[static_cast<size_t>(r)];
      ASSERT_TRUE(a) << "no answer for " << RepresentationName(static_cast<Representation>(r));
      const bool ok = recogniser->Name(a->object) == truth;
      (initial ? initial_ok : moved_ok)[static_cast<size_t>(r)] += ok;
      line += std::string(" ") + RepresentationName(static_cast<Representation>(r)) + "=" +
              recogniser->Name(a->object) + (ok ? "" : "(wrong)");
    }
    std::printf("[ %s ] %s:%s\n", initial ? "initial" : "moved 1", truth.c_str(), line.c_str());
    // After the move: what it confirmed is recognised, the object's accumulated features when there
    // are enough of them, or the part of its segment that the move moved when that answer is nearer
    // (segment_every_view); a handful of features is not, and the part that moved or, without one,
    // what the head looks at (an unconfirmed view) is.
    for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff}) {
      if (!moved) break;
      const int confirmed = s.accumulated[static_cast<size_t>(r)];
      const RecognisedFrom from = s.recognised_from[static_cast<size_t>(r)];
      if (confirmed < min_confirmed) ++few_confirmed;
      by_moved_part += from == RecognisedFrom::kMovedSegments;
      EXPECT_EQ(s.Unconfirmed(r), confirmed < min_confirmed && from != RecognisedFrom::kMovedSegments)
          << truth << ", " << RepresentationName(r) << ": " << confirmed << " accumulated features";
      if (confirmed >= min_confirmed)
        EXPECT_TRUE(from == RecognisedFrom::kAccumulated || from == RecognisedFrom::kMovedSegments)
            << truth << ", " << RepresentationName(r) << ": " << RecognisedFromName(from);
      else
        EXPECT_NE(from, RecognisedFrom::kAccumulated) << truth << ", " << RepresentationName(r);
    }
  });
  std::printf(
      "[ measured ] foveal representations after 1 move with fewer than %d accumulated features: %d; answered by the "
      "part of the segment that the move moved: %d\n",
      min_confirmed, few_confirmed, by_moved_part);
  std::printf("[ measured ] initial hypothesis, correct of %d: peripheral %d, foveal RBMF %d, foveal SFF %d\n",
              initial_n, initial_ok[0], initial_ok[1], initial_ok[2]);
  std::printf("[ measured ] after 1 move, correct of %d: peripheral %d, foveal RBMF %d, foveal SFF %d\n", moved_n,
              moved_ok[0], moved_ok[1], moved_ok[2]);
  ASSERT_GE(moved_n, 3);
  // The part of the segment that the first move moved answers at that move already, beside the
  // features it confirmed.
  EXPECT_GT(by_moved_part, 0);
  // After a move the object's own features describe it: the foveal representations recognise it.
  EXPECT_GE(moved_ok[1], moved_n - 1);
  EXPECT_GE(moved_ok[2], moved_n - 1);

  // A move that confirmed fewer features than `recognition_min_confirmed` is recognised by what
  // the head looks at, where the object went: with that minimum out of reach, and no part of a
  // segment learned beside the features (segment_every_view), every foveal answer after the move
  // is of the points there (on the arrangement as it was before these moves).
  {
    LoadedScene again = second_before;
    int n = 0;
    FovealAnswers answers;
    TeachAll(setup, again, 611, 1, recogniser,
             [&](const std::string& truth, const LearningSnapshot& s) {
               if (!known.count(truth) || s.step != LearningStep::kDone || s.validated_moves != 1) return;
               ++n;
               answers.Add(s, truth, *recogniser);
             },
             nullptr, {.recognition_min_confirmed = 1 << 20, .segment_every_view = false});
    std::printf(
        "[ measured ] after 1 move, the points where the head looks recognised instead: %d objects, %d of %d right\n",
        n, answers.right, 2 * n);
    ASSERT_GE(n, 3);
    EXPECT_EQ(answers.unconfirmed, 2 * n);
    EXPECT_EQ(answers.answered, 2 * n);
  }

  // A move not followed after one that was (the teacher moves the object once, then nothing): what
  // the first move confirmed still describes the object: its features, which answer as they did,
  // or the part of its segment that moved, when its answer is nearer (segment_every_view), which
  // may only make a wrong answer right.
  {
    LoadedScene again = second_before;
    std::map<std::string, std::array<std::string, kNumRepresentations>> after_first;
    int objects = 0, kept = 0, by_segments = 0;
    TeachAll(setup, again, 611, 2, recogniser,
             [&](const std::string& truth, const LearningSnapshot& s) {
               if (!known.count(truth)) return;
               if (s.step == LearningStep::kReady && s.moves == 1 && s.validated_moves == 1)
                 for (int r = 0; r < kNumRepresentations; ++r)
                   if (const auto& a = s.recognition[static_cast<size_t>(r)])
                     after_first[truth][r] = recogniser->Name(a->object);
               if (s.step != LearningStep::kDone || !after_first.count(truth)) return;
               ++objects;
               EXPECT_EQ(s.validated_moves, 1) << truth << ": the second move moved nothing";
               for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff}) {
                 const auto i = static_cast<size_t>(r);
                 if (s.accumulated[i] < min_confirmed) continue;
                 const RecognisedFrom from = s.recognised_from[i];
                 EXPECT_TRUE(from == RecognisedFrom::kAccumulated || from == RecognisedFrom::kMovedSegments)
                     << truth << ", " << RepresentationName(r) << ": " << RecognisedFromName(from);
                 EXPECT_FALSE(s.Unconfirmed(r)) << truth << ", " << RepresentationName(r);
                 ASSERT_TRUE(s.recognition[i]) << truth << ", " << RepresentationName(r);
                 const std::string answer = recogniser->Name(s.recognition[i]->object);
                 kept += answer == after_first[truth][i];
                 by_segments += from == RecognisedFrom::kMovedSegments;
                 if (from == RecognisedFrom::kAccumulated)
                   EXPECT_EQ(answer, after_first[truth][i]) << truth << ", " << RepresentationName(r);
                 else
                   EXPECT_TRUE(answer == after_first[truth][i] || answer == truth)
                       << truth << ", " << RepresentationName(r) << ": " << answer << " after "
                       << after_first[truth][i];
               }
             },
             nullptr, {.still_after = 1});
    std::printf(
        "[ measured ] a move not followed after a validated one: %d objects, %d foveal answers kept, %d by the moved "
        "segments\n",
        objects, kept, by_segments);
    ASSERT_GE(objects, 3);
    EXPECT_GT(by_segments, 0) << "no moved segments were nearer than the features (segment_every_view)";
  }

  // A move the session cannot follow (here the teacher moves nothing): nothing is confirmed, and
  // the foveal views answer with what the head looks at, as for the initial hypothesis; with
  // recognise_unconfirmed off they give no answer.
  struct StillTeacher : Teacher {
    TeacherReply Move(const TeacherRequest&) override { return {true, "", "moved nothing"}; }
  } still;
  for (const bool fallback : {true, false}) {
    int unfollowed = 0;
    FovealAnswers answers;
    TeachAll(setup, second, 611, 1, recogniser,
             [&](const std::string& truth, const LearningSnapshot& s) {
               if (!known.count(truth) || s.step != LearningStep::kDone) return;
               EXPECT_EQ(s.validated_moves, 0);
               ++unfollowed;
               answers.Add(s, truth, *recogniser);
             },
             &still, {.recognise_unconfirmed = fallback});
    const int answered = answers.answered, right = answers.right;
    std::printf("[ measured ] a move not followed (fallback %s): %d objects, %d foveal answers, %d right\n",
                fallback ? "on" : "off", unfollowed, answered, right);
    ASSERT_GE(unfollowed, 2);
    if (fallback) {
      EXPECT_EQ(answered, 2 * unfollowed);
      EXPECT_GE(right, 2 * (unfollowed - 1)) << "the object did not move: the head still looks at it";
    } else {
      EXPECT_EQ(answered, 0);
    }
  }
  fs::remove(path);
}

}  // namespace
}  // namespace saccade::sim
