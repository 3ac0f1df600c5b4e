#pragma once
// What a teaching session stores in the object database: per representation (peripheral, foveal
// RBMF, foveal SFF), each validated move's view and the accumulated representation after the
// last one.

#include <vector>

#include "engine/session/learning.h"
#include "engine/store/store.h"

namespace saccade {

/// The accumulated view of a representation: every feature of the object (its latest descriptor,
/// image position and position in the object's frame; the colour of its latest view), the mean of
/// the views' hue histograms and the latest view's thumbnail. Empty (no features) when no move of
/// it was validated.
LearnedView AccumulatedView(const LearnedObject& object, Representation r);

/// The records to store: per representation, one per validated view and, when there is any, the
/// accumulated one. `session` is the SessionRecord id they came from.
std::vector<ViewRecord> SessionViewRecords(const LearnedObject& object, int64_t session);

/// What storing a learned object did.
struct StoredObject {
  int64_t session = -1;  ///< the SessionRecord's id
  int64_t object = -1;
  size_t views = 0;
  bool existed = false;  ///< the database had an object of that name: these are more views of it
};

/// Stores what a session learned of an object as views of the object `name` in `store` (more views
/// of it when the database has one by that name), from the session `record` (the CLI, the window
/// and the experiment store through this one function).
StoredObject StoreLearnedObject(ObjectStore& store, const LearnedObject& object, const std::string& name,
                                const SessionRecord& record);

}  // namespace saccade
