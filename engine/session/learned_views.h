#pragma once
// What a teaching session stores in the object database: per representation (peripheral, foveal
// RBMF, foveal SFF), each validated move's view and the accumulated representation after the
// last one.

#include <vector>

#include "engine/session/learning.h"
#include "engine/store/store.h"

namespace saccade {

/// The accumulated views of a representation, one per kind of view it has: of the views of
/// confirmed features, every feature of the object (its latest descriptor, image position and
/// position in the object's frame; the colour of its latest view) and the mean of those views' hue
/// histograms; of the segment views, their grid points together and their mean hue. Each has the
/// latest thumbnail of its kind. None when the representation has no views.
std::vector<LearnedView> AccumulatedViews(const LearnedObject& object, Representation r);

/// The records to store: per representation, one per learned view and the accumulated ones. `session` is the
/// SessionRecord id they came from.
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
