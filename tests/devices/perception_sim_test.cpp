// Perception scored against the simulator's ground truth (which the engine never sees): 20 random
// scenes of 5 YCB objects about 1 m in front of the head. Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <utility>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/perception.h"
#include "engine/session/learning.h"
#include "engine/util/data_dir.h"
#include "tests/support/aim.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {
namespace fs = std::filesystem;

/// Ground-truth label of an image position: the object id, or kIdBackground for anything else.
uint16_t Label(const cv::Mat& ids, cv::Point2f p) {
  const uint16_t id = test::IdAt(ids, p);
  return id > kIdBackground ? id : kIdBackground;
}

/// How near the truth a stereo point must be: `metres` + `of_depth` times its depth. The fovea's
/// three times longer focal length resolves depth three times finer.
struct Tolerance {
  double metres = 0.01, of_depth = 0.01;
};
constexpr Tolerance kPeripheralTolerance{0.01, 0.01}, kFovealTolerance{0.005, 0.005};

/// Whether a match's 3-D point lies within the tolerance of the true surface point at its left
/// pixel.
bool NearTruth(const StereoMatch& m, const CameraRender& left, const StereoGeometry& g,
               Tolerance tolerance = kPeripheralTolerance) {
  const int x = static_cast<int>(std::lround(m.left_px.x)), y = static_cast<int>(std::lround(m.left_px.y));
  const float depth = left.depth.at<float>(y, x);
  if (depth <= 0) return false;
  const Eigen::Vector3d truth = g.world_from_left * g.left.Unproject({m.left_px.x, m.left_px.y}, depth);
  return (truth - m.point_in_world).norm() <= tolerance.metres + tolerance.of_depth * depth;
}

/// The object's left interest points that both cameras see (the right camera's depth at the true
/// point's projection agrees), and of them those whose stereo match is near the truth (NearTruth):
/// the stereo stage's recall.
struct Recall {
  int visible = 0, found = 0;
  double Rate() const { return visible ? static_cast<double>(found) / visible : 0; }
};
Recall ObjectPointRecall(const StereoCloud& cloud, const StereoMatchReport& report, const CameraRender& left,
                         const CameraRender& right, const StereoGeometry& g,
                         Tolerance tolerance = kPeripheralTolerance) {
  std::vector<const StereoMatch*> match_of(cloud.left.keypoints.size(), nullptr);
  for (const StereoMatch& m : report.matches)
    if (m.left >= 0) match_of[static_cast<size_t>(m.left)] = &m;
  Recall r;
  for (size_t k = 0; k < cloud.left.keypoints.size(); ++k) {
    const cv::Point2f p = cloud.left.keypoints[k].pt;
    if (Label(left.ids, p) == kIdBackground) continue;
    const float depth = left.depth.at<float>(static_cast<int>(std::lround(p.y)), static_cast<int>(std::lround(p.x)));
    if (depth <= 0) continue;
    const Eigen::Vector3d in_left = g.left.Unproject({p.x, p.y}, depth);
    const Eigen::Vector3d in_right = g.right_from_left * in_left;
    const auto q = g.right.Project(in_right);
    if (!q) continue;
    const int u = static_cast<int>(std::lround(q->x())), v = static_cast<int>(std::lround(q->y()));
    if (u < 0 || v < 0 || u >= right.depth.cols || v >= right.depth.rows) continue;
    if (std::abs(right.depth.at<float>(v, u) - in_right.z()) > 0.005) continue;  // hidden from the right camera
    ++r.visible;
    r.found += match_of[k] && NearTruth(*match_of[k], left, g, tolerance);
  }
  return r;
}

/// How whole the textured objects' hypotheses are: per object with at least 20 matched points,
/// the share of its points in hypotheses that its largest one holds, and the hypotheses it is
/// the majority of. Fed one scene at a time: each hypothesis's points per label, then the scene.
struct Wholeness {
  double share_sum = 0;
  int objects = 0, majority_hypotheses = 0;
  std::map<uint16_t, int> in_hypotheses, largest, majorities;  // of the scene
  void AddHypothesis(const std::map<uint16_t, int>& count, uint16_t majority) {
    if (majority > kIdBackground) ++majorities[majority];
    for (auto [id, n] : count) {
      in_hypotheses[id] += n;
      largest[id] = std::max(largest[id], n);
    }
  }
  void EndScene(const std::map<uint16_t, int>& matched) {
    for (auto [id, n] : matched) {
      if (n < 20 || in_hypotheses[id] == 0) continue;
      ++objects;
      share_sum += static_cast<double>(largest[id]) / in_hypotheses[id];
      majority_hypotheses += majorities[id];
    }
    in_hypotheses.clear();
    largest.clear();
    majorities.clear();
  }
  double Share() const { return objects ? share_sum / objects : 0; }
  double PerObject() const { return objects ? static_cast<double>(majority_hypotheses) / objects : 0; }
};

/// The line search's recall, and the object points it adds: how many, how many correct.
struct LineSearchScore {
  Recall recall;
  int added = 0, correct = 0;
  double CorrectShare() const { return added ? static_cast<double>(correct) / added : 0; }
};

struct Totals {
  Recall recall, recall_along_line;
  // Of the objects that fill the foveal view; the line search at the session's foveal correlation
  // and at the periphery's.
  Recall foveal_recall;
  LineSearchScore foveal_line_search, foveal_line_search_at_peripheral_zncc;
  int foveal_matches = 0, foveal_correct = 0;
  int along_line_object_matches = 0, along_line_correct = 0;
  int matches = 0, correct_matches = 0;
  int object_matches = 0, correct_object_matches = 0;  // left end on an object
  int hypotheses = 0, pure_hypotheses = 0;
  int textured = 0, textured_found = 0;
  std::vector<double> foveal_points, peripheral_points;
  Wholeness whole;
};

/// The foveal pair's stereo matches scored as the peripheral ones (precision: both ends on the
/// same object or both on the background, the 3-D point near the truth) and its recall, without
/// the line search and with it at the session's foveal correlation and at the periphery's.
void ScoreFoveal(const StereoCloud& cloud, const CameraRender& left, const CameraRender& right, const StereoGeometry& g,
                 const StereoMatchOptions& matching, Totals& t) {
  for (const StereoMatch& m : cloud.stereo.matches) {
    ++t.foveal_matches;
    t.foveal_correct +=
        Label(left.ids, m.left_px) == Label(right.ids, m.right_px) && NearTruth(m, left, g, kFovealTolerance);
  }
  const Recall without = ObjectPointRecall(cloud, cloud.stereo, left, right, g, kFovealTolerance);
  t.foveal_recall.visible += without.visible;
  t.foveal_recall.found += without.found;
  const std::pair<double, LineSearchScore*> searches[] = {
      {LearningOptions{}.foveal_line_search_min_zncc, &t.foveal_line_search},
      {matching.line_search_min_zncc, &t.foveal_line_search_at_peripheral_zncc}};
  for (const auto& [min_zncc, score] : searches) {
    StereoMatchOptions along_line = matching;
    along_line.line_search = true;
    along_line.line_search_min_zncc = min_zncc;
    const StereoMatchReport with_line = MatchStereo(cloud.left, cloud.right, g, along_line);
    const Recall with = ObjectPointRecall(cloud, with_line, left, right, g, kFovealTolerance);
    score->recall.visible += with.visible;
    score->recall.found += with.found;
    for (const StereoMatch& m : with_line.matches) {
      if (m.right >= 0 || Label(left.ids, m.left_px) == kIdBackground) continue;
      ++score->added;
      score->correct += NearTruth(m, left, g, kFovealTolerance);
    }
  }
}

TEST(PerceptionOnSimulatedYcbScenes, MatchesHypothesesAndFovealGainAgainstGroundTruth) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const MeshLibrary& library = setup.library;
  ASSERT_GE(library.references().size(), 20u);
  const Head& head = setup.head;
  const Scene& base = setup.base;
  const JointState q = base.joints;
  const PerceptionOptions options;
  Totals t;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const LoadedScene scene = RandomScene(base, library, seed);
    SceneRenderer renderer(scene, head);
    const RenderedFrames frames = renderer.Render(q, true);
    const auto& pl = frames.cameras[Index(CameraId::kPeripheralLeft)];
    const auto& pr = frames.cameras[Index(CameraId::kPeripheralRight)];
    const StereoGeometry g = HeadStereo(head, q, false);
    const PeripheralPerception p = PerceivePeripheral(pl.color, pr.color, g, options);
    // Stereo matches: both ends on the same object (or both on the background) and the 3-D point
    // within 1 cm + 1 % of depth of the true surface point at the left pixel.
    std::vector<uint16_t> label(p.cloud.stereo.matches.size());
    std::map<uint16_t, int> per_object;
    for (size_t i = 0; i < p.cloud.stereo.matches.size(); ++i) {
      const StereoMatch& m = p.cloud.stereo.matches[i];
      label[i] = Label(pl.ids, m.left_px);
      const bool same = label[i] == Label(pr.ids, m.right_px);
      const bool close = NearTruth(m, pl, g);
      ++t.matches;
      t.correct_matches += same && close;
      if (label[i] > kIdBackground) {
        ++t.object_matches;
        t.correct_object_matches += same && close;
      }
      if (label[i] > kIdBackground) ++per_object[label[i]];
    }
    // The line search's gain (StereoMatchOptions::line_search, as the session's clouds that follow
    // the object use it): the same features matched again with it.
    StereoMatchOptions along_line = options.matching;
    along_line.line_search = true;
    const StereoMatchReport with_line = MatchStereo(p.cloud.left, p.cloud.right, g, along_line);
    const Recall without = ObjectPointRecall(p.cloud, p.cloud.stereo, pl, pr, g);
    const Recall with = ObjectPointRecall(p.cloud, with_line, pl, pr, g);
    t.recall.visible += without.visible;
    t.recall.found += without.found;
    t.recall_along_line.visible += with.visible;
    t.recall_along_line.found += with.found;
    for (const StereoMatch& m : with_line.matches) {
      if (m.right >= 0 || Label(pl.ids, m.left_px) == kIdBackground) continue;
      ++t.along_line_object_matches;
      t.along_line_correct += NearTruth(m, pl, g);
    }
    // Hypotheses with >= 10 points: >= 80 % of their points on one object (or the background).
    std::map<uint16_t, bool> has_majority;
    for (const Hypothesis& h : p.hypotheses.hypotheses) {
      std::map<uint16_t, int> count;
      for (int i : h.points) ++count[label[static_cast<size_t>(i)]];
      uint16_t best = 0;
      int best_n = 0;
      for (auto [l, n] : count)
        if (n > best_n) {
          best = l;
          best_n = n;
        }
      if (best > kIdBackground) has_majority[best] = true;
      t.whole.AddHypothesis(count, best);
      if (h.points.size() >= 10) {
        ++t.hypotheses;
        t.pure_hypotheses += best_n >= 0.8 * h.points.size();
      }
    }
    t.whole.EndScene(per_object);
    // Textured objects: those with >= 20 matched features.
    std::vector<std::pair<int, uint16_t>> textured;
    for (auto [id, n] : per_object) {
      if (n < 20) continue;
      ++t.textured;
      t.textured_found += has_majority[id];
      textured.emplace_back(n, id);
    }
    // Foveal gain: look at each textured object, count its foveal points where the
    // object fills the foveal view, beside their peripheral points.
    std::sort(textured.rbegin(), textured.rend());
    for (size_t k = 0; k < textured.size(); ++k) {
      const size_t object = static_cast<size_t>(textured[k].second - 2);
      const auto box = scene.meshes[object]->Bounds();
      const Eigen::Vector3d centre = scene.WorldFromObject(object) * Eigen::Vector3d(0, 0, 0.5 * box.max().z());
      const JointState look = test::AimFovealAt(head, q, centre);
      if (!head.model.LimitViolation(look).empty()) continue;
      const RenderedFrames fov = renderer.Render(look, true);
      const auto& fl = fov.cameras[Index(CameraId::kFovealLeft)];
      const double coverage = cv::countNonZero(fl.ids == textured[k].second) / static_cast<double>(fl.ids.total());
      if (coverage < 0.15) continue;  // does not fill the foveal view
      const StereoGeometry foveal_geometry = HeadStereo(head, look, true);
      const FovealPerception f =
          PerceiveFoveal(fl.color, fov.cameras[Index(CameraId::kFovealRight)].color, foveal_geometry, options);
      int on_object = 0;
      for (const auto& m : f.cloud.stereo.matches) on_object += Label(fl.ids, m.left_px) == textured[k].second;
      ScoreFoveal(f.cloud, fl, fov.cameras[Index(CameraId::kFovealRight)], foveal_geometry, options.matching, t);
      t.foveal_points.push_back(on_object);
      t.peripheral_points.push_back(textured[k].first);
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  const double match_rate = static_cast<double>(t.correct_matches) / t.matches;
  const double purity = static_cast<double>(t.pure_hypotheses) / t.hypotheses;
  const double found = static_cast<double>(t.textured_found) / t.textured;
  std::printf("[ measured ] stereo matches correct: %d of %d = %.2f %%\n", t.correct_matches, t.matches,
              100 * match_rate);
  std::printf("[ measured ] of them on objects: %d of %d = %.2f %% (the rest on the table and the backdrop)\n",
              t.correct_object_matches, t.object_matches,
              100.0 * t.correct_object_matches / std::max(1, t.object_matches));
  std::printf("[ measured ] hypotheses (>= 10 points) >= 80 %% pure: %d of %d = %.1f %%\n", t.pure_hypotheses,
              t.hypotheses, 100 * purity);
  std::printf("[ measured ] textured objects with a majority hypothesis: %d of %d = %.1f %%\n", t.textured_found,
              t.textured, 100 * found);
  std::printf("[ measured ] objects filling the foveal view: %zu; mean points foveal %.1f, peripheral %.1f (%.1fx)\n",
              t.foveal_points.size(), mean(t.foveal_points), mean(t.peripheral_points),
              mean(t.foveal_points) / std::max(1.0, mean(t.peripheral_points)));
  std::printf(
      "[ measured ] object points both cameras see with a correct stereo point: %.1f %% (%d), with the line search "
      "%.1f %%; of the line search's object matches correct: %d of %d = %.1f %%\n",
      100 * t.recall.Rate(), t.recall.visible, 100 * t.recall_along_line.Rate(), t.along_line_correct,
      t.along_line_object_matches, 100.0 * t.along_line_correct / std::max(1, t.along_line_object_matches));
  std::printf(
      "[ measured ] foveal stereo matches correct: %d of %d = %.2f %%; object points both foveal cameras see with a "
      "correct stereo point: %.1f %% (%d), with the line search %.1f %% (of its object matches correct: %d of %d = "
      "%.1f %%), at the periphery's correlation %.1f %% (%d of %d = %.1f %%)\n",
      t.foveal_correct, t.foveal_matches, 100.0 * t.foveal_correct / std::max(1, t.foveal_matches),
      100 * t.foveal_recall.Rate(), t.foveal_recall.visible, 100 * t.foveal_line_search.recall.Rate(),
      t.foveal_line_search.correct, t.foveal_line_search.added, 100 * t.foveal_line_search.CorrectShare(),
      100 * t.foveal_line_search_at_peripheral_zncc.recall.Rate(), t.foveal_line_search_at_peripheral_zncc.correct,
      t.foveal_line_search_at_peripheral_zncc.added, 100 * t.foveal_line_search_at_peripheral_zncc.CorrectShare());
  // X-means splits a surface evenly covered with points as readily as two objects side by side.
  std::printf(
      "[ measured ] textured objects: %d; of their points in hypotheses, in the largest one: %.1f %%; hypotheses "
      "whose majority each is: %.1f\n",
      t.whole.objects, 100 * t.whole.Share(), t.whole.PerObject());
  EXPECT_GE(match_rate, 0.97);
  // The detectors find an object's point in both images about half the time; the line search
  // finds most of the others along the epipolar line.
  EXPECT_GE(t.recall_along_line.Rate(), 1.4 * t.recall.Rate());
  EXPECT_GE(t.along_line_correct, 0.95 * t.along_line_object_matches);
  EXPECT_GE(t.foveal_correct, 0.97 * t.foveal_matches);
  EXPECT_GE(t.foveal_line_search.recall.Rate(), 1.2 * t.foveal_recall.Rate());
  EXPECT_GE(purity, 0.90);
  EXPECT_GE(found, 0.85);
  EXPECT_GE(t.foveal_points.size(), 6u);
  EXPECT_GE(mean(t.foveal_points), 3 * mean(t.peripheral_points));
}

}  // namespace
}  // namespace saccade::sim
