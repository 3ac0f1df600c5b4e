#include "engine/session/learned_views.h"

#include "engine/session/object_views.h"

namespace saccade {

std::vector<LearnedView> AccumulatedViews(const LearnedObject& object, Representation r) {
  std::vector<const LearnedView*> features, segments;
  for (const auto& v : object.views[static_cast<size_t>(r)]) (v.segment ? segments : features).push_back(&v);
  std::vector<LearnedView> out;
  if (!features.empty()) {
    LearnedView accumulated = AccumulatedFeatures(object.Get(r), features);
    accumulated.thumbnail = features.back()->thumbnail;
    if (accumulated.descriptors.rows > 0) out.push_back(std::move(accumulated));
  }
  // A segment view has no confirmed features: its grid is the object's appearance.
  if (!segments.empty()) {
    LearnedView together = UnionOfViews(segments);
    together.thumbnail = segments.back()->thumbnail;
    out.push_back(std::move(together));
  }
  return out;
}

std::vector<ViewRecord> SessionViewRecords(const LearnedObject& object, int64_t session) {
  std::vector<ViewRecord> out;
  auto record = [&](const LearnedView& v, Representation r, bool accumulated) {
    ViewRecord rec;
    rec.session = session;
    rec.representation = RepresentationName(r);
    rec.accumulated = accumulated;
    rec.step = v.step;
    rec.descriptors = v.descriptors;
    rec.image = v.image;
    rec.position = v.in_object;
    rec.colour = v.colour;
    rec.appearance.hue = v.hue;
    rec.thumbnail = v.thumbnail;
    out.push_back(std::move(rec));
  };
  for (Representation r : {Representation::kPeripheral, Representation::kFovealRbmf, Representation::kFovealSff}) {
    for (const auto& v : object.views[static_cast<size_t>(r)]) record(v, r, false);
    for (const auto& v : AccumulatedViews(object, r)) record(v, r, true);
  }
  return out;
}

StoredObject StoreLearnedObject(ObjectStore& store, const LearnedObject& object, const std::string& name,
                                const SessionRecord& record) {
  StoredObject out;
  out.session = store.AddSession(record);
  std::vector<ViewRecord> views = SessionViewRecords(object, out.session);
  out.views = views.size();
  if (const auto existing = store.ObjectNamed(name)) {
    out.existed = true;
    out.object = existing->id;
    store.AddViews(existing->id, std::move(views));
  } else {
    out.object = store.AddObject(name, std::move(views));
  }
  return out;
}

}  // namespace saccade
