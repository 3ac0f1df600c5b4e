#pragma once
// X-means clustering (Pelleg & Moore, "X-means: Extending K-means with Efficient Estimation of the
// Number of Clusters", ICML 2000). Starting from one cluster, every cluster is tentatively split in
// two (2-means seeded along its principal axis, so the result is deterministic); a split is kept
// when the Bayesian information criterion of the two children, under the identical spherical
// Gaussian model of the paper, beats the parent's. Splitting and global k-means refinement
// alternate until no cluster splits or max_clusters is reached.

#include <Eigen/Core>
#include <vector>
#include "engine/util/option_fields.h"

namespace saccade {

struct XMeansOptions {
  int max_clusters = 24;       ///< upper bound on the number of clusters
  int min_cluster_points = 4;  ///< a split needing a child smaller than this is not tried
  int kmeans_iterations = 25;  ///< Lloyd iterations per k-means run
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("max_clusters", o.max_clusters, Range::AtLeast(1), "upper bound on the number of clusters");
    v.Field("min_cluster_points", o.min_cluster_points, Range::AtLeast(1),
            "a split needing a child smaller than this is not tried");
    v.Field("kmeans_iterations", o.kmeans_iterations, Range::AtLeast(1), "Lloyd iterations per k-means run");
  }
};

struct Clustering {
  std::vector<int> labels;               ///< cluster of each point
  std::vector<Eigen::Vector3d> centres;  ///< per cluster
  int size() const { return static_cast<int>(centres.size()); }
};

/// Pelleg & Moore's BIC of a clustering of `points` (higher is better).
double ClusteringBic(const std::vector<Eigen::Vector3d>& points, const Clustering& clustering);

/// Lloyd's k-means from the given centres.
Clustering KMeans(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d> centres, int iterations);

Clustering XMeans(const std::vector<Eigen::Vector3d>& points, const XMeansOptions& options);

}  // namespace saccade
