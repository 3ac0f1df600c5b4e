#include "engine/session/learned_views.h"

#include <unordered_map>

namespace saccade {

LearnedView AccumulatedView(const LearnedObject& object, Representation r) {
  const auto& views = object.views[static_cast<size_t>(r)];
  const AccumulatedObject& rep = object.Get(r);
  LearnedView out;
  out.descriptors.create(0, 128, CV_32F);
  if (views.empty()) return out;
  out.step = views.back().step;
  std::unordered_map<int, cv::Vec3b> colour;
  for (const auto& v : views)
    for (size_t i = 0; i < v.feature_ids.size(); ++i) colour[v.feature_ids[i]] = v.colour[i];
  const auto& features = rep.Features();
  for (size_t id = 0; id < features.size(); ++id) {
    const ObjectFeature& f = features[id];
    if (f.descriptor.empty()) continue;
    out.feature_ids.push_back(static_cast<int>(id));
    out.descriptors.push_back(f.descriptor);
    out.image.push_back(f.image);
    out.in_object.push_back(f.in_object.cast<float>());
    const auto it = colour.find(static_cast<int>(id));
    out.colour.push_back(it == colour.end() ? cv::Vec3b() : it->second);
  }
  // A plain object's segment views have no confirmed features: their grids are its appearance.
  for (const auto& v : views) {
    if (!v.segment) continue;
    out.descriptors.push_back(v.descriptors);
    for (size_t i = 0; i < v.image.size(); ++i) {
      out.feature_ids.push_back(-1);
      out.image.push_back(v.image[i]);
      out.in_object.push_back(v.in_object[i]);
      out.colour.push_back(v.colour[i]);
    }
  }
  // The mean of the views' (normalised) hue histograms.
  for (const auto& v : views) {
    if (v.hue.empty()) continue;
    if (out.hue.empty()) out.hue.assign(v.hue.size(), 0.0f);
    for (size_t i = 0; i < v.hue.size() && i < out.hue.size(); ++i) out.hue[i] += v.hue[i];
  }
  float total = 0;
  for (float h : out.hue) total += h;
  if (total > 0)
    for (auto& h : out.hue) h /= total;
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
