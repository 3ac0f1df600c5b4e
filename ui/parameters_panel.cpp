#include "ui/parameters_panel.h"

#include <exception>

namespace saccade::ui {
namespace {

// One editor per field type; the field's name is its label.
void F(const char* name, int& v) { ImGui::InputInt(name, &v); }
void F(const char* name, double& v) { ImGui::InputDouble(name, &v, 0, 0, "%.6g"); }
void F(const char* name, float& v) { ImGui::InputFloat(name, &v, 0, 0, "%.6g"); }
void F(const char* name, bool& v) { ImGui::Checkbox(name, &v); }
void F(const char* name, uint64_t& v) { ImGui::InputScalar(name, ImGuiDataType_U64, &v); }
#define FIELD(s, f) F(#f, (s).f)

void Edit(const char* name, RansacOptions& o) {
  if (!ImGui::TreeNode(name)) return;
  FIELD(o, inlier_threshold);
  FIELD(o, max_trials);
  FIELD(o, min_trials);
  FIELD(o, confidence);
  FIELD(o, min_inliers);
  FIELD(o, seed);
  FIELD(o, local_optimisation_steps);
  ImGui::TreePop();
}

void Edit(const char* name, GuidedMatchOptions& o) {
  if (!ImGui::TreeNode(name)) return;
  FIELD(o, enabled);
  FIELD(o, radius);
  FIELD(o, max_descriptor_distance);
  FIELD(o, ratio);
  ImGui::TreePop();
}

/// Every option of a session, struct by struct (engine headers document each field).
void EditAll(LearningOptions& o) {
  if (ImGui::TreeNode("perception: interest points (InterestPointOptions)")) {
    auto& p = o.perception.points;
    FIELD(p, harris_max_corners);
    FIELD(p, harris_quality);
    FIELD(p, harris_min_distance);
    FIELD(p, harris_block_size);
    FIELD(p, harris_k);
    FIELD(p, harris_size);
    FIELD(p, use_mser);
    FIELD(p, mser_delta);
    FIELD(p, mser_min_area);
    FIELD(p, mser_downsample);
    FIELD(p, mser_max_area);
    FIELD(p, mser_max_variation);
    FIELD(p, mser_max_size);
    FIELD(p, mser_merge_distance);
    FIELD(p, border);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("perception: stereo matching (StereoMatchOptions)")) {
    auto& m = o.perception.matching;
    FIELD(m, epipolar_band);
    FIELD(m, min_depth);
    FIELD(m, max_depth);
    FIELD(m, ratio);
    FIELD(m, max_descriptor_distance);
    FIELD(m, mutual);
    FIELD(m, zncc_check);
    FIELD(m, zncc_half_window);
    FIELD(m, min_zncc);
    FIELD(m, subpixel);
    FIELD(m, snap_to_epipolar);
    FIELD(m, edge_half_window);
    FIELD(m, max_half_disagreement);
    FIELD(m, min_half_zncc);
    FIELD(m, min_half_peak_margin);
    FIELD(m, half_peak_distance);
    FIELD(m, max_reprojection_error);
    FIELD(m, min_support);
    FIELD(m, support_radius);
    FIELD(m, disparity_gradient_limit);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("perception: hypotheses (HypothesisOptions, XMeansOptions)")) {
    auto& h = o.perception.hypotheses;
    FIELD(h, surface_threshold);
    FIELD(h, min_surface_points);
    FIELD(h, ransac_trials);
    FIELD(h, connect_radius);
    FIELD(h, table_threshold);
    FIELD(h, min_table_points);
    FIELD(h, min_table_extent);
    FIELD(h, below_table_margin);
    FIELD(h, min_cluster_points);
    FIELD(h, min_cluster_density);
    FIELD(h, min_part_points);
    FIELD(h, split_surfaces);
    FIELD(h, seed);
    F("xmeans.max_clusters", h.xmeans.max_clusters);
    F("xmeans.min_cluster_points", h.xmeans.min_cluster_points);
    F("xmeans.kmeans_iterations", h.xmeans.kmeans_iterations);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("validation (ValidationOptions)")) {
    auto& v = o.validation;
    F("matching.ratio", v.matching.ratio);
    F("matching.mutual", v.matching.mutual);
    F("matching.max_descriptor_distance", v.matching.max_descriptor_distance);
    Edit("guided", v.guided);
    Edit("rigid.ransac", v.rigid.ransac);
    F("rigid.min_motion", v.rigid.min_motion);
    FIELD(v, sff_epsilon);
    FIELD(v, max_motion);
    FIELD(v, min_confirmed);
    FIELD(v, min_hypothesis_support);
    FIELD(v, candidates_per_feature);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("accumulation, gaze, change, hue")) {
    F("accumulation.merge_radius", o.accumulation.merge_radius);
    F("accumulation.merge_descriptor_distance", o.accumulation.merge_descriptor_distance);
    auto& g = o.look.gaze;
    F("gaze.max_iterations", g.max_iterations);
    F("gaze.damping", g.damping);
    F("gaze.tolerance_px", g.tolerance_px);
    F("gaze.tolerance_rad", g.tolerance_rad);
    F("gaze.reachable_px", g.reachable_px);
    F("gaze.min_distance", g.min_distance);
    F("gaze.max_step", g.max_step);
    F("gaze.virtual_weight", g.virtual_weight);
    F("look.move_when_unreachable_within_px", o.look.move_when_unreachable_within_px);
    F("change.threshold", o.change.threshold);
    F("change.opening", o.change.opening);
    F("change.min_area", o.change.min_area);
    F("hue.bins", o.hue.bins);
    F("hue.ellipse_sigmas", o.hue.ellipse_sigmas);
    F("hue.min_saturation", o.hue.min_saturation);
    F("hue.chroma_bins", o.hue.chroma_bins);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("session (LearningOptions)")) {
    FIELD(o, pushes);
    FIELD(o, foveal_rbmf);
    FIELD(o, foveal_sff);
    FIELD(o, max_hint_distance);
    FIELD(o, peripheral_under_foveal_motion);
    FIELD(o, peripheral_candidates);
    FIELD(o, transfer_radius);
    Edit("transfer", o.transfer);
    FIELD(o, min_tracked_features);
    FIELD(o, min_moved_points);
    FIELD(o, max_posture_change);
    FIELD(o, find_lost_by_change);
    FIELD(o, lost_change_margin);
    FIELD(o, recognition_radius);
    FIELD(o, recognise_near_hypothesis);
    FIELD(o, recognition_fixation_radius);
    FIELD(o, recognition_fixation_height);
    FIELD(o, recognition_min_points);
    FIELD(o, recognition_min_confirmed);
    FIELD(o, recognise_unconfirmed);
    FIELD(o, segment_plain);
    FIELD(o, segment_grid);
    FIELD(o, segment_patch);
    FIELD(o, segment_max_points);
    FIELD(o, segment_max_hue_distance);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("plain objects' segment (ParallaxOptions)")) {
    ParallaxOptions& p = o.segment;
    FIELD(p, downsample);
    FIELD(p, patch);
    FIELD(p, min_texture);
    FIELD(p, height_step);
    FIELD(p, max_height);
    FIELD(p, table_tolerance);
    FIELD(p, min_height);
    FIELD(p, margin);
    FIELD(p, opening);
    FIELD(p, search_radius);
    FIELD(p, object_radius);
    FIELD(p, interior_reach);
    FIELD(p, min_above);
    FIELD(p, min_area);
    FIELD(p, max_fraction);
    ImGui::TreePop();
  }
}
#undef FIELD

}  // namespace

void ParametersPanel::Draw(PanelContext& c) {
  if (!initialised_) edit_ = c.shared.parameters, initialised_ = true;
  LearningOptions& o = edit_;
  ImGui::Columns(3, "parameters", false);
  ImGui::PushItemWidth(140);
  ImGui::TextDisabled("session");
  ImGui::InputInt("teacher moves", &o.pushes);
  MarkField(c.shared, "pushes");
  ImGui::Checkbox("foveal RBMF", &o.foveal_rbmf);
  ImGui::SameLine();
  ImGui::Checkbox("foveal SFF", &o.foveal_sff);
  ImGui::Checkbox("follow an untracked move by the change", &o.find_lost_by_change);
  ImGui::Checkbox("segment plain objects", &o.segment_plain);
  ImGui::InputInt("min tracked features", &o.min_tracked_features);
  ImGui::NextColumn();
  ImGui::TextDisabled("validation");
  ImGui::InputDouble("SFF epsilon (m)", &o.validation.sff_epsilon, 0.001, 0.01, "%.4f");
  ImGui::InputDouble("max motion (m)", &o.validation.max_motion, 0.01, 0.05, "%.3f");
  ImGui::InputInt("min confirmed", &o.validation.min_confirmed);
  ImGui::InputInt("RBMF RANSAC trials", &o.validation.rigid.ransac.max_trials);
  ImGui::InputDouble("RBMF inlier threshold (m)", &o.validation.rigid.ransac.inlier_threshold, 0.001, 0.01, "%.4f");
  ImGui::NextColumn();
  ImGui::TextDisabled("recognition of the initial hypothesis");
  ImGui::Checkbox("near the peripheral hypothesis", &o.recognise_near_hypothesis);
  ImGui::InputDouble("radius (m)", &o.recognition_radius, 0.005, 0.02, "%.3f");
  ImGui::InputDouble("fixation radius (m)", &o.recognition_fixation_radius, 0.01, 0.05, "%.3f");
  ImGui::InputDouble("fixation height (m)", &o.recognition_fixation_height, 0.01, 0.05, "%.3f");
  ImGui::PopItemWidth();
  ImGui::Columns(1);
  const bool apply = ImGui::Button("Apply to the next session");
  Mark(c.shared, "apply_parameters");
  if (apply) {
    try {
      o.Check();
      c.shared.parameters = o;
      c.shared.parameters_error.clear();
    } catch (const std::exception& e) {
      c.shared.parameters_error = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) {
    o = LearningOptions{};
  }
  ImGui::SameLine();
  if (ImGui::Button("Undo edits")) o = c.shared.parameters;
  if (!c.shared.parameters_error.empty()) {
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
    ImGui::TextWrapped("not applied: %s", c.shared.parameters_error.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::BeginChild("##every", {0, 0}, false);
  ImGui::PushItemWidth(160);
  if (ImGui::TreeNode("every option")) {
    EditAll(o);
    ImGui::TreePop();
  }
  ImGui::PopItemWidth();
  ImGui::EndChild();
}

}  // namespace saccade::ui
