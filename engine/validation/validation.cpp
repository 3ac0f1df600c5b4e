#include "engine/validation/validation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <stdexcept>

#include "engine/hypotheses/perception.h"
#include "engine/util/timing.h"

namespace saccade {
namespace {

bool UmeyamaFit(const std::vector<const PointPair*>& pairs, Isometry3d* motion) {
  if (pairs.size() < 3) return false;
  Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = pairs[i]->before;
    dst.col(static_cast<Eigen::Index>(i)) = pairs[i]->after;
  }
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
  if (!m.allFinite()) return false;
  motion->matrix() = m;
  return true;
}

/// Sorts matches into the hypothesis's features that follow `motion` (confirmed) and the other
/// features that do (candidates). A feature must have moved: a planar push turns the object
/// about some vertical line, and what stands near that line (a neighbouring object) fits the
/// motion without moving.
/// Per point of `before`, whether it belongs to the hypothesis.
std::vector<char> HypothesisMask(const FeatureCloud& before, const std::vector<int>& hypothesis) {
  std::vector<char> in_hypothesis(before.size(), 0);
  for (int i : hypothesis) {
    if (i < 0 || static_cast<size_t>(i) >= before.size()) throw std::out_of_range("validation: hypothesis index");
    in_hypothesis[static_cast<size_t>(i)] = 1;
  }
  return in_hypothesis;
}

/// Whether a feature after the move stands within `radius` of `expected` (where the feature
/// `m.before` would be had it not moved; positions in the frame of `after_positions`) and
/// describes it at least as well as its match does: then "it stayed" explains the feature as
/// well as "it moved", and what moved is a look-alike feature of the moved object nearby (two
/// boxes of one brand side by side), not the feature itself.
bool StaticAlternative(const cv::Mat& before_descriptors, const std::vector<Eigen::Vector3d>& after_positions,
                       const cv::Mat& after_descriptors, const FeatureMatch& m, const Eigen::Vector3d& expected,
                       double radius) {
  const double r2 = radius * radius;
  const cv::Mat d = before_descriptors.row(m.before);
  for (size_t j = 0; j < after_positions.size(); ++j) {
    if (static_cast<int>(j) == m.after || (after_positions[j] - expected).squaredNorm() > r2) continue;
    if (cv::norm(d, after_descriptors.row(static_cast<int>(j)), cv::NORM_L2) <= m.distance) return true;
  }
  return false;
}

void Classify(const FeatureCloud& before, const std::vector<char>& in_hypothesis, const FeatureCloud& after,
              const std::vector<FeatureMatch>& matches, const Isometry3d& motion, const ValidationOptions& options,
              ValidationReport* report) {
  report->confirmed.clear();
  report->candidates.clear();
  const double threshold = options.rigid.ransac.inlier_threshold;
  for (const auto& m : matches) {
    const Eigen::Vector3d& x = before.world[static_cast<size_t>(m.before)];
    const Eigen::Vector3d& y = after.world[static_cast<size_t>(m.after)];
    const double moved = (y - x).norm();
    if ((motion * x - y).norm() > threshold || moved < options.rigid.min_motion || moved > options.max_motion) continue;
    if (StaticAlternative(before.descriptors, after.world, after.descriptors, m, x, threshold)) continue;
    (in_hypothesis[static_cast<size_t>(m.before)] ? report->confirmed : report->candidates).push_back(m);
  }
}

/// Given the object's motion: guided re-matching (when enabled), classification, a least-squares
/// refinement of the motion on the confirmed features, classification again, and the decision.
/// `matches` are descriptor matches found before the motion was known; guided matches take
/// precedence over them where the two disagree.
void ConfirmUnderMotion(const FeatureCloud& before, const std::vector<char>& in_hypothesis, const FeatureCloud& after,
                        const std::vector<FeatureMatch>& matches, const Isometry3d& motion,
                        const ValidationOptions& options, ValidationReport* report) {
  Isometry3d m = motion;
  for (int round = 0; round < 2; ++round) {
    std::vector<FeatureMatch> all = matches;
    if (options.guided.enabled) {
      all = MatchGuided(before, {}, after, m, options.guided);
      std::vector<char> used_before(before.size(), 0), used_after(after.size(), 0);
      for (const auto& g : all)
        used_before[static_cast<size_t>(g.before)] = used_after[static_cast<size_t>(g.after)] = 1;
      for (const auto& d : matches) {
        if (!used_before[static_cast<size_t>(d.before)] && !used_after[static_cast<size_t>(d.after)]) all.push_back(d);
      }
    }
    Classify(before, in_hypothesis, after, all, m, options, report);
    if (round == 1 || report->confirmed.size() < 3) break;
    std::vector<const PointPair*> ptrs;
    std::vector<PointPair> pairs;
    pairs.reserve(report->confirmed.size());
    for (const auto& c : report->confirmed)
      pairs.push_back({before.world[static_cast<size_t>(c.before)], after.world[static_cast<size_t>(c.after)]});
    for (const auto& p : pairs) ptrs.push_back(&p);
    Isometry3d refined;
    if (!UmeyamaFit(ptrs, &refined)) break;
    m = refined;
  }
  report->motion = m;
  report->support = static_cast<int>(report->confirmed.size());
  report->validated = static_cast<int>(report->confirmed.size()) >= options.min_hypothesis_support &&
                      static_cast<int>(report->confirmed.size() + report->candidates.size()) >= options.min_confirmed;
  if (!report->validated) {
    report->reason = std::to_string(report->confirmed.size()) + " features of the hypothesis and " +
                     std::to_string(report->candidates.size()) +
                     " of the rest of the cloud follow the motion found (needed: at least " +
                     std::to_string(options.min_hypothesis_support) + " of the hypothesis and " +
                     std::to_string(options.min_confirmed) + " in all)";
    report->confirmed.clear();
    report->candidates.clear();
  }
}

/// Whether the SFF counts the match `m` as a feature that moved: displaced from where the head's
/// motion alone puts it by more than `sff_epsilon` (and less than `max_motion`), and no feature
/// there that stayed describes it as well.
bool MovedUnderTheHead(const FeatureCloud& before, const FeatureCloud& after, const FeatureMatch& m,
                       const Isometry3d& after_from_before_camera, const ValidationOptions& options) {
  const Eigen::Vector3d expected = after_from_before_camera * before.in_camera[static_cast<size_t>(m.before)];
  const double moved = (after.in_camera[static_cast<size_t>(m.after)] - expected).norm();
  if (moved < options.sff_epsilon || moved > options.max_motion) return false;
  return !StaticAlternative(before.descriptors, after.in_camera, after.descriptors, m, expected, options.sff_epsilon);
}

/// SFF with guided matching: the features that moved (`report->confirmed`) give the object's
/// motion (RANSAC over them: a few wrong ones do not move it), and under it every feature of the
/// hypothesis is looked for where that motion puts it (options.guided); those found there that
/// moved, and were not matched yet, are confirmed too. What is confirmed is still what moved: the
/// motion only says where to look.
void AddGuidedMovedFeatures(const FeatureCloud& before, const std::vector<int>& hypothesis, const FeatureCloud& after,
                            const Isometry3d& after_from_before_camera, const ValidationOptions& options,
                            ValidationReport* report) {
  if (report->confirmed.size() < 3) return;
  std::vector<PointPair> pairs;
  pairs.reserve(report->confirmed.size());
  for (const auto& c : report->confirmed)
    pairs.push_back({before.world[static_cast<size_t>(c.before)], after.world[static_cast<size_t>(c.after)]});
  RigidMotionOptions rigid = options.rigid;
  rigid.ransac.min_inliers = 3;
  const RigidMotionReport motion = EstimateRigidMotion(pairs, rigid);
  if (!motion.found) return;
  std::vector<char> used_before(before.size(), 0), used_after(after.size(), 0);
  for (const auto& c : report->confirmed)
    used_before[static_cast<size_t>(c.before)] = used_after[static_cast<size_t>(c.after)] = 1;
  for (const auto& g : MatchGuided(before, hypothesis, after, motion.motion, options.guided)) {
    if (used_before[static_cast<size_t>(g.before)] || used_after[static_cast<size_t>(g.after)]) continue;
    if (!MovedUnderTheHead(before, after, g, after_from_before_camera, options)) continue;
    report->confirmed.push_back(g);
    used_before[static_cast<size_t>(g.before)] = used_after[static_cast<size_t>(g.after)] = 1;
  }
}

/// The RBMF over descriptor candidates, after guided matching under the motion found (`resolved`):
/// a feature that guided matching left unmatched (its ratio test refuses a feature with a
/// look-alike neighbour inside the gate, as a peripheral feature at a metre often has) keeps its
/// candidate that is an inlier of the motion. It moves with the object, which is what the paper's
/// RBMF confirms, and it is part of the evidence the motion was found from. Of several, the
/// nearest in descriptor (then in space); no point after the move is taken twice.
void KeepInliersGuidedMatchingMissed(const FeatureCloud& before, const FeatureCloud& after,
                                     const std::vector<PointPair>& pairs, const std::vector<FeatureMatch>& matches,
                                     const RigidMotionReport& motion, std::vector<FeatureMatch>* resolved) {
  std::vector<char> used_before(before.size(), 0), used_after(after.size(), 0);
  for (const auto& m : *resolved)
    used_before[static_cast<size_t>(m.before)] = used_after[static_cast<size_t>(m.after)] = 1;
  std::vector<int> inliers = motion.inliers;
  auto residual = [&](int i) {
    const PointPair& p = pairs[static_cast<size_t>(i)];
    return (motion.motion * p.before - p.after).norm();
  };
  std::sort(inliers.begin(), inliers.end(), [&](int a, int b) {
    const float da = matches[static_cast<size_t>(a)].distance, db = matches[static_cast<size_t>(b)].distance;
    return da != db ? da < db : residual(a) < residual(b);
  });
  for (int i : inliers) {
    const FeatureMatch& m = matches[static_cast<size_t>(i)];
    if (used_before[static_cast<size_t>(m.before)] || used_after[static_cast<size_t>(m.after)]) continue;
    resolved->push_back(m);
    used_before[static_cast<size_t>(m.before)] = used_after[static_cast<size_t>(m.after)] = 1;
  }
}

}  // namespace

FeatureCloud FeatureCloud::FromStereo(const StereoCloud& cloud) {
  FeatureCloud out;
  const auto& matches = cloud.stereo.matches;
  out.world.reserve(matches.size());
  out.in_camera.reserve(matches.size());
  out.image.reserve(matches.size());
  out.descriptors.create(static_cast<int>(matches.size()), cloud.left.descriptors.cols, CV_32F);
  for (size_t i = 0; i < matches.size(); ++i) {
    const StereoMatch& m = matches[i];
    out.world.push_back(m.point_in_world);
    out.in_camera.push_back(m.point_in_left);
    out.image.push_back(m.left_px);
    cloud.left.descriptors.row(m.left).copyTo(out.descriptors.row(static_cast<int>(i)));
  }
  out.left_gray = cloud.left.gray;
  out.right_gray = cloud.right.gray;
  return out;
}

void DescriptorMatchOptions::Check() const { CheckRanges(*this, "feature matching: "); }

std::vector<FeatureMatch> MatchFeatures(const cv::Mat& before, const cv::Mat& after, const std::vector<int>& subset,
                                        const DescriptorMatchOptions& options) {
  options.Check();
  std::vector<FeatureMatch> out;
  if (before.empty() || after.empty()) return out;
  if (before.cols != after.cols || before.type() != CV_32F || after.type() != CV_32F)
    throw std::invalid_argument("feature matching: descriptors must be CV_32F rows of equal length");
  std::vector<int> rows = subset;
  if (rows.empty()) {
    rows.resize(static_cast<size_t>(before.rows));
    for (int i = 0; i < before.rows; ++i) rows[static_cast<size_t>(i)] = i;
  }
  cv::Mat query(static_cast<int>(rows.size()), before.cols, CV_32F);
  for (size_t k = 0; k < rows.size(); ++k) {
    if (rows[k] < 0 || rows[k] >= before.rows) throw std::out_of_range("feature matching: subset index out of range");
    before.row(rows[k]).copyTo(query.row(static_cast<int>(k)));
  }
  // One matrix of all descriptor distances serves both directions (the mutual check).
  // Its rows are independent: computed in blocks in parallel, each written in place.
  cv::Mat distance(query.rows, after.rows, CV_32F);
  cv::parallel_for_(cv::Range(0, query.rows), [&](const cv::Range& r) {
    cv::Mat block = distance.rowRange(r.start, r.end);
    cv::batchDistance(query.rowRange(r.start, r.end), after, block, CV_32F, cv::noArray(), cv::NORM_L2);
  });
  std::vector<int> backward_best(static_cast<size_t>(after.rows), -1);
  if (options.mutual) {
    std::vector<float> column_best(static_cast<size_t>(after.rows), std::numeric_limits<float>::max());
    for (int q = 0; q < distance.rows; ++q) {
      const float* row = distance.ptr<float>(q);
      for (int j = 0; j < distance.cols; ++j) {
        if (row[j] < column_best[static_cast<size_t>(j)]) {
          column_best[static_cast<size_t>(j)] = row[j];
          backward_best[static_cast<size_t>(j)] = q;
        }
      }
    }
  }
  for (int q = 0; q < distance.rows; ++q) {
    const float* row = distance.ptr<float>(q);
    float d1 = std::numeric_limits<float>::max(), d2 = d1;
    int j1 = -1;
    for (int j = 0; j < distance.cols; ++j) {
      if (row[j] < d1) {
        d2 = d1;
        d1 = row[j];
        j1 = j;
      } else if (row[j] < d2) {
        d2 = row[j];
      }
    }
    if (j1 < 0 || d1 > options.max_descriptor_distance) continue;
    if (distance.cols > 1 && d1 >= options.ratio * d2) continue;
    if (options.mutual && backward_best[static_cast<size_t>(j1)] != q) continue;
    out.push_back({rows[static_cast<size_t>(q)], j1, d1});
  }
  return out;
}

void GuidedMatchOptions::Check() const { CheckRanges(*this, "guided matching: "); }

std::vector<FeatureMatch> MatchGuided(const FeatureCloud& before, const std::vector<int>& subset,
                                      const FeatureCloud& after, const Isometry3d& motion,
                                      const GuidedMatchOptions& options) {
  options.Check();
  std::vector<FeatureMatch> out;
  if (before.size() == 0 || after.size() == 0) return out;
  if (before.descriptors.cols != after.descriptors.cols)
    throw std::invalid_argument("guided matching: descriptors of different lengths");
  std::vector<int> rows = subset;
  if (rows.empty()) {
    rows.resize(before.size());
    for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int>(i);
  }
  const double r2 = options.radius * options.radius;
  // The best claim on each feature after the move.
  std::vector<int> claim(after.size(), -1);
  std::vector<float> claim_distance(after.size(), std::numeric_limits<float>::max());
  std::vector<FeatureMatch> best_of(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const int i = rows[k];
    if (i < 0 || static_cast<size_t>(i) >= before.size()) throw std::out_of_range("guided matching: subset index");
    const Eigen::Vector3d predicted = motion * before.world[static_cast<size_t>(i)];
    double best = std::numeric_limits<double>::max(), second = best;
    int best_j = -1;
    for (size_t j = 0; j < after.size(); ++j) {
      if ((after.world[j] - predicted).squaredNorm() > r2) continue;
      const double d = cv::norm(before.descriptors.row(i), after.descriptors.row(static_cast<int>(j)), cv::NORM_L2);
      if (d < best) {
        second = best;
        best = d;
        best_j = static_cast<int>(j);
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > options.max_descriptor_distance) continue;
    if (second < std::numeric_limits<double>::max() && best >= options.ratio * second) continue;
    best_of[k] = {i, best_j, static_cast<float>(best)};
    if (best < claim_distance[static_cast<size_t>(best_j)]) {
      claim_distance[static_cast<size_t>(best_j)] = static_cast<float>(best);
      claim[static_cast<size_t>(best_j)] = static_cast<int>(k);
    }
  }
  for (size_t k = 0; k < rows.size(); ++k) {
    if (best_of[k].after >= 0 && claim[static_cast<size_t>(best_of[k].after)] == static_cast<int>(k))
      out.push_back(best_of[k]);
  }
  return out;
}

bool RigidMotionEstimator::Fit(const std::array<PointPair, 3>& s, Isometry3d* motion) const {
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const double db = (s[static_cast<size_t>(i)].before - s[static_cast<size_t>(j)].before).norm();
      const double da = (s[static_cast<size_t>(i)].after - s[static_cast<size_t>(j)].after).norm();
      if (std::abs(db - da) > max_distance_change) return false;  // no rigid motion maps one onto the other
    }
  }
  // Nearly collinear samples leave the rotation about their line undetermined.
  const double area = 0.5 * (s[1].before - s[0].before).cross(s[2].before - s[0].before).norm();
  if (area < 1e-5) return false;  // m^2: e.g. a triangle of 1 cm height over a 2 cm base
  if (!UmeyamaFit({&s[0], &s[1], &s[2]}, motion)) return false;
  double moved = 0;
  for (const auto& p : s) moved += ((*motion) * p.before - p.before).norm();
  return moved / 3 >= min_motion;  // the static background is no object motion
}

double RigidMotionEstimator::Residual(const Isometry3d& motion, const PointPair& p) const {
  return (motion * p.before - p.after).norm();
}

bool RigidMotionEstimator::Refine(const std::vector<PointPair>& inliers, Isometry3d* motion) const {
  std::vector<const PointPair*> ptrs;
  ptrs.reserve(inliers.size());
  for (const auto& p : inliers) ptrs.push_back(&p);
  Isometry3d m;
  if (!UmeyamaFit(ptrs, &m)) return false;
  double moved = 0;
  for (const auto& p : inliers) moved += (m * p.before - p.before).norm();
  if (moved / static_cast<double>(inliers.size()) < min_motion) return false;
  *motion = m;
  return true;
}

RansacOptions RigidMotionOptions::DefaultRansac() {
  RansacOptions r;
  r.inlier_threshold = 0.01;
  r.max_trials = 1000;
  r.min_trials = 50;
  r.min_inliers = 5;
  r.local_optimisation_steps = 3;
  return r;
}

void RigidMotionOptions::Check() const {
  ransac.Check();
  CheckRanges(*this, "rigid motion: ");
}

RigidMotionReport EstimateRigidMotion(const std::vector<PointPair>& pairs, const RigidMotionOptions& options) {
  options.Check();
  const auto t0 = SteadyClock::now();
  RigidMotionEstimator estimator;
  estimator.min_motion = options.min_motion;
  estimator.max_distance_change = 2 * options.ransac.inlier_threshold;
  const auto r = Ransac(estimator, pairs, options.ransac);
  RigidMotionReport report;
  report.trials = r.trials;
  if (r.success) {
    double sq = 0, moved = 0;
    for (int i : r.inliers) {
      const PointPair& p = pairs[static_cast<size_t>(i)];
      sq += (r.model * p.before - p.after).squaredNorm();
      moved += (p.after - p.before).norm();
    }
    const double n = static_cast<double>(r.inliers.size());
    report.rms = std::sqrt(sq / n);
    report.mean_displacement = moved / n;
    report.motion = r.model;
    report.inliers = r.inliers;
    report.found = report.mean_displacement >= options.min_motion;
  }
  report.ms = MsSince(t0);
  return report;
}

const char* FilterName(ValidationFilter filter) {
  return filter == ValidationFilter::kRigidBodyMotion ? "rbmf" : "sff";
}

void ValidationOptions::Check() const {
  matching.Check();
  guided.Check();
  rigid.Check();
  CheckRanges(*this, "validation: ");
  if (!(max_motion > sff_epsilon) || !(max_motion > rigid.min_motion))
    throw std::invalid_argument("validation: max_motion must exceed sff_epsilon and rigid.min_motion");
}

ValidationReport ValidateHypothesis(const FeatureCloud& before, const std::vector<int>& hypothesis,
                                    const FeatureCloud& after, ValidationFilter filter,
                                    const Isometry3d& after_from_before_camera, const ValidationOptions& options,
                                    const std::vector<FeatureMatch>* all_matches) {
  options.Check();
  ValidationReport report;
  report.filter = filter;
  report.hypothesis_features = static_cast<int>(hypothesis.size());
  if (hypothesis.empty()) {
    report.reason = "the hypothesis has no features";
    return report;
  }
  const std::vector<char> in_hypothesis = HypothesisMask(before, hypothesis);
  auto t0 = SteadyClock::now();
  // RBMF: the whole cloud is matched, so that the features of the rest of the cloud that follow
  // the object's motion can become candidates (and an object split over several hypotheses moves
  // as one); SFF: the hypothesis only.
  std::vector<FeatureMatch> matches;
  if (all_matches) {
    for (const auto& m : *all_matches) {
      if (m.before < 0 || static_cast<size_t>(m.before) >= before.size() || m.after < 0 ||
          static_cast<size_t>(m.after) >= after.size())
        throw std::out_of_range("validation: a given match is outside the clouds");
      if (filter == ValidationFilter::kRigidBodyMotion || in_hypothesis[static_cast<size_t>(m.before)])
        matches.push_back(m);
    }
  } else {
    matches =
        MatchFeatures(before.descriptors, after.descriptors,
                      filter == ValidationFilter::kRigidBodyMotion ? std::vector<int>{} : hypothesis, options.matching);
  }
  for (const auto& m : matches) report.matched += in_hypothesis[static_cast<size_t>(m.before)];
  report.match_ms = MsSince(t0);
  t0 = SteadyClock::now();
  if (filter == ValidationFilter::kRigidBodyMotion) {
    // RANSAC over the hypothesis's matches (the paper's RBMF); the rest of the cloud then tells
    // which other features follow the same motion.
    // A match that did not move cannot be of the moved object (see Classify); leaving the static
    // background out of the sample raises the inlier ratio from a few percent (an object in the
    // whole foveal cloud) to most of the matches, which RANSAC needs to find the motion at all.
    std::vector<FeatureMatch> own_matches;
    if (options.candidates_per_feature > 1) {
      cv::Mat query(static_cast<int>(hypothesis.size()), before.descriptors.cols, CV_32F);
      for (size_t k = 0; k < hypothesis.size(); ++k)
        before.descriptors.row(hypothesis[k]).copyTo(query.row(static_cast<int>(k)));
      std::vector<std::vector<cv::DMatch>> knn;
      cv::BFMatcher(cv::NORM_L2).knnMatch(query, after.descriptors, knn, options.candidates_per_feature);
      for (const auto& list : knn) {
        for (const auto& d : list) {
          if (d.distance <= options.matching.max_descriptor_distance)
            own_matches.push_back({hypothesis[static_cast<size_t>(d.queryIdx)], d.trainIdx, d.distance});
        }
      }
    } else {
      for (const auto& m : matches)
        if (in_hypothesis[static_cast<size_t>(m.before)]) own_matches.push_back(m);
    }
    std::vector<PointPair> own;
    std::vector<FeatureMatch> own_sampled;  // the match of each pair of `own`
    for (const auto& m : own_matches) {
      const PointPair p{before.world[static_cast<size_t>(m.before)], after.world[static_cast<size_t>(m.after)]};
      const double moved = (p.after - p.before).norm();
      if (moved >= options.rigid.min_motion && moved <= options.max_motion) {
        own.push_back(p);
        own_sampled.push_back(m);
      }
    }
    RigidMotionOptions rigid = options.rigid;
    rigid.ransac.min_inliers = options.min_hypothesis_support;
    const RigidMotionReport motion = EstimateRigidMotion(own, rigid);
    if (!motion.found) {
      report.reason = "no rigid motion of at least " + std::to_string(options.min_hypothesis_support) + " of the " +
                      std::to_string(own.size()) + " matched features of the hypothesis (did the object move?)";
      report.filter_ms = MsSince(t0);
      return report;
    }
    if (options.candidates_per_feature > 1) {
      // The candidates served to find the motion; under it, each hypothesis feature is matched
      // again where the motion puts it (guided matching, with its ratio test among the features
      // there: a look-alike feature of a neighbouring object is no match).
      GuidedMatchOptions guided = options.guided;
      guided.radius = options.rigid.ransac.inlier_threshold;
      std::vector<FeatureMatch> resolved = MatchGuided(before, hypothesis, after, motion.motion, guided);
      KeepInliersGuidedMatchingMissed(before, after, own, own_sampled, motion, &resolved);
      std::vector<char> used_after(after.size(), 0);
      for (const auto& m : resolved) used_after[static_cast<size_t>(m.after)] = 1;
      for (const auto& m : matches) {
        if (!in_hypothesis[static_cast<size_t>(m.before)] && !used_after[static_cast<size_t>(m.after)])
          resolved.push_back(m);
      }
      ConfirmUnderMotion(before, in_hypothesis, after, resolved, motion.motion, options, &report);
    } else {
      ConfirmUnderMotion(before, in_hypothesis, after, matches, motion.motion, options, &report);
    }
  } else {
    for (const auto& m : matches)
      if (MovedUnderTheHead(before, after, m, after_from_before_camera, options)) report.confirmed.push_back(m);
    if (options.guided.enabled)
      AddGuidedMovedFeatures(before, hypothesis, after, after_from_before_camera, options, &report);
    report.validated = static_cast<int>(report.confirmed.size()) >= options.min_confirmed;
    if (!report.validated) {
      report.reason = std::to_string(report.confirmed.size()) + " of the " + std::to_string(matches.size()) +
                      " matched features moved (at least " + std::to_string(options.min_confirmed) +
                      " needed): nothing moved";
      report.confirmed.clear();
    }
  }
  report.filter_ms = MsSince(t0);
  return report;
}

ValidationReport ValidateUnderMotion(const FeatureCloud& before, const std::vector<int>& hypothesis,
                                     const FeatureCloud& after, const Isometry3d& motion,
                                     const ValidationOptions& options) {
  options.Check();
  ValidationReport report;
  report.filter = ValidationFilter::kRigidBodyMotion;
  report.under_known_motion = true;
  report.hypothesis_features = static_cast<int>(hypothesis.size());
  if (hypothesis.empty()) {
    report.reason = "the hypothesis has no features";
    return report;
  }
  const std::vector<char> in_hypothesis = HypothesisMask(before, hypothesis);
  const auto t0 = SteadyClock::now();
  ValidationOptions guided = options;
  guided.guided.enabled = true;
  ConfirmUnderMotion(before, in_hypothesis, after, {}, motion, guided, &report);
  report.matched = static_cast<int>(report.confirmed.size());  // (all of the hypothesis)
  report.filter_ms = MsSince(t0);
  return report;
}

std::optional<PlaneModel> PlaneInCloud(const FeatureCloud& cloud, const PlaneModel& prior, double threshold,
                                       int min_points) {
  std::vector<double> offsets;
  for (const Eigen::Vector3d& x : cloud.world) {
    const double offset = prior.normal.dot(x);
    if (std::abs(offset - prior.offset) <= threshold) offsets.push_back(offset);
  }
  if (offsets.empty() || static_cast<int>(offsets.size()) < min_points) return std::nullopt;
  const auto mid = offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2);
  std::nth_element(offsets.begin(), mid, offsets.end());
  PlaneModel plane = prior;
  plane.offset = *mid;
  return plane;
}

void DropOnPlane(const FeatureCloud& after, const PlaneModel& plane, double band, ValidationReport& report) {
  const auto on_plane = [&](const FeatureMatch& m) {
    return std::abs(plane.normal.dot(after.world[static_cast<size_t>(m.after)]) - plane.offset) <= band;
  };
  std::erase_if(report.confirmed, on_plane);
  std::erase_if(report.candidates, on_plane);
}

}  // namespace saccade
