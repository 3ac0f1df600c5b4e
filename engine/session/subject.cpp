#include "engine/session/subject.h"

#include <algorithm>

#include "engine/util/name_table.h"

namespace saccade {
namespace {

constexpr NamedValue<RecognisedFrom> kRecognisedFrom[] = {
    {RecognisedFrom::kNothing, "nothing"},         {RecognisedFrom::kHypothesis, "hypothesis"},
    {RecognisedFrom::kWholeView, "whole view"},    {RecognisedFrom::kFixation, "fixation"},
    {RecognisedFrom::kSegment, "segment"},         {RecognisedFrom::kConfirmed, "confirmed"},
    {RecognisedFrom::kAccumulated, "accumulated"}, {RecognisedFrom::kMovedSegments, "moved segments"}};

}  // namespace

const char* RecognisedFromName(RecognisedFrom from) { return NameIn(kRecognisedFrom, from); }

RecognitionSubject WhereTheHeadLooks(std::vector<int> fixation_points, const SegmentSource& segment,
                                     const SubjectOptions& options) {
  const int n = static_cast<int>(fixation_points.size());
  RecognitionSubject out;
  if (n < options.min_tracked_features) {
    const std::optional<LearnedView>& plain = segment();
    if (plain && plain->descriptors.rows >= options.min_points) {
      out.from = RecognisedFrom::kSegment;
      out.view = &*plain;
      out.points = std::move(fixation_points);
      return out;
    }
    if (n < options.min_points) return out;
  }
  out.from = RecognisedFrom::kFixation;
  out.points = std::move(fixation_points);
  return out;
}

RecognitionSubject ChooseSubjectAfterMove(bool followed, const LearnedView* confirmed,
                                          const std::function<std::vector<int>()>& fixation_points,
                                          const SegmentSource& segment, const SubjectOptions& options) {
  const int n = followed && confirmed ? confirmed->descriptors.rows : 0;
  const bool few = !followed || n < std::max(options.min_points, options.min_confirmed);
  if (few && options.recognise_unconfirmed) {
    RecognitionSubject looked = WhereTheHeadLooks(fixation_points(), segment, options);
    if (looked.from != RecognisedFrom::kNothing || !followed) return looked;
  }
  RecognitionSubject out;
  if (followed && n >= options.min_points) {
    out.from = RecognisedFrom::kConfirmed;
    out.view = confirmed;
  }
  return out;
}

}  // namespace saccade
