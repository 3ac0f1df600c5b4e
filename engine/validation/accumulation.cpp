#include "engine/validation/accumulation.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace saccade {

void AccumulationOptions::Check() const { CheckRanges(*this, "accumulation: "); }

AccumulatedObject::AccumulatedObject(AccumulationOptions options) : options_(options) { options_.Check(); }

int AccumulatedObject::FindOrCreate(const FeatureCloud& cloud, int point, const Eigen::Vector3d& in_object, int view,
                                    const std::vector<char>& in_view) {
  const cv::Mat descriptor = cloud.descriptors.row(point);
  int best = -1;
  double best_distance = options_.merge_descriptor_distance;
  for (size_t f = 0; f < features_.size(); ++f) {
    if (in_view[f] || (features_[f].in_object - in_object).norm() > options_.merge_radius) continue;
    const double d = cv::norm(features_[f].descriptor, descriptor, cv::NORM_L2);
    if (d <= best_distance) {
      best_distance = d;
      best = static_cast<int>(f);
    }
  }
  if (best >= 0) return best;
  ObjectFeature feature;
  feature.in_object = in_object;
  feature.descriptor = descriptor.clone();
  feature.image = cloud.image[static_cast<size_t>(point)];
  feature.first_view = feature.last_view = view;
  feature.observations = 1;
  features_.push_back(std::move(feature));
  return static_cast<int>(features_.size()) - 1;
}

void AccumulatedObject::Add(const FeatureCloud& before, const FeatureCloud& after,
                            const std::vector<FeatureMatch>& confirmed, const Isometry3d& object_from_world_before,
                            const Isometry3d& object_from_world_after, int view) {
  std::unordered_map<int, int> tracked(tracked_.begin(), tracked_.end());
  // The features the view before the move holds at its points: distinct points of one view are
  // distinct features, so a point that starts no track of its own cannot be one of these (on a
  // textured surface the neighbouring corners, a few pixels apart, have similar descriptors).
  std::vector<char> in_view(features_.size(), 0);
  for (const auto& [point, id] : tracked_) in_view[static_cast<size_t>(id)] = 1;
  std::vector<std::pair<int, int>> next;
  AccumulatedView before_view{view - 1, {}}, after_view{view, {}};
  for (const FeatureMatch& m : confirmed) {
    if (m.before < 0 || static_cast<size_t>(m.before) >= before.size() || m.after < 0 ||
        static_cast<size_t>(m.after) >= after.size())
      throw std::out_of_range("accumulation: match index out of range");
    int id;
    if (const auto it = tracked.find(m.before); it != tracked.end()) {
      id = it->second;
    } else {
      id = FindOrCreate(before, m.before, object_from_world_before * before.world[static_cast<size_t>(m.before)],
                        view - 1, in_view);
      in_view.resize(features_.size(), 0);
      in_view[static_cast<size_t>(id)] = 1;
      before_view.features.push_back(id);
    }
    ObjectFeature& f = features_[static_cast<size_t>(id)];
    f.in_object = object_from_world_after * after.world[static_cast<size_t>(m.after)];
    f.descriptor = after.descriptors.row(m.after).clone();
    f.image = after.image[static_cast<size_t>(m.after)];
    f.last_view = view;
    ++f.observations;
    after_view.features.push_back(id);
    next.emplace_back(m.after, id);
  }
  // Features first seen before this move belong to the view before it (the first one, or the
  // last view, where they were not yet confirmed).
  if (!before_view.features.empty()) {
    auto it = std::find_if(views_.begin(), views_.end(), [&](const AccumulatedView& v) { return v.view == view - 1; });
    if (it == views_.end()) {
      views_.push_back(std::move(before_view));
    } else {
      it->features.insert(it->features.end(), before_view.features.begin(), before_view.features.end());
    }
  }
  views_.push_back(std::move(after_view));
  std::sort(views_.begin(), views_.end(), [](const auto& a, const auto& b) { return a.view < b.view; });
  tracked_ = std::move(next);
}

void AccumulatedObject::Reindex(const std::vector<FeatureMatch>& matches) {
  std::unordered_map<int, int> tracked(tracked_.begin(), tracked_.end());
  std::vector<std::pair<int, int>> next;
  for (const FeatureMatch& m : matches) {
    if (const auto it = tracked.find(m.before); it != tracked.end()) next.emplace_back(m.after, it->second);
  }
  tracked_ = std::move(next);
}

int AccumulatedObject::Reacquire(const FeatureCloud& cloud, const Isometry3d& world_from_object,
                                 const GuidedMatchOptions& options, int view) {
  if (!options.enabled || features_.empty() || cloud.size() == 0) return 0;
  std::vector<char> feature_tracked(features_.size(), 0), point_taken(cloud.size(), 0);
  for (const auto& [point, id] : tracked_) {
    if (point < 0 || static_cast<size_t>(point) >= cloud.size())
      throw std::out_of_range("accumulation: tracked point outside the cloud");
    point_taken[static_cast<size_t>(point)] = 1;
    feature_tracked[static_cast<size_t>(id)] = 1;
  }
  // The lost features as a cloud where the object's pose puts them.
  FeatureCloud lost;
  std::vector<int> ids;
  for (size_t f = 0; f < features_.size(); ++f) {
    if (feature_tracked[f] || features_[f].descriptor.empty()) continue;
    ids.push_back(static_cast<int>(f));
    lost.world.push_back(world_from_object * features_[f].in_object);
    lost.descriptors.push_back(features_[f].descriptor);
  }
  if (ids.empty()) return 0;
  int found = 0;
  for (const FeatureMatch& m : MatchGuided(lost, {}, cloud, Isometry3d::Identity(), options)) {
    if (point_taken[static_cast<size_t>(m.after)]) continue;
    point_taken[static_cast<size_t>(m.after)] = 1;
    const int id = ids[static_cast<size_t>(m.before)];
    ObjectFeature& f = features_[static_cast<size_t>(id)];
    f.image = cloud.image[static_cast<size_t>(m.after)];
    f.last_view = std::max(f.last_view, view);
    ++f.observations;
    tracked_.emplace_back(m.after, id);
    ++found;
  }
  return found;
}

std::vector<int> AccumulatedObject::TrackedPoints() const {
  std::vector<int> out;
  out.reserve(tracked_.size());
  for (const auto& [point, id] : tracked_) out.push_back(point);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace saccade
