// The teaching session's state machine over stand-in devices: its options are checked, a device
// that fails stops it with the device's message and keeps what it had, and its snapshots can be
// read from another thread while it works. (The whole procedure on rendered scenes is in
// tests/devices/learning_sim_test.cpp.)
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <typeinfo>

#include "engine/session/learning.h"
#include "tests/engine/stand_in_devices.h"

namespace saccade {
namespace {

using stand_in::NoiseCameras;
using stand_in::StillHead;

struct NoTeacher : Teacher {
  TeacherReply Move(const TeacherRequest&) override { return {false, "nobody is there", ""}; }
};

struct Rig {
  Head head = LoadHead(DefaultHeadDirectory());
  Rig() { head.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38); }
};

TEST(LearningSession, OptionsAreChecked) {
  Rig rig;
  StillHead head(rig.head.model);
  NoiseCameras cameras(head);
  NoTeacher teacher;
  LearningOptions no_moves;
  no_moves.pushes = 0;
  EXPECT_THROW(LearningSession(rig.head, head, cameras, teacher, no_moves), std::invalid_argument);
  LearningOptions no_filter;
  no_filter.foveal_rbmf = no_filter.foveal_sff = false;
  EXPECT_THROW(LearningSession(rig.head, head, cameras, teacher, no_filter), std::invalid_argument);
  LearningOptions bad_validation;
  bad_validation.validation.max_motion = 0.001;
  EXPECT_THROW(LearningSession(rig.head, head, cameras, teacher, bad_validation), std::invalid_argument);
  LearningOptions no_height;
  no_height.recognition_fixation_height = 0;
  EXPECT_THROW(LearningSession(rig.head, head, cameras, teacher, no_height), std::invalid_argument);
  LearningOptions negative_confirmed;
  negative_confirmed.recognition_min_confirmed = -1;
  EXPECT_THROW(LearningSession(rig.head, head, cameras, teacher, negative_confirmed), std::invalid_argument);
}

TEST(LearningSession, ACameraThatFailsPausesTheSessionUntilItIsBack) {
  Rig rig;
  StillHead head(rig.head.model);
  NoiseCameras cameras(head);
  cameras.unplugged = true;
  NoTeacher teacher;
  LearningSession session(rig.head, head, cameras, teacher);
  EXPECT_EQ(session.Snapshot()->step, LearningStep::kStart);
  const auto s = session.Step();
  EXPECT_EQ(s->step, LearningStep::kPaused);
  EXPECT_EQ(s->paused_in, LearningStep::kStart);
  EXPECT_NE(s->error.find("/dev/video2 disappeared"), std::string::npos) << s->error;
  EXPECT_NE(s->message.find("paused"), std::string::npos) << s->message;
  EXPECT_FALSE(session.Choose(0));
  // Run() stops at a pause instead of trying for ever; trying again while the camera is gone
  // pauses again.
  EXPECT_EQ(session.Run()->step, LearningStep::kPaused);
  // Back: the interrupted step (the first grab) runs, and the session goes on (to what the noise
  // images give: no hypothesis, which is not a device fault and stops it).
  cameras.unplugged = false;
  const auto t = session.Step();
  EXPECT_EQ(t->step, LearningStep::kFailed);
  EXPECT_NE(t->error.find("no object hypotheses"), std::string::npos) << t->error;
  // A failed session stays failed and keeps its last snapshot.
  EXPECT_EQ(session.Step(), t);
}

TEST(LearningSession, AViewWithoutObjectsHasNoHypothesisToLearn) {
  Rig rig;
  StillHead head(rig.head.model);
  NoiseCameras cameras(head);
  NoTeacher teacher;
  LearningSession session(rig.head, head, cameras, teacher);
  // Snapshots are read while the step computes (as a front end's UI thread does).
  std::atomic<bool> done{false};
  int reads = 0;
  std::thread reader([&] {
    while (!done) {
      const auto s = session.Snapshot();
      ASSERT_NE(s, nullptr);
      reads += !s->message.empty();
    }
  });
  const auto s = session.Run();
  done = true;
  reader.join();
  EXPECT_GT(reads, 0);
  EXPECT_EQ(s->step, LearningStep::kFailed);
  EXPECT_NE(s->error.find("no object hypotheses"), std::string::npos) << s->error;
  EXPECT_EQ(s->moves, 0);
  EXPECT_FALSE(s->timings.empty());
  ASSERT_NE(s->object, nullptr);
  EXPECT_EQ(s->object->Get(Representation::kFovealRbmf).size(), 0u);
}

TEST(PointsAtFixation, AreThoseOfWhatStandsOnTheTableAtTheFixationPoint) {
  // A table 0.7 m up, tilted a little (normal up), the head looking at a point on it.
  PlaneModel table;
  table.normal = Eigen::Vector3d(0.05, -0.03, 1).normalized();
  const Eigen::Vector3d foot = Eigen::Vector3d(1.0, 0.2, 0.7);
  table.offset = table.normal.dot(foot);
  const Eigen::Vector3d up = table.normal;
  const Eigen::Vector3d side = up.cross(Eigen::Vector3d::UnitX()).normalized();
  FeatureCloud cloud;
  auto add = [&](double along_up, double along_side) {
    cloud.world.push_back(foot + along_up * up + along_side * side);
  };
  add(0.25, 0.03);   // 0: a bottle's shoulder, 25 cm above its foot: in
  add(0.02, 0.075);  // 1: a bowl's rim 7.5 cm from its centre, 2 cm up: in
  add(0.10, 0.0);    // 2: the middle of the object: in
  add(0.003, 0.02);  // 3: on the table (within its threshold): out
  add(-0.05, 0.0);   // 4: below the table: out
  add(0.10, 0.12);   // 5: a neighbour 12 cm to the side: out
  add(0.50, 0.0);    // 6: 50 cm above the table (over the height): out
  const std::vector<int> near = PointsAtFixation(cloud, foot, table, 0.01, 0.08, 0.35);
  EXPECT_EQ(near, (std::vector<int>{0, 1, 2}));
  // Without a table: the ball around the point (the rim and the two points near the foot; the
  // middle, 10 cm up, is outside it).
  const std::vector<int> ball = PointsAtFixation(cloud, foot, std::nullopt, 0.01, 0.08, 0.35);
  EXPECT_EQ(ball, (std::vector<int>{1, 3, 4}));
}

// ---- Options declared once --------------------------------------------------------------------

template <class... T>
std::vector<std::string> LeftOut() {
  std::vector<std::string> out;
  (
      [&] {
        for (const std::string& g : FieldsLeftOut<T>()) out.push_back(std::string(typeid(T).name()) + ": " + g);
      }(),
      ...);
  return out;
}

TEST(OptionsFields, ListEveryMemberOfEveryOptionsStructOfTheSession) {
  const std::vector<std::string> left_out =
      LeftOut<LearningOptions, PerceptionOptions, InterestPointOptions, StereoMatchOptions, HypothesisOptions,
              XMeansOptions, ValidationOptions, DescriptorMatchOptions, GuidedMatchOptions, RigidMotionOptions,
              RansacOptions, AccumulationOptions, LookOptions, GazeOptions, ChangeOptions, HueOptions,
              ParallaxOptions>();
  EXPECT_EQ(left_out, std::vector<std::string>{});
}

struct TwoFieldsListedOne {
  int listed = 1;
  double forgotten = 2;
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("listed", o.listed, "the one listed");
  }
};

TEST(OptionsFields, TellAMemberLeftOutOfTheList) {
  const std::vector<std::string> gaps = FieldsLeftOut<TwoFieldsListedOne>();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_NE(gaps[0].find("after listed"), std::string::npos) << gaps[0];
}

/// Counts the fields and groups of a list (not its inputs).
struct FieldCounter {
  size_t* n;
  template <class T>
  void Field(const char*, const T&, const char*) {
    ++*n;
  }
  template <class T>
  void Field(const char*, const T&, Range, const char*) {
    ++*n;
  }
  template <class T>
  void Group(const char*, const T&) {
    ++*n;
  }
  template <class T>
  void Input(const char*, const T&) {}
};

TEST(OptionsFields, GiveTheJsonFormOfEveryFieldAndGroup) {
  LearningOptions o;
  o.pushes = 4;
  o.motion_strategies = {MotionSource::kFoveal, MotionSource::kChange};
  const nlohmann::json j = OptionsJson(o);
  EXPECT_EQ(j.at("pushes"), 4);
  EXPECT_EQ(j.at("motion_strategies"), (nlohmann::json{"foveal", "change"}));
  EXPECT_EQ(j.at("validation").at("rigid").at("ransac").at("max_trials"), o.validation.rigid.ransac.max_trials);
  EXPECT_EQ(j.at("perception").at("matching").at("ratio"), o.perception.matching.ratio);
  EXPECT_EQ(j.at("hue").at("chroma_bins"), 3);
  EXPECT_FALSE(j.contains("recogniser"));  // an input, not a parameter
  // Every listed field of the session is in the form (the inputs aside).
  size_t fields = 0;
  FieldCounter count{&fields};
  LearningOptions::Fields(o, count);
  EXPECT_EQ(j.size(), fields);
}

TEST(OptionsFields, CheckTheRangesTheyDeclare) {
  LearningOptions o;
  EXPECT_NO_THROW(o.Check());
  o.pushes = 0;
  try {
    o.Check();
    ADD_FAILURE() << "pushes = 0 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("learning: pushes must be in [1, 1000]"), std::string::npos) << e.what();
  }
  o = LearningOptions{};
  o.peripheral_candidates = 0;  // a field no check looked at before the list
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = LearningOptions{};
  o.segment_max_hue_distance = 1.5;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = LearningOptions{};
  o.motion_strategies = {MotionSource::kNone};
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

TEST(OptionsFields, EveryStageChecksTheRangesItsListDeclares) {
  auto message = [](const auto& options) -> std::string {
    try {
      options.Check();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  StereoMatchOptions matching;
  matching.ratio = 0;
  EXPECT_EQ(message(matching), "stereo matching: ratio must be in (0, 1] (it is 0)");
  GazeOptions gaze;
  gaze.posture_weight[3] = 0;
  EXPECT_EQ(message(gaze), "gaze: posture_weight must be > 0 (it is 0)");
  RansacOptions ransac;
  ransac.min_trials = ransac.max_trials + 1;  // each in range, not together
  EXPECT_EQ(message(ransac), "ransac: need min_trials <= max_trials");
  HueOptions hue;
  hue.min_saturation = 1;
  EXPECT_EQ(message(hue), "hue: min_saturation must be in [0, 1) (it is 1)");
  ParallaxOptions parallax;
  parallax.max_fraction = 0;
  EXPECT_EQ(message(parallax), "parallax: max_fraction must be in (0, 1] (it is 0)");
  EXPECT_EQ(message(LearningOptions{}), "accepted");
}

}  // namespace
}  // namespace saccade
