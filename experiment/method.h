#pragma once
// The method an experiment runs: the paper's (section V-VI) and each addition this program makes
// to it, which can be turned off one by one (`saccade experiment --without NAME`) or all at once
// (`--paper`), so that the effect of each is measured alone and the paper's method is compared
// with the paper's figures on equal terms.

#include <array>
#include <bitset>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/sim/teacher.h"
#include "engine/session/learning.h"

namespace saccade::experiment {

enum class Addition {
  kNearHypothesis,               ///< LearningOptions::recognise_near_hypothesis
  kUnconfirmedViews,             ///< LearningOptions::recognise_unconfirmed
  kMinConfirmed,                 ///< LearningOptions::recognition_min_confirmed
  kSegments,                     ///< LearningOptions::segment_plain
  kCorrectiveSaccade,            ///< LearningOptions::corrective_search_radius
  kWeakTracking,                 ///< MotionSource::kWeakTracking in LearningOptions::motion_strategies
  kChangeSearch,                 ///< MotionSource::kChange in LearningOptions::motion_strategies
  kPeripheralUnderFovealMotion,  ///< LearningOptions::peripheral_under_foveal_motion
  kChromaLevels,                 ///< LearningOptions::hue.chroma_bins
  kTeacherShows,                 ///< sim::TeacherOptions::min_visible_shown
  kWholeViewHypothesis,          ///< LearningOptions::foveal_whole_view_hypothesis
  kPeripheralNearFoveal,         ///< LearningOptions::peripheral_near_foveal
  kGuidedMatching,               ///< LearningOptions::foveal_guided
  kImageSearch,                  ///< LearningOptions::foveal_image_tracking, peripheral_image_tracking
  kStereoLineSearch,             ///< LearningOptions::stereo_line_search
  kMovedSegment,                 ///< LearningOptions::segment_by_motion
  kSegmentEveryView,             ///< LearningOptions::segment_every_view
  kPeripheralSegments,           ///< LearningOptions::peripheral_segments
  kOffTable,                     ///< LearningOptions::foveal_off_table
};
inline constexpr size_t kNumAdditions = 19;

struct AdditionInfo {
  Addition addition;
  const char* name;     ///< as `--without` takes it and results.json writes it
  const char* meaning;  ///< one line: what the program does beyond the paper
};
/// Every addition, in the order of the enum.
const std::array<AdditionInfo, kNumAdditions>& Additions();
const AdditionInfo& Info(Addition a);
std::optional<Addition> AdditionFromName(std::string_view name);

/// Which additions are on. Default: all (the program's method); Paper(): none.
class Method {
 public:
  static Method Paper();
  bool Has(Addition a) const { return !off_[static_cast<size_t>(a)]; }
  void TurnOff(Addition a) { off_.set(static_cast<size_t>(a)); }
  bool IsPaper() const { return off_.all(); }
  /// "paper" with every addition off, else "saccade" (some may be off: see Off()).
  std::string Name() const { return IsPaper() ? "paper" : "saccade"; }
  std::vector<Addition> Off() const;
  /// The session's and the simulated teacher's options with the additions that are off removed.
  void Apply(LearningOptions& learning, sim::TeacherOptions& teacher) const;

 private:
  std::bitset<kNumAdditions> off_;
};

}  // namespace saccade::experiment
