#include "ui/status_file.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ui/recognition_panel.h"

namespace saccade::ui {

double FrameTimes::Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

void WriteStatusFile(const std::string& path, const ControllerState& state, const UiShared& shared,
                     const FrameTimes& frames) {
  using nlohmann::json;
  const LearningSnapshot* snap = state.snapshot.get();
  json hypotheses = json::array();
  for (const PlacedHypothesis& h : shared.placed)
    hypotheses.push_back({{"id", h.id},
                          {"x", h.screen.x},
                          {"y", h.screen.y},
                          {"points", h.points},
                          {"world", {h.world.x(), h.world.y(), h.world.z()}}});
  json recognition = json::object();
  if (snap) {
    for (int r = 0; r < kNumRepresentations; ++r) {
      const auto& a = snap->recognition[static_cast<size_t>(r)];
      if (a)
        recognition[RepresentationName(static_cast<Representation>(r))] = {{"answer", AnswerName(state, *a)},
                                                                           {"distance", a->distance}};
    }
  }
  json widgets = json::object(), rects = json::object();
  for (const auto& [name, at] : shared.widgets) widgets[name] = {at.x, at.y};
  for (const auto& [name, r] : shared.rects) rects[name] = r;
  json recheck = json::object();
  if (state.recheck)
    for (const ConfusionMatrix& m : *state.recheck) recheck[m.representation] = {m.correct, m.queries};
  json objects = json::array();
  for (const ObjectInfo& o : state.objects)
    objects.push_back({{"id", o.id}, {"name", o.name}, {"views", o.views}, {"features", o.features}});
  json table = nullptr;
  if (state.table) {
    const TableViewPlacement& at = shared.table_view;
    json on_table = json::array();
    for (const TableObject& o : state.table->objects) {
      json footprint = json::array();
      for (const Eigen::Vector2d& p : o.footprint) footprint.push_back({p.x(), p.y()});
      json object = {{"name", o.name}, {"mesh", o.mesh}, {"x", o.x},
                     {"y", o.y},       {"yaw", o.yaw},   {"footprint", footprint}};
      if (at.shown) {
        const ImVec2 p = at.ToScreen(o.x, o.y);
        object["screen"] = {p.x, p.y};
      }
      on_table.push_back(object);
    }
    const HandMove& m = state.hand_move;
    table = {{"objects", on_table},
             {"addable", state.table->addable},
             {"dragged", shared.dragged},
             {"hand_move",
              {{"object", m.object},
               {"x", m.x},
               {"y", m.y},
               {"yaw", m.yaw},
               {"stopped_by", m.stopped_by},
               {"let_go", m.let_go},
               {"warnings", m.warnings}}}};
    if (at.shown)
      table["view"] = {
          {"left", at.left}, {"top", at.top}, {"px_per_m", at.scale}, {"x_top", at.x_top}, {"y_left", at.y_left}};
  }
  const json doc = {{"generation", state.generation},
                    {"devices", state.devices_ready ? state.devices : ""},
                    {"step", snap ? StepName(snap->step) : "none"},
                    {"message", snap ? snap->message : ""},
                    {"session_error", snap ? snap->error : ""},
                    {"moves", snap ? snap->moves : 0},
                    {"validated_moves", snap ? snap->validated_moves : 0},
                    {"pushes", snap ? snap->pushes : 0},
                    {"accumulated", snap ? json(snap->accumulated) : json::array()},
                    {"chosen", snap ? snap->chosen : -1},
                    {"target", snap ? json{snap->target.x(), snap->target.y(), snap->target.z()} : json::array()},
                    {"selected", shared.selected_hypothesis},
                    {"busy", state.busy},
                    {"busy_with", state.busy_with},
                    {"waiting_for_teacher", state.waiting_for_teacher},
                    {"prompt", state.waiting_for_teacher ? state.request.prompt : ""},
                    {"error", state.error},
                    {"parameters_error", shared.parameters_error},
                    {"unsaved", state.unsaved},
                    {"last_saved", state.last_saved},
                    {"database", state.database},
                    {"objects", objects},
                    {"inspected", state.inspected},
                    {"recheck", recheck},
                    {"inspected_views", state.inspected_views ? state.inspected_views->size() : 0},
                    {"hypotheses", hypotheses},
                    {"widgets", widgets},
                    {"rects", rects},
                    {"recognition", recognition},
                    {"table", table},
                    {"frames",
                     {{"busy", frames.busy_ms.size()},
                      {"busy_median_ms", FrameTimes::Quantile(frames.busy_ms, 0.5)},
                      {"busy_p95_ms", FrameTimes::Quantile(frames.busy_ms, 0.95)},
                      {"idle", frames.idle_ms.size()},
                      {"idle_median_ms", FrameTimes::Quantile(frames.idle_ms, 0.5)},
                      {"drag", frames.drag_ms.size()},
                      {"drag_median_ms", FrameTimes::Quantile(frames.drag_ms, 0.5)}}}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << doc.dump(1) << "\n";
    if (!out) return;
  }
  std::rename(tmp.c_str(), path.c_str());
}

}  // namespace saccade::ui
