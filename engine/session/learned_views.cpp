#include "engine/session/learned_views.h"

#include "engine/session/object_views.h"

namespace saccade {

LearnedView AccumulatedView(const LearnedObject& object, Representation r) {
  const auto& views = object.views[static_cast<size_t>(r)];
  if (views.empty()) {
    LearnedView none;
    none.descriptors.create(0, 128, CV_32F);
    return none;
  }
  std::vector<const LearnedView*> all;
  for (const auto& v : views) all.push_back(&v);
  LearnedView out = AccumulatedFeatures(object.Get(r), all);
  // A plain object's segment views have no confirmed features: their grids are its appearance.
  for (const auto& v : views)
    if (v.segment) AppendFeatures(v, &out);
  out.thumbnail = views.back().thumbnail;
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
    const auto& views = object.views[static_cast<size_t>(r)];
    for (const auto& v : views) record(v, r, false);
    if (!views.empty()) record(AccumulatedView(object, r), r, true);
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
