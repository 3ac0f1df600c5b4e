#pragma once
// What a session recognises after a step (docs/architecture.md, "The session's stages"): the
// initial hypothesis after the saccade, the object after each move. One choice, one typed reason.

#include <functional>
#include <optional>
#include <vector>

#include "engine/session/learned_object.h"

namespace saccade {

/// What an answer is of.
enum class RecognisedFrom {
  kNothing = 0,   ///< no answer: nothing of the object to recognise
  kHypothesis,    ///< the foveal points near the peripheral hypothesis (after the saccade)
  kWholeView,     ///< every foveal point (the paper's initial foveal hypothesis)
  kFixation,      ///< the points of what stands where the head looks
  kSegment,       ///< the plain object's segment where the head looks
  kConfirmed,     ///< the object's confirmed features in the view (after a move)
  kAccumulated,   ///< every feature the session's validated moves confirmed (after a move)
  kMovedSegments  ///< the parts of a plain object's segments that moved with the moves (after a move)
};
/// "nothing", "hypothesis", "whole view", "fixation", "segment", "confirmed", "accumulated",
/// "moved segments".
const char* RecognisedFromName(RecognisedFrom from);
/// After a move: an answer of what the head looks at, not of the features the move confirmed.
inline bool IsUnconfirmed(RecognisedFrom from) {
  return from == RecognisedFrom::kFixation || from == RecognisedFrom::kSegment;
}

/// The choice: what to describe and why.
struct RecognitionSubject {
  RecognisedFrom from = RecognisedFrom::kNothing;
  std::vector<int> points;            ///< kHypothesis, kWholeView, kFixation: points of the foveal cloud
  const LearnedView* view = nullptr;  ///< kSegment, kConfirmed, kAccumulated: the view to describe
};
/// The object as the session's validated moves accumulated it (`accumulated` must outlive it).
inline RecognitionSubject OfAccumulated(const LearnedView& accumulated) {
  return {RecognisedFrom::kAccumulated, {}, &accumulated};
}
/// The object's features tracked into the view after a move, however few (`tracked` must outlive
/// it); when none is tracked there is nothing of the object to recognise.
inline RecognitionSubject OfTracked(const LearnedView& tracked) {
  if (tracked.descriptors.rows == 0) return {};
  return {RecognisedFrom::kConfirmed, {}, &tracked};
}

/// The thresholds of the choice (LearningOptions holds them).
struct SubjectOptions {
  int min_tracked_features = 10;      ///< so many points are a textured object's view
  int min_points = 3;                 ///< fewer points are no view at all
  int min_confirmed = 10;             ///< fewer confirmed features are recognised by where the head looks
  bool recognise_unconfirmed = true;  ///< false: only confirmed features answer after a move
};

/// The plain object's segment where the head looks, made on first use (nothing: none).
using SegmentSource = std::function<const std::optional<LearnedView>&()>;

/// What stands where the head looks: its points when they are a textured object's view, else the
/// plain object's segment, else its points when there are `min_points`; nothing otherwise.
RecognitionSubject WhereTheHeadLooks(std::vector<int> fixation_points, const SegmentSource& segment,
                                     const SubjectOptions& options);

/// After a move. `followed`: the object's motion was found (else the head still looks where it
/// stood); `confirmed`: the view of its confirmed features there. Few confirmed features (or none
/// followed) are recognised by what the head looks at (with `recognise_unconfirmed`); the
/// confirmed features otherwise, when there are `min_points`.
RecognitionSubject ChooseSubjectAfterMove(bool followed, const LearnedView* confirmed,
                                          const std::function<std::vector<int>()>& fixation_points,
                                          const SegmentSource& segment, const SubjectOptions& options);

}  // namespace saccade
