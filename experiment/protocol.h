#pragma once
// The paper's experiment (section VII, Table I) on the simulator, for one seed: objects are
// learned in sets on the table, each through consecutive teacher moves (the teacher points at the
// object to teach), stored in the object database, then mixed into new random sets and positions
// and recognised. In recognition the robot chooses: it looks at its largest peripheral hypothesis
// it has not looked at in this arrangement, recognises the initial hypothesis, and the simulated
// teacher moves the object at the foveal centres (that object is the trial's truth; a look at no
// object, or at one already tested, makes no trial); it recognises the object after each move, in
// each representation (peripheral, foveal RBMF, foveal SFF). An object none of the robot's looks
// reached is shown by the teacher's move. Ground truth renders what the teacher sees and scores;
// it makes no choice for the robot. Deterministic given the seed.

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "devices/sim/random_scene.h"
#include "engine/geometry/head_model.h"
#include "engine/session/learning.h"
#include "experiment/method.h"

namespace saccade::experiment {

struct ExperimentLearned {
  std::string object;
  int moves = 0, validated_moves = 0;
  std::vector<std::string> messages;                        ///< per move: what the session said after it
  std::array<int, kNumRepresentations> features{};          ///< after the last move
  std::array<int, kNumRepresentations> features_after_3{};  ///< after move 3 (or the last before it)
  std::string error;                                        ///< why it was not learned (empty: learned)
  bool shown = false;  ///< it had no hypothesis of its own: the teacher moved it to show it
};

/// What the learning stage gives the recognition stage and the reports: each object as it was
/// learned, the representations' mean features, and how each object faced the head at the end.
struct LearningOutcome {
  std::vector<ExperimentLearned> objects;
  /// Per representation, the means over the objects learned: after the last move, after move 3.
  std::array<double, kNumRepresentations> features{}, features_after_3{};
  /// Each object's yaw at the end of its learning, relative to the head's line of sight to it, by
  /// the object's name (its reference's last component): the recognition arrangements turn the
  /// objects to face the head so.
  std::map<std::string, double> facing;
  /// The objects learned (those without an error).
  int LearnedCount() const;
  /// Sets `features` and `features_after_3` from `objects`.
  void AverageFeatures();
};

/// A learning stage already run (`saccade experiment --learned`): its object database and what
/// the recognition stage takes from it. Recognising again on it compares changes to the
/// recognition stage paired, on the same learned objects in the same arrangements, apart from how
/// one learning session leads into the next.
struct LearnedStage {
  std::string database;  ///< the object database the learning stage wrote (opened read-only)
  Method method;         ///< the method that learned
  LearningOutcome learning;
};

struct ExperimentOptions {
  std::vector<std::string> objects;  ///< mesh references ("data:ycb/NAME", a folder, "builtin:NAME")
  uint64_t seed = 1;
  int set_size = 5;      ///< objects on the table at a time
  int learn_pushes = 6;  ///< teacher moves while learning an object
  int test_pushes = 3;   ///< teacher moves while recognising it
  int vocabulary_words = 500;
  /// Metres between the objects' footprints in the arrangements (the paper's sets stand apart,
  /// with "some occlusions at times").
  double clearance = 0.04;
  /// In the recognition arrangements each object faces the head as it did at the end of its
  /// learning, turned by up to this many radians (the paper's objects were learned "mainly from
  /// one viewpoint"; a side never seen cannot be recognised).
  double yaw_spread = 0.35;
  /// Metres: a peripheral hypothesis whose centroid is this near a point the robot has looked at
  /// in this arrangement is one it has looked at.
  double looked_radius = 0.05;
  /// The share of a central disc of the foveal images (radius `fixation_disc` of the image
  /// height) that one object must cover for the teacher to see the robot looking at it.
  double fixation_disc = 0.1;
  double min_fixation_share = 0.2;
  Method method;         ///< the additions to the paper's method that are on
  std::string database;  ///< the object database to create (must not exist); unused with `learned`
  /// When set, the learning stage is not run: recognition runs on this one's database.
  std::optional<LearnedStage> learned;
  std::string scenes_dir;  ///< when set, each arrangement is written there as a scene file
  void Check() const;
};

/// An object's name in the outputs: its reference's last component (a YCB folder's name).
std::string ObjectName(const std::string& reference);

/// Who chose the object of a recognition trial: the robot looked at it by its own choice, or no
/// look of the robot reached it and the teacher showed it by a move.
enum class ChosenBy { kRobot, kTeacher };
const char* ChosenByName(ChosenBy c);  ///< "robot", "teacher"

struct ExperimentTrial {
  std::string object;
  ChosenBy chosen_by = ChosenBy::kRobot;
  int step = 0;  ///< 0: the initial hypothesis; k: after move k
  Representation representation = Representation::kPeripheral;
  std::string answer;  ///< an object's name, "unknown", or "none" (no answer: the object was lost)
  double distance = 0;
  int features = 0;  ///< of the representation after the step (accumulated in this session)
  bool correct = false;
  /// After a move: the answer is of what the head looked at, the object's motion not being
  /// confirmed (LearningOptions::recognise_unconfirmed), not of confirmed features.
  bool unconfirmed = false;
  /// What the answer is of (RecognisedFromName: "accumulated", "moved segments", "segment", ...).
  std::string recognised_from = "nothing";
  /// The session's message at the step (e.g. why a move was not validated, or where the object went).
  std::string message;
};

/// A look of the robot in recognition that made no trial.
struct IdleLook {
  enum class Seen { kNoObject, kTestedObject };
  int set = 0;  ///< 1-based
  Seen seen = Seen::kNoObject;
  std::string object;                                  ///< kTestedObject: which
  int hypothesis_points = 0;                           ///< of the hypothesis the robot chose
  Eigen::Vector3d fixation = Eigen::Vector3d::Zero();  ///< world: where the head looked
};

struct ExperimentResult {
  LearningOutcome learning;
  std::vector<ExperimentTrial> trials;
  std::vector<IdleLook> idle_looks;
  /// Per representation, per step (0 = initial, 1..test_pushes): correct answers / objects tested.
  std::array<std::vector<double>, kNumRepresentations> rate;
  /// Recognition (as the paper's Table I counts them): mean features accumulated in the
  /// recognition session after its last move, over the objects tested.
  std::array<double, kNumRepresentations> features_after_last_push{};
  int tested = 0;
  /// Wall seconds per stage: "scenes" (loading and arranging), "learning: devices" (rendering,
  /// head, teacher), "learning: engine", "learning: untimed" (the rest of the sessions' wall
  /// time), "vocabulary", "database", "recognition: devices", "recognition: engine",
  /// "recognition: untimed". Their sum is the experiment's wall time but for writing the outputs.
  std::map<std::string, double> stage_seconds;

  /// Trials (objects tested) whose object was chosen by `who`.
  int TrialsChosenBy(ChosenBy who) const;
  /// Looks that made no trial because they saw `seen`.
  int IdleLooks(IdleLook::Seen seen) const;
};

/// Runs the experiment; `progress` receives one line per event (may be empty). Throws
/// std::invalid_argument for bad options and SceneError for meshes that cannot be loaded.
ExperimentResult RunExperiment(const Head& head, const sim::Scene& base, const ExperimentOptions& options,
                               const std::function<void(const std::string&)>& progress);

}  // namespace saccade::experiment
