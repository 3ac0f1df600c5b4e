#include "experiment/method.h"

namespace saccade::experiment {

const std::array<AdditionInfo, kNumAdditions>& Additions() {
  static const std::array<AdditionInfo, kNumAdditions> table{{
      {Addition::kNearHypothesis, "near-hypothesis",
       "the initial foveal hypothesis recognised is the foveal points near the peripheral hypothesis (paper: the "
       "whole foveal view, background included)"},
      {Addition::kUnconfirmedViews, "unconfirmed-views",
       "after a move that was not validated, what the head looks at is recognised (paper: the validated features "
       "only, else no answer)"},
      {Addition::kMinConfirmed, "min-confirmed",
       "a move that confirmed fewer than recognition_min_confirmed features is recognised by what the head looks at"},
      {Addition::kSegments, "segments",
       "a plain object is segmented against the table by plane plus parallax, and the segment is its view"},
      {Addition::kCorrectiveSaccade, "corrective-saccade",
       "a second saccade to the plain object beside a fixation that missed it"},
      {Addition::kWeakTracking, "weak-tracking",
       "a move that too few features follow: the head looks where their motion puts the object"},
      {Addition::kChangeSearch, "change-search",
       "a move no view tracked: the object is looked for where the peripheral image changed"},
      {Addition::kPeripheralUnderFovealMotion, "peripheral-under-foveal-motion",
       "the peripheral features are matched under the foveal motion when the peripheral RBMF does not validate, or "
       "validates with fewer features than the foveal filters need"},
      {Addition::kChromaLevels, "chroma-levels", "the views' hue histograms have 3 chroma levels (paper: hue alone)"},
      {Addition::kTeacherShows, "teacher-shows",
       "the simulated teacher moves a half-hidden object to where the camera sees it in full, pulling it out in "
       "any direction (up to 25 cm) when no lateral move shows it"},
      {Addition::kWholeViewHypothesis, "whole-view-hypothesis",
       "every move's foveal RBMF hypothesis is the whole foveal view (paper: the first move's only; then the tracked "
       "features and the candidates)"},
      {Addition::kPeripheralNearFoveal, "peripheral-near-foveal",
       "after a move, the peripheral hypothesis also holds the peripheral points near the object's foveal features"},
      {Addition::kGuidedMatching, "guided-matching",
       "the foveal filters match the features again within 4 mm of where the object's motion puts them, with a looser "
       "descriptor test (paper: the descriptor matches alone)"},
      {Addition::kImageSearch, "image-search",
       "an RBMF's features that no match found are looked for in the images where the object's motion puts them, "
       "and the object's unmatched points after the move in the images before it (paper: a feature is confirmed "
       "only when the detector finds it in both views)"},
      {Addition::kStereoLineSearch, "stereo-line-search",
       "in the clouds that follow the object, a left point that no right interest point matches is looked for "
       "along its epipolar line by patch correlation (paper: the stereo matches of interest points alone)"},
      {Addition::kMovedSegment, "moved-segment",
       "a plain object's view is the part of its segment that moved with the teacher's move (the changed pixels, "
       "completed by colour), and its moved segments together are recognised after a move (without: the segment "
       "after the move, alone)"},
      {Addition::kSegmentEveryView, "segment-every-view",
       "every view's segment is made after the step's result, so that every move learns the part of it that moved, "
       "and after a move the nearer of the answers of the accumulated features and of the moved segments is given "
       "(without: the moved part of a plain object's segment only, recognised when no features are accumulated)"},
      {Addition::kPeripheralSegments, "peripheral-segments",
       "the part of the foveal segment that a move moved is the object's peripheral view too, carried into the "
       "peripheral image, and recognised there as the foveal moved segments are (without: the peripheral features "
       "alone)"},
      {Addition::kOffTable, "off-table",
       "the foveal filters confirm no feature within 2 mm of the table, where the object's outline meets the "
       "table's texture (paper: every feature that moved with the object)"},
  }};
  return table;
}

const AdditionInfo& Info(Addition a) { return Additions()[static_cast<size_t>(a)]; }

std::optional<Addition> AdditionFromName(std::string_view name) {
  for (const AdditionInfo& info : Additions())
    if (name == info.name) return info.addition;
  return std::nullopt;
}

Method Method::Paper() {
  Method m;
  m.off_.set();
  return m;
}

std::vector<Addition> Method::Off() const {
  std::vector<Addition> off;
  for (const AdditionInfo& info : Additions())
    if (!Has(info.addition)) off.push_back(info.addition);
  return off;
}

void Method::Apply(LearningOptions& learning, sim::TeacherOptions& teacher) const {
  if (!Has(Addition::kNearHypothesis)) learning.recognise_near_hypothesis = false;
  if (!Has(Addition::kUnconfirmedViews)) learning.recognise_unconfirmed = false;
  if (!Has(Addition::kMinConfirmed)) learning.recognition_min_confirmed = 0;
  if (!Has(Addition::kSegments)) learning.segment_plain = false;
  if (!Has(Addition::kCorrectiveSaccade)) learning.corrective_search_radius = 0;
  if (!Has(Addition::kWeakTracking))
    learning.motion_strategies = Without(learning.motion_strategies, MotionSource::kWeakTracking);
  if (!Has(Addition::kChangeSearch))
    learning.motion_strategies = Without(learning.motion_strategies, MotionSource::kChange);
  if (!Has(Addition::kPeripheralUnderFovealMotion)) learning.peripheral_under_foveal_motion = false;
  if (!Has(Addition::kChromaLevels)) learning.hue.chroma_bins = 1;
  if (!Has(Addition::kTeacherShows)) teacher.min_visible_shown = 0;
  if (!Has(Addition::kWholeViewHypothesis)) learning.foveal_whole_view_hypothesis = false;
  if (!Has(Addition::kPeripheralNearFoveal)) learning.peripheral_near_foveal = false;
  if (!Has(Addition::kGuidedMatching)) learning.foveal_guided.enabled = false;
  if (!Has(Addition::kImageSearch)) {
    learning.foveal_image_tracking.enabled = false;
    learning.peripheral_image_tracking.enabled = false;
  }
  if (!Has(Addition::kStereoLineSearch)) learning.stereo_line_search = false;
  if (!Has(Addition::kMovedSegment)) learning.segment_by_motion = false;
  if (!Has(Addition::kSegmentEveryView)) learning.segment_every_view = false;
  if (!Has(Addition::kPeripheralSegments)) learning.peripheral_segments = false;
  if (!Has(Addition::kOffTable)) learning.foveal_off_table = false;
}

}  // namespace saccade::experiment
