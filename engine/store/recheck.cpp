#include "engine/store/recheck.h"

#include <map>
#include <set>

namespace saccade {

std::vector<ConfusionMatrix> RecheckRecognition(const ObjectStore& store, const RecognitionOptions& options,
                                                const std::function<void(double)>& progress) {
  const std::vector<ObjectInfo> objects = store.Objects();
  std::map<int64_t, size_t> row;
  for (size_t i = 0; i < objects.size(); ++i) row[objects[i].id] = i;
  struct Stored {
    int64_t object, id, group;
    bool accumulated;
    Appearance appearance;
  };
  std::map<std::string, std::vector<Stored>> by_representation;
  for (const ObjectInfo& o : objects) {
    for (ViewRecord& v : store.Views(o.id, false)) {
      // A photograph is its own recording; a session's views share theirs.
      const int64_t group = v.representation == "image" || v.session < 0 ? -v.id - 1 : v.session;
      by_representation[v.representation].push_back({o.id, v.id, group, v.accumulated, std::move(v.appearance)});
    }
  }
  // The work: one index per recording and representation.
  size_t total = 0, done = 0;
  for (const auto& [name, views] : by_representation) {
    std::set<int64_t> g;
    for (const Stored& v : views) g.insert(v.group);
    total += g.size();
  }
  std::vector<ConfusionMatrix> out;
  for (const char* representation : kRepresentationNames) {
    const auto it = by_representation.find(representation);
    if (it == by_representation.end()) continue;
    const std::vector<Stored>& views = it->second;
    ConfusionMatrix m;
    m.representation = representation;
    for (const ObjectInfo& o : objects) m.labels.push_back(o.name);
    m.labels.push_back("unknown");
    m.counts.assign(objects.size(), std::vector<int>(objects.size() + 1, 0));
    RecognitionOptions o = options;
    o.unknown_threshold = store.UnknownThreshold(representation);
    std::set<int64_t> groups;
    for (const Stored& v : views) groups.insert(v.group);
    for (int64_t group : groups) {
      RecognitionIndex index;
      std::set<int64_t> known;  // objects with a view outside the group
      for (const Stored& v : views) {
        if (v.group == group) continue;
        index.Add(v.object, v.id, v.group, v.appearance);
        known.insert(v.object);
      }
      for (const Stored& v : views) {
        if (v.group != group || v.accumulated) continue;
        if (!known.count(v.object)) {
          ++m.skipped;
          continue;
        }
        const RecognitionAnswer a = index.Recognise(v.appearance, o);
        const size_t answer = a.object >= 0 && !a.unknown && row.count(a.object) ? row[a.object] : objects.size();
        ++m.counts[row[v.object]][answer];
        ++m.queries;
        m.correct += answer == row[v.object];
      }
      if (progress) progress(static_cast<double>(++done) / static_cast<double>(total));
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace saccade
