// The experiment's evaluation without the simulator: the Wilson interval against published
// values, the pooling of seeds, results.json read back as written, the method's switches, the
// options of a recognition on a stored learning.
#include <gtest/gtest.h>

#include "experiment/aggregate.h"
#include "experiment/method.h"
#include "experiment/report.h"
#include "experiment/results.h"

namespace saccade::experiment {
namespace {

TEST(WilsonInterval, MatchesThePublishedScoreIntervals) {
  // Newcombe (1998), Table I, and the score interval's closed form at z = 1.96.
  const Interval none = WilsonInterval(0, 20), all = WilsonInterval(20, 20), half = WilsonInterval(10, 20);
  EXPECT_NEAR(none.low, 0.0, 1e-12);
  EXPECT_NEAR(none.high, 0.16113, 1e-5);
  EXPECT_NEAR(all.low, 0.83887, 1e-5);
  EXPECT_NEAR(all.high, 1.0, 1e-12);
  EXPECT_NEAR(half.low, 0.29930, 1e-5);
  EXPECT_NEAR(half.high, 0.70070, 1e-5);
  const Interval most = WilsonInterval(95, 100);
  EXPECT_NEAR(most.low, 0.88825, 1e-5);
  EXPECT_NEAR(most.high, 0.97846, 1e-5);
  // Five seeds of 20 trials: the interval is about half as wide as one seed's.
  const Interval one = WilsonInterval(19, 20), five = WilsonInterval(95, 100);
  EXPECT_LT(five.high - five.low, 0.6 * (one.high - one.low));
  const Interval empty = WilsonInterval(0, 0);
  EXPECT_EQ(empty.low, 0.0);
  EXPECT_EQ(empty.high, 1.0);
}

// A seed's run of two objects over one push, with the given answers per (object, step, rep).
SeedRun TwoObjectRun(uint64_t seed,
                     const std::vector<std::tuple<std::string, int, Representation, std::string, bool>>& trials) {
  SeedRun run;
  run.options.objects = {"a", "b"};
  run.options.seed = seed;
  run.options.test_pushes = 1;
  run.wall_seconds = 10.0 * static_cast<double>(seed);
  for (const auto& [object, step, rep, answer, unconfirmed] : trials) {
    ExperimentTrial t;
    t.object = object;
    t.chosen_by = object == "a" ? ChosenBy::kRobot : ChosenBy::kTeacher;
    t.step = step;
    t.representation = rep;
    t.answer = answer;
    t.correct = answer == object;
    t.unconfirmed = unconfirmed;
    t.recognised_from = answer == "none" ? "nothing" : unconfirmed ? "fixation" : "accumulated";
    t.features = answer == "none" ? 0 : 10 * (step + 1);
    run.result.trials.push_back(t);
  }
  run.result.tested = 2;
  run.result.idle_looks.push_back({1, IdleLook::Seen::kNoObject, "", 12, Eigen::Vector3d(0.1, 0.2, 0.3)});
  ExperimentLearned learned;
  learned.object = "a";
  learned.features = {4, 40, 60};
  learned.features_after_3 = {2, 20, 30};
  run.result.learning.objects.push_back(learned);
  learned.object = "b";
  learned.error = "no view was learned";
  run.result.learning.objects.push_back(learned);
  return run;
}

constexpr Representation kP = Representation::kPeripheral, kR = Representation::kFovealRbmf;

TEST(Pool, CountsEveryTrialOfEverySeedInItsCell) {
  const SeedRun one = TwoObjectRun(1, {{"a", 0, kP, "b", false},
                                       {"a", 1, kP, "a", false},
                                       {"b", 0, kP, "none", false},
                                       {"b", 1, kP, "b", true},
                                       {"a", 0, kR, "a", false},
                                       {"a", 1, kR, "a", false}});
  const SeedRun two = TwoObjectRun(2, {{"a", 0, kP, "a", false},
                                       {"a", 1, kP, "unknown", false},
                                       {"b", 0, kP, "b", false},
                                       {"b", 1, kP, "none", false},
                                       {"b", 1, kR, "a", true}});
  const Aggregate a = Pool({one, two});
  EXPECT_EQ(a.seeds, (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(a.method, "saccade");
  ASSERT_EQ(a.correct[0].size(), 2u);
  // Peripheral initial: b, none (seed 1), a, b (seed 2): 2 right of 4.
  EXPECT_EQ(a.correct[0][0].successes, 2);
  EXPECT_EQ(a.correct[0][0].trials, 4);
  // After the push: a, b (seed 1) right; unknown, none (seed 2).
  EXPECT_EQ(a.correct[0][1].successes, 2);
  EXPECT_EQ(a.none[0][1].successes, 1);
  EXPECT_EQ(a.none[0][0].successes, 1);
  EXPECT_EQ(a.unconfirmed[0][1].successes, 1);
  EXPECT_EQ(a.unconfirmed[1][1].successes, 1);  // a wrong answer from an unconfirmed view counts too
  EXPECT_EQ(a.correct[1][1].successes, 1);
  EXPECT_EQ(a.correct[1][1].trials, 2);
  EXPECT_DOUBLE_EQ(a.features[0][1], (20 + 20 + 20 + 0) / 4.0);
  EXPECT_EQ(a.per_object.at("b")[0][1].successes, 1);
  EXPECT_EQ(a.per_object.at("b")[0][1].trials, 2);
  EXPECT_EQ(a.chosen_by_robot, 2);
  EXPECT_EQ(a.chosen_by_teacher, 2);
  // Apart by who chose the trial ("a" the robot's, "b" the teacher's): peripheral initial b
  // (wrong), a (right) for the robot; none, b for the teacher.
  const auto& robot = a.correct_by_chooser[static_cast<size_t>(ChosenBy::kRobot)];
  const auto& teacher = a.correct_by_chooser[static_cast<size_t>(ChosenBy::kTeacher)];
  EXPECT_EQ(robot[0][0].successes, 1);
  EXPECT_EQ(robot[0][0].trials, 2);
  EXPECT_EQ(teacher[0][1].successes, 1);
  EXPECT_EQ(teacher[0][1].trials, 2);
  EXPECT_EQ(robot[1][1].successes, 1);
  EXPECT_EQ(teacher[1][1].successes, 0);
  EXPECT_EQ(teacher[1][1].trials, 1);
  EXPECT_EQ(a.looks_at_no_object, 2);
  EXPECT_EQ(a.learned, 2);
  EXPECT_EQ(a.not_learned, 2);
  EXPECT_DOUBLE_EQ(a.learned_features[1], 40);
  EXPECT_DOUBLE_EQ(a.learned_features_after_3[2], 30);
  EXPECT_EQ(a.wall_seconds, (std::vector<double>{10, 20}));
  // What the peripheral answers after the push are of: a (seed 1) and unknown (seed 2) from the
  // accumulated features, b (seed 1) from an unconfirmed view, none (seed 2) from nothing.
  EXPECT_EQ(a.by_source.at("accumulated")[0][1].successes, 1);
  EXPECT_EQ(a.by_source.at("accumulated")[0][1].trials, 2);
  EXPECT_EQ(a.by_source.at("fixation")[0][1].successes, 1);
  EXPECT_EQ(a.by_source.at("nothing")[0][1].trials, 1);
  EXPECT_EQ(a.by_source.at("nothing")[0][0].trials, 1);  // b's initial none
  const auto doc = ToJson(a);
  EXPECT_EQ(doc["answers_by_source"]["fixation"]["foveal_rbmf"][1]["trials"], 1);
  EXPECT_EQ(doc["recognition_rate"]["peripheral"][0]["trials"], 4);
  EXPECT_DOUBLE_EQ(doc["recognition_rate"]["peripheral"][0]["rate"].get<double>(), 0.5);
  EXPECT_NEAR(doc["recognition_rate"]["peripheral"][0]["low"].get<double>(), WilsonInterval(2, 4).low, 1e-12);
  EXPECT_EQ(doc["recognition_rate_by_chooser"]["robot"]["peripheral"][0]["trials"], 2);
  EXPECT_DOUBLE_EQ(doc["recognition_rate_by_chooser"]["teacher"]["foveal_rbmf"][1]["rate"].get<double>(), 0.0);
  const std::string table = AggregateTable(a);
  EXPECT_NE(table.find("| robot's, peripheral | 50 % ("), std::string::npos) << table;
  EXPECT_NE(table.find("| teacher's, foveal (RBMF) | - | 0 % ("), std::string::npos) << table;
  EXPECT_EQ(table.find("| teacher's, foveal (SFF)"), std::string::npos) << "a representation without trials";
  EXPECT_NE(table.find("peripheral: accumulated 1 of 2, fixation 1 of 1, nothing 0 of 1;"), std::string::npos) << table;
}

TEST(Pool, RefusesSeedsOfAnotherProtocolOrMethodAndASeedTwice) {
  const SeedRun one = TwoObjectRun(1, {{"a", 0, kP, "a", false}});
  SeedRun other = TwoObjectRun(2, {{"a", 0, kP, "a", false}});
  other.options.objects = {"a", "c"};
  EXPECT_THROW(Pool({one, other}), std::invalid_argument);
  other = TwoObjectRun(2, {});
  other.options.test_pushes = 3;
  EXPECT_THROW(Pool({one, other}), std::invalid_argument);
  other = TwoObjectRun(2, {});
  other.options.method = Method::Paper();
  EXPECT_THROW(Pool({one, other}), std::invalid_argument);
  EXPECT_THROW(Pool({one, one}), std::invalid_argument);
  EXPECT_THROW(Pool({}), std::invalid_argument);
}

TEST(LearningOutcome, AveragesTheFeaturesOfTheObjectsLearnedOnly) {
  LearningOutcome learning = TwoObjectRun(1, {}).result.learning;
  learning.objects[1].features = {100, 100, 100};  // not learned: its error is set
  ExperimentLearned c;
  c.object = "c";
  c.features = {8, 60, 61};
  c.features_after_3 = {4, 30, 31};
  learning.objects.push_back(c);
  learning.AverageFeatures();
  EXPECT_EQ(learning.LearnedCount(), 2);
  EXPECT_EQ(learning.features, (std::array<double, kNumRepresentations>{6, 50, 60.5}));
  EXPECT_EQ(learning.features_after_3, (std::array<double, kNumRepresentations>{3, 25, 30.5}));
  learning.objects = {learning.objects[1]};
  learning.AverageFeatures();
  EXPECT_EQ(learning.LearnedCount(), 0);
  EXPECT_EQ(learning.features, (std::array<double, kNumRepresentations>{}));
}

TEST(SeedRunJson, ReadsBackWhatItWrote) {
  SeedRun run = TwoObjectRun(7, {{"a", 0, kP, "a", false}, {"b", 1, kR, "none", true}});
  run.options.method.TurnOff(Addition::kSegments);
  run.result.rate = {std::vector<double>{0.5, 0.0}, std::vector<double>{0.0, 0.0}, std::vector<double>{0.0, 0.0}};
  run.result.idle_looks.push_back({2, IdleLook::Seen::kTestedObject, "a", 30, Eigen::Vector3d(1, 2, 3)});
  run.result.stage_seconds["scenes"] = 1.5;
  run.result.learning.facing = {{"a", 0.25}, {"b", -1.5}};
  const auto doc = ToJson(run);
  EXPECT_EQ(doc["method"], "saccade");
  EXPECT_EQ(doc["additions"]["segments"], false);
  EXPECT_EQ(doc["additions"]["chroma-levels"], true);
  EXPECT_EQ(doc["trials"][0]["chosen_by"], "robot");
  EXPECT_EQ(doc["trials"][1]["chosen_by"], "teacher");
  EXPECT_EQ(doc["idle_looks"]["tested_object"], 1);
  const SeedRun back = SeedRunFromJson(doc, "test.json");
  EXPECT_EQ(back.options.seed, 7u);
  EXPECT_EQ(back.options.method.Off(), std::vector<Addition>{Addition::kSegments});
  ASSERT_EQ(back.result.trials.size(), 2u);
  EXPECT_EQ(back.result.trials[1].answer, "none");
  EXPECT_EQ(back.result.trials[1].representation, kR);
  EXPECT_TRUE(back.result.trials[1].unconfirmed);
  EXPECT_EQ(back.result.trials[1].chosen_by, ChosenBy::kTeacher);
  ASSERT_EQ(back.result.idle_looks.size(), 2u);
  EXPECT_EQ(back.result.idle_looks[1].object, "a");
  EXPECT_EQ(back.result.learning.objects[1].error, "no view was learned");
  EXPECT_EQ(back.result.learning.facing, run.result.learning.facing);
  EXPECT_TRUE(doc["learned_from"].is_null());
  EXPECT_EQ(ToJson(back), doc);

  auto broken = doc;
  broken["trials"][0].erase("chosen_by");
  try {
    SeedRunFromJson(broken, "seed-7/results.json");
    FAIL() << "a trial without chosen_by was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("seed-7/results.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("chosen_by"), std::string::npos) << e.what();
  }
  broken = doc;
  broken["method"] = "paper";
  EXPECT_THROW(SeedRunFromJson(broken, "x"), std::runtime_error);
  broken = doc;
  broken["trials"][0]["step"] = 5;
  EXPECT_THROW(SeedRunFromJson(broken, "x"), std::runtime_error);
}

TEST(ExperimentOptions, ALearnedStageNeedsItsDatabaseEveryObjectsFacingAndViewsDescribedAlike) {
  ExperimentOptions o;
  o.objects = {"/data/ycb/003_cracker_box", "/data/ycb/004_sugar_box"};
  o.learned = LearnedStage{};
  o.learned->database = ::testing::TempDir() + "/no_such_learning.db";
  o.learned->learning.facing = {{"003_cracker_box", 0.1}, {"004_sugar_box", 0.2}};
  try {
    o.Check();
    FAIL() << "a learned stage without its database was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_learning.db"), std::string::npos) << e.what();
  }
  o.learned->database = ::testing::TempDir();  // exists; the store opens it when the experiment runs
  EXPECT_NO_THROW(o.Check());
  o.learned->learning.facing.erase("004_sugar_box");
  try {
    o.Check();
    FAIL() << "an object the learning stage did not face was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'004_sugar_box'"), std::string::npos) << e.what();
  }
  o.learned->learning.facing["004_sugar_box"] = 0.2;
  o.method = Method::Paper();  // hue alone, where the program learned with chroma levels
  try {
    o.Check();
    FAIL() << "a method that describes views otherwise was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("chroma-levels on, and this method has it off"), std::string::npos)
        << e.what();
  }
  o.learned->method = Method::Paper();
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(ObjectName("/data/ycb/003_cracker_box"), "003_cracker_box");
}

TEST(Method, ThePaperTurnsEveryAdditionOffAndEachSwitchOne) {
  for (const AdditionInfo& info : Additions()) {
    EXPECT_EQ(AdditionFromName(info.name), info.addition) << info.name;
    EXPECT_EQ(&Info(info.addition), &info);
  }
  EXPECT_FALSE(AdditionFromName("teleport"));
  const Method paper = Method::Paper();
  EXPECT_TRUE(paper.IsPaper());
  EXPECT_EQ(paper.Name(), "paper");
  EXPECT_EQ(paper.Off().size(), kNumAdditions);
  LearningOptions lo;
  sim::TeacherOptions to;
  paper.Apply(lo, to);
  EXPECT_FALSE(lo.recognise_near_hypothesis);
  EXPECT_FALSE(lo.recognise_unconfirmed);
  EXPECT_EQ(lo.recognition_min_confirmed, 0);
  EXPECT_FALSE(lo.segment_plain);
  EXPECT_EQ(lo.corrective_search_radius, 0);
  EXPECT_EQ(lo.motion_strategies, (std::vector<MotionSource>{MotionSource::kFoveal, MotionSource::kPeripheral}));
  EXPECT_FALSE(lo.peripheral_under_foveal_motion);
  EXPECT_FALSE(lo.foveal_whole_view_hypothesis);
  EXPECT_FALSE(lo.peripheral_near_foveal);
  EXPECT_FALSE(lo.foveal_guided.enabled);
  EXPECT_FALSE(lo.foveal_image_tracking.enabled);
  EXPECT_FALSE(lo.peripheral_image_tracking.enabled);
  EXPECT_TRUE(LearningOptions{}.stereo_line_search);
  EXPECT_FALSE(lo.stereo_line_search);
  EXPECT_EQ(lo.hue.chroma_bins, 1);
  EXPECT_TRUE(LearningOptions{}.segment_every_view);
  EXPECT_FALSE(lo.segment_every_view);
  EXPECT_TRUE(LearningOptions{}.peripheral_segments);
  EXPECT_FALSE(lo.peripheral_segments);
  EXPECT_EQ(to.min_visible_shown, 0);
  EXPECT_NO_THROW(lo.Check());
  EXPECT_NO_THROW(to.Check());

  // One switch changes its own option only.
  Method one;
  one.TurnOff(Addition::kChromaLevels);
  EXPECT_EQ(one.Name(), "saccade");
  LearningOptions changed, defaults;
  sim::TeacherOptions teacher;
  one.Apply(changed, teacher);
  EXPECT_EQ(changed.hue.chroma_bins, 1);
  EXPECT_EQ(changed.recognise_unconfirmed, defaults.recognise_unconfirmed);
  EXPECT_EQ(changed.segment_plain, defaults.segment_plain);
  EXPECT_EQ(teacher.min_visible_shown, sim::TeacherOptions{}.min_visible_shown);
  Method all;
  LearningOptions untouched;
  all.Apply(untouched, teacher);
  EXPECT_EQ(untouched.hue.chroma_bins, defaults.hue.chroma_bins);
  EXPECT_TRUE(untouched.recognise_near_hypothesis);
}

}  // namespace
}  // namespace saccade::experiment
