#include "engine/hypotheses/xmeans.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace saccade {

void XMeansOptions::Check() const { CheckRanges(*this, "x-means: "); }

double ClusteringBic(const std::vector<Eigen::Vector3d>& points, const Clustering& c) {
  constexpr double kDims = 3;
  const double r = static_cast<double>(points.size());
  const double k = c.size();
  if (r <= k) return -std::numeric_limits<double>::infinity();
  std::vector<double> count(c.centres.size(), 0.0);
  double sse = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const int l = c.labels[i];
    count[static_cast<size_t>(l)] += 1;
    sse += (points[i] - c.centres[static_cast<size_t>(l)]).squaredNorm();
  }
  // Maximum-likelihood variance of the identical spherical Gaussians, per dimension.
  const double variance = std::max(sse / (kDims * (r - k)), 1e-12);
  double log_likelihood = 0;
  for (double rn : count) {
    if (rn <= 0) continue;
    log_likelihood += rn * std::log(rn / r) - rn * kDims / 2 * std::log(2 * M_PI * variance);
  }
  log_likelihood -= kDims * (r - k) / 2;
  const double parameters = (k - 1) + kDims * k + 1;
  return log_likelihood - parameters / 2 * std::log(r);
}

Clustering KMeans(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d> centres, int iterations) {
  Clustering c;
  c.centres = std::move(centres);
  c.labels.assign(points.size(), 0);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (size_t i = 0; i < points.size(); ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::max();
      for (size_t j = 0; j < c.centres.size(); ++j) {
        const double d = (points[i] - c.centres[j]).squaredNorm();
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(j);
        }
      }
      if (c.labels[i] != best || it == 0) changed |= c.labels[i] != best;
      c.labels[i] = best;
    }
    std::vector<Eigen::Vector3d> sum(c.centres.size(), Eigen::Vector3d::Zero());
    std::vector<int> n(c.centres.size(), 0);
    for (size_t i = 0; i < points.size(); ++i) {
      sum[static_cast<size_t>(c.labels[i])] += points[i];
      ++n[static_cast<size_t>(c.labels[i])];
    }
    for (size_t j = 0; j < c.centres.size(); ++j) {
      if (n[j] > 0) c.centres[j] = sum[j] / n[j];
    }
    if (!changed && it > 0) break;
  }
  // Drop empty clusters, relabelling the rest.
  std::vector<int> n(c.centres.size(), 0);
  for (int l : c.labels) ++n[static_cast<size_t>(l)];
  std::vector<int> remap(c.centres.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (size_t j = 0; j < c.centres.size(); ++j) {
    if (n[j] > 0) {
      remap[j] = static_cast<int>(kept.size());
      kept.push_back(c.centres[j]);
    }
  }
  for (int& l : c.labels) l = remap[static_cast<size_t>(l)];
  c.centres = std::move(kept);
  return c;
}

namespace {

/// Tries to split one cluster in two; returns the two centres when the BIC prefers them.
bool TrySplit(const std::vector<Eigen::Vector3d>& members, const XMeansOptions& options, Eigen::Vector3d* a,
              Eigen::Vector3d* b) {
  if (static_cast<int>(members.size()) < 2 * options.min_cluster_points) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : members) mean += p;
  mean /= static_cast<double>(members.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : members) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(members.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2) * std::sqrt(std::max(eig.eigenvalues()(2), 0.0));
  if (axis.norm() < 1e-9) return false;
  Clustering parent;
  parent.centres = {mean};
  parent.labels.assign(members.size(), 0);
  const Clustering children = KMeans(members, {mean + axis, mean - axis}, options.kmeans_iterations);
  if (children.size() != 2) return false;
  int na = 0;
  for (int l : children.labels) na += l == 0;
  const int nb = static_cast<int>(members.size()) - na;
  if (na < options.min_cluster_points || nb < options.min_cluster_points) return false;
  if (ClusteringBic(members, children) <= ClusteringBic(members, parent)) return false;
  *a = children.centres[0];
  *b = children.centres[1];
  return true;
}

}  // namespace

Clustering XMeans(const std::vector<Eigen::Vector3d>& points, const XMeansOptions& options) {
  options.Check();
  Clustering c;
  if (points.empty()) return c;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  c.centres = {mean / static_cast<double>(points.size())};
  c.labels.assign(points.size(), 0);
  while (c.size() < options.max_clusters) {
    std::vector<std::vector<Eigen::Vector3d>> members(c.centres.size());
    for (size_t i = 0; i < points.size(); ++i) members[static_cast<size_t>(c.labels[i])].push_back(points[i]);
    std::vector<Eigen::Vector3d> next;
    bool split = false;
    for (size_t j = 0; j < c.centres.size(); ++j) {
      Eigen::Vector3d a, b;
      if (static_cast<int>(next.size() + (c.centres.size() - j)) < options.max_clusters &&
          TrySplit(members[j], options, &a, &b)) {
        next.push_back(a);
        next.push_back(b);
        split = true;
      } else {
        next.push_back(c.centres[j]);
      }
    }
    c = KMeans(points, next, options.kmeans_iterations);
    if (!split) break;
  }
  return c;
}

}  // namespace saccade
