#pragma once
// RANSAC (Fischler & Bolles 1981) over small estimator classes, in the manner of COLMAP's
// estimators/ and PCL's sample_consensus models. An estimator declares
//   using Model = ...;
//   using Datum = ...;                                      // optional; Eigen::Vector3d if absent
//   static constexpr int kSampleSize;                       // minimal sample
//   bool Fit(const std::array<Datum, kSampleSize>&, Model*) const;   // false: degenerate
//   double Residual(const Model&, const Datum&) const;               // metres
//   bool Refine(const std::vector<Datum>& inliers, Model*) const;    // least squares
// and Ransac() returns the model with the largest consensus, refined on all its inliers.
// The number of trials adapts to the inlier ratio found so far (for the requested confidence).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>
#include "engine/util/option_fields.h"
#include "engine/util/timing.h"

namespace saccade {

struct RansacOptions {
  double inlier_threshold = 0.008;   ///< metres: largest residual of an inlier
  int max_trials = 2000;             ///< upper bound on random samples
  int min_trials = 30;               ///< lower bound (the adaptive bound can be very small)
  double confidence = 0.999;         ///< probability of drawing one outlier-free sample
  int min_inliers = 10;              ///< fewer inliers than this is no fit
  uint64_t seed = 1;                 ///< the random stream: same seed, same result
  int local_optimisation_steps = 4;  ///< refit-and-recollect rounds on each new best model
  void Check() const {
    CheckRanges(*this, "ransac: ");
    if (min_trials > max_trials) throw std::invalid_argument("ransac: need min_trials <= max_trials");
  }
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("inlier_threshold", o.inlier_threshold, Range::Above(0), "metres from the model of an inlier");
    v.Field("max_trials", o.max_trials, Range::AtLeast(1), "upper bound on random samples");
    v.Field("min_trials", o.min_trials, Range::AtLeast(0), "lower bound (the adaptive bound can be very small)");
    v.Field("confidence", o.confidence, Range{0, 1, true, true}, "probability of drawing one outlier-free sample");
    v.Field("min_inliers", o.min_inliers, Range::AtLeast(1), "fewer inliers than this is no fit");
    v.Field("seed", o.seed, "the random stream");
    v.Field("local_optimisation_steps", o.local_optimisation_steps, Range::AtLeast(0),
            "refit-and-recollect rounds on each new best model");
  }
};

/// The data an estimator fits: its `Datum` type, or a 3-D point.
template <typename Estimator>
struct RansacDatum {
  using type = Eigen::Vector3d;
};
template <typename Estimator>
requires requires { typename Estimator::Datum; }
struct RansacDatum<Estimator> {
  using type = typename Estimator::Datum;
};

template <typename Model>
struct RansacReport {
  bool success = false;
  int trials = 0;
  std::vector<int> inliers;  ///< indices into the input
  Model model{};
  double ms = 0;
};

template <typename Estimator>
RansacReport<typename Estimator::Model> Ransac(const Estimator& estimator,
                                               const std::vector<typename RansacDatum<Estimator>::type>& points,
                                               const RansacOptions& options) {
  options.Check();
  using Model = typename Estimator::Model;
  using Datum = typename RansacDatum<Estimator>::type;
  constexpr int k = Estimator::kSampleSize;
  const auto t0 = SteadyClock::now();
  RansacReport<Model> report;
  const int n = static_cast<int>(points.size());
  if (n < std::max(k, options.min_inliers)) return report;
  std::mt19937_64 rng(options.seed);
  std::vector<int> best_inliers, inliers;
  Model best{};
  int needed = options.max_trials;
  for (int trial = 0; trial < std::min(needed, options.max_trials); ++trial) {
    ++report.trials;
    std::array<int, k> index{};
    for (int i = 0; i < k; ++i) {
      bool fresh = false;
      while (!fresh) {
        index[static_cast<size_t>(i)] = static_cast<int>(rng() % static_cast<uint64_t>(n));
        fresh = true;
        for (int j = 0; j < i; ++j) fresh = fresh && index[static_cast<size_t>(j)] != index[static_cast<size_t>(i)];
      }
    }
    std::array<Datum, k> sample;
    for (int i = 0; i < k; ++i)
      sample[static_cast<size_t>(i)] = points[static_cast<size_t>(index[static_cast<size_t>(i)])];
    Model model;
    if (!estimator.Fit(sample, &model)) continue;
    inliers.clear();
    for (int i = 0; i < n; ++i) {
      if (estimator.Residual(model, points[static_cast<size_t>(i)]) <= options.inlier_threshold) inliers.push_back(i);
    }
    if (inliers.size() > best_inliers.size()) {
      // Local optimisation (Chum, Matas & Kittler 2003): refit on the inliers and recollect them
      // while that gains inliers; a minimal sample of noisy points rarely fits a curved surface
      // well enough on its own.
      for (int step = 0; step < options.local_optimisation_steps; ++step) {
        std::vector<Datum> in;
        in.reserve(inliers.size());
        for (int i : inliers) in.push_back(points[static_cast<size_t>(i)]);
        Model refined = model;
        if (!estimator.Refine(in, &refined)) break;
        std::vector<int> more;
        for (int i = 0; i < n; ++i) {
          if (estimator.Residual(refined, points[static_cast<size_t>(i)]) <= options.inlier_threshold)
            more.push_back(i);
        }
        if (more.size() <= inliers.size()) break;
        inliers = std::move(more);
        model = refined;
      }
      best_inliers = inliers;
      best = model;
      const double w = static_cast<double>(inliers.size()) / n;
      const double p_good = std::pow(w, k);
      needed = p_good >= 1.0
                   ? options.min_trials
                   : std::max(options.min_trials,
                              static_cast<int>(std::ceil(std::log(1 - options.confidence) / std::log(1 - p_good))));
    }
  }
  if (static_cast<int>(best_inliers.size()) < options.min_inliers) return report;
  // Refine on the inliers, then re-collect them once with the refined model.
  std::vector<Datum> in;
  for (int i : best_inliers) in.push_back(points[static_cast<size_t>(i)]);
  Model refined = best;
  if (estimator.Refine(in, &refined)) {
    inliers.clear();
    for (int i = 0; i < n; ++i) {
      if (estimator.Residual(refined, points[static_cast<size_t>(i)]) <= options.inlier_threshold) inliers.push_back(i);
    }
    // The refit on all inliers estimates the model better than any minimal sample; keep it unless
    // it loses a tenth of the inliers (a sign that it slid off the structure).
    if (10 * inliers.size() >= 9 * best_inliers.size() && static_cast<int>(inliers.size()) >= options.min_inliers) {
      best = refined;
      best_inliers = inliers;
    }
  }
  report.success = static_cast<int>(best_inliers.size()) >= options.min_inliers;
  report.model = best;
  report.inliers = std::move(best_inliers);
  report.ms = MsSince(t0);
  return report;
}

}  // namespace saccade
