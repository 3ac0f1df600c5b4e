#include "engine/hypotheses/hypotheses.h"
#include "engine/util/timing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace saccade {

const char* SurfaceName(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kPlane:
      return "plane";
    case SurfaceKind::kSphere:
      return "sphere";
    case SurfaceKind::kCylinder:
      return "cylinder";
    case SurfaceKind::kCluster:
      return "cluster";
    case SurfaceKind::kFoveal:
      return "foveal";
  }
  return "?";
}

void HypothesisOptions::Check() const {
  if (!(up.norm() > 0.5)) throw std::invalid_argument("hypotheses: up must be a direction");
  CheckRanges(*this, "hypotheses: ");
  xmeans.Check();
}

namespace {

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3d>& cloud, const std::vector<int>& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += cloud[static_cast<size_t>(i)];
  return idx.empty() ? c : Eigen::Vector3d(c / static_cast<double>(idx.size()));
}

double Density(const std::vector<Eigen::Vector3d>& cloud, const std::vector<int>& idx) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int i : idx) {
    lo = lo.cwiseMin(cloud[static_cast<size_t>(i)]);
    hi = hi.cwiseMax(cloud[static_cast<size_t>(i)]);
  }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(0.0) + Eigen::Vector3d::Constant(0.01);
  return static_cast<double>(idx.size()) / extent.prod();
}

/// Groups of `members` (indices into `pts`) connected by steps of at most `radius`.
std::vector<std::vector<int>> ConnectedGroups(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& members,
                                              double radius) {
  const size_t n = members.size();
  std::vector<char> seen(n, 0);
  std::vector<std::vector<int>> groups;
  const double r2 = radius * radius;
  for (size_t seed = 0; seed < n; ++seed) {
    if (seen[seed]) continue;
    std::vector<size_t> stack = {seed};
    std::vector<int> group;
    seen[seed] = 1;
    while (!stack.empty()) {
      const size_t a = stack.back();
      stack.pop_back();
      group.push_back(members[a]);
      for (size_t b = 0; b < n; ++b) {
        if (!seen[b] &&
            (pts[static_cast<size_t>(members[a])] - pts[static_cast<size_t>(members[b])]).squaredNorm() <= r2) {
          seen[b] = 1;
          stack.push_back(b);
        }
      }
    }
    groups.push_back(std::move(group));
  }
  return groups;
}

std::vector<int> LargestComponent(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& members,
                                  double radius) {
  std::vector<int> best;
  for (auto& g : ConnectedGroups(pts, members, radius)) {
    if (g.size() > best.size()) best = std::move(g);
  }
  return best;
}

template <typename Estimator>
RansacReport<typename Estimator::Model> Fit(const Estimator& e, const std::vector<Eigen::Vector3d>& pts,
                                            double threshold, int min_inliers, int trials, uint64_t seed) {
  RansacOptions o;
  o.inlier_threshold = threshold;
  o.min_inliers = min_inliers;
  o.max_trials = trials;
  o.min_trials = std::min(trials, 200);
  o.seed = seed;
  return Ransac(e, pts, o);
}

}  // namespace

HypothesisReport GenerateHypotheses(const std::vector<Eigen::Vector3d>& cloud, const HypothesisOptions& options) {
  options.Check();
  const auto t0 = SteadyClock::now();
  HypothesisReport report;
  const Eigen::Vector3d up = options.up.normalized();
  std::vector<int> active(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) active[i] = static_cast<int>(i);
  auto subset = [&](const std::vector<int>& idx) {
    std::vector<Eigen::Vector3d> out;
    out.reserve(idx.size());
    for (int i : idx) out.push_back(cloud[static_cast<size_t>(i)]);
    return out;
  };

  // 1. The supporting table: horizontal planes by decreasing consensus, the lowest wide one wins.
  {
    HorizontalPlaneEstimator horizontal;
    horizontal.up = up;
    Eigen::Vector3d u =
        (std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(up).normalized();
    const Eigen::Vector3d v = up.cross(u);
    std::vector<int> candidates = active;
    for (int attempt = 0; attempt < 6 && static_cast<int>(candidates.size()) >= options.min_table_points; ++attempt) {
      const auto fit = Fit(horizontal, subset(candidates), options.table_threshold, options.min_table_points, 200,
                           options.seed + static_cast<uint64_t>(attempt));
      if (!fit.success) break;
      double ulo = 1e9, uhi = -1e9, vlo = 1e9, vhi = -1e9;
      std::vector<int> inliers;
      for (int k : fit.inliers) {
        const Eigen::Vector3d& x = cloud[static_cast<size_t>(candidates[static_cast<size_t>(k)])];
        ulo = std::min(ulo, u.dot(x));
        uhi = std::max(uhi, u.dot(x));
        vlo = std::min(vlo, v.dot(x));
        vhi = std::max(vhi, v.dot(x));
        inliers.push_back(candidates[static_cast<size_t>(k)]);
      }
      const bool wide = uhi - ulo >= options.min_table_extent && vhi - vlo >= options.min_table_extent;
      if (wide && (!report.table.found || fit.model.offset < report.table.plane.offset)) {
        report.table.found = true;
        report.table.plane = fit.model;
        report.table.points = inliers;
      }
      std::vector<char> out(cloud.size(), 0);
      for (int i2 : inliers) out[static_cast<size_t>(i2)] = 1;
      std::vector<int> rest;
      for (int i2 : candidates)
        if (!out[static_cast<size_t>(i2)]) rest.push_back(i2);
      candidates = std::move(rest);
    }
    if (report.table.found) {
      std::vector<char> table(cloud.size(), 0);
      for (int i2 : report.table.points) table[static_cast<size_t>(i2)] = 1;
      std::vector<int> rest;
      for (int i2 : active) {
        const double height = up.dot(cloud[static_cast<size_t>(i2)]) - report.table.plane.offset;
        if (table[static_cast<size_t>(i2)]) continue;
        if (height > -options.below_table_margin) {
          rest.push_back(i2);
        } else {
          report.unassigned.push_back(i2);  // below the table: not an object on it
        }
      }
      active = std::move(rest);
    }
  }

  // 2. Surfaces, largest consensus first, until none has enough inliers.
  std::vector<Hypothesis> surfaces;
  PlaneEstimator plane;
  SphereEstimator sphere;
  UprightCylinderEstimator cylinder;
  cylinder.up = up;
  for (int round = 0; static_cast<int>(active.size()) >= options.min_surface_points; ++round) {
    const std::vector<Eigen::Vector3d> pts = subset(active);
    const uint64_t seed = options.seed * 7919 + static_cast<uint64_t>(round);
    const auto p = Fit(plane, pts, options.surface_threshold, options.min_surface_points, options.ransac_trials, seed);
    const auto s =
        Fit(sphere, pts, options.surface_threshold, options.min_surface_points, options.ransac_trials, seed + 1);
    const auto c =
        Fit(cylinder, pts, options.surface_threshold, options.min_surface_points, options.ransac_trials, seed + 2);
    ++report.surface_rounds;
    const std::vector<int> pc =
        p.success ? LargestComponent(pts, p.inliers, options.connect_radius) : std::vector<int>();
    const std::vector<int> sc =
        s.success ? LargestComponent(pts, s.inliers, options.connect_radius) : std::vector<int>();
    const std::vector<int> cc =
        c.success ? LargestComponent(pts, c.inliers, options.connect_radius) : std::vector<int>();
    Hypothesis h;
    const std::vector<int>* inliers = nullptr;
    // A curved model must explain clearly more than the plane (a large cylinder or sphere also
    // fits a flat face within the threshold): the simpler model wins near-ties.
    const double plane_bar = 1.1 * static_cast<double>(pc.size());
    if (static_cast<double>(cc.size()) > plane_bar && cc.size() >= sc.size()) {
      h.kind = SurfaceKind::kCylinder;
      h.cylinder = c.model;
      inliers = &cc;
    } else if (static_cast<double>(sc.size()) > plane_bar) {
      h.kind = SurfaceKind::kSphere;
      h.sphere = s.model;
      inliers = &sc;
    } else {
      h.kind = SurfaceKind::kPlane;
      h.plane = p.model;
      inliers = &pc;
    }
    if (static_cast<int>(inliers->size()) < options.min_surface_points) break;
    std::vector<char> taken(active.size(), 0);
    for (int k : *inliers) {
      taken[static_cast<size_t>(k)] = 1;
      h.points.push_back(active[static_cast<size_t>(k)]);
    }
    std::vector<int> rest;
    for (size_t k = 0; k < active.size(); ++k) {
      if (!taken[k]) rest.push_back(active[k]);
    }
    active = std::move(rest);
    surfaces.push_back(std::move(h));
  }

  // 3. Clusters of what no surface explains.
  std::vector<Hypothesis> all;
  if (!active.empty()) {
    const Clustering clusters = XMeans(subset(active), options.xmeans);
    std::vector<std::vector<int>> members(static_cast<size_t>(clusters.size()));
    for (size_t k = 0; k < active.size(); ++k) members[static_cast<size_t>(clusters.labels[k])].push_back(active[k]);
    // A cluster is judged by its spatially connected parts: X-means may lump an object's points
    // with a few distant background points, which would spoil the point-per-volume ratio.
    for (const auto& cluster : members) {
      for (auto& m : ConnectedGroups(cloud, cluster, options.connect_radius)) {
        if (static_cast<int>(m.size()) >= options.min_cluster_points &&
            Density(cloud, m) >= options.min_cluster_density) {
          Hypothesis h;
          h.kind = SurfaceKind::kCluster;
          h.points = std::move(m);
          all.push_back(std::move(h));
        } else {
          report.unassigned.insert(report.unassigned.end(), m.begin(), m.end());
        }
      }
    }
  }

  // 4. Split every surface hypothesis where X-means finds several clusters.
  for (auto& h : surfaces) {
    if (!options.split_surfaces) {
      all.push_back(std::move(h));
      continue;
    }
    const Clustering parts = XMeans(subset(h.points), options.xmeans);
    std::vector<std::vector<int>> members(static_cast<size_t>(parts.size()));
    for (size_t k = 0; k < h.points.size(); ++k) members[static_cast<size_t>(parts.labels[k])].push_back(h.points[k]);
    for (auto& m : members) {
      if (static_cast<int>(m.size()) >= options.min_part_points) {
        Hypothesis part = h;
        part.points = std::move(m);
        all.push_back(std::move(part));
      } else {
        report.unassigned.insert(report.unassigned.end(), m.begin(), m.end());
      }
    }
  }

  std::stable_sort(all.begin(), all.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.points.size() > b.points.size(); });
  for (size_t k = 0; k < all.size(); ++k) {
    all[k].id = static_cast<int>(k);
    std::sort(all[k].points.begin(), all[k].points.end());
    all[k].centroid = Centroid(cloud, all[k].points);
  }
  std::sort(report.unassigned.begin(), report.unassigned.end());
  report.hypotheses = std::move(all);
  report.ms = MsSince(t0);
  return report;
}

Hypothesis FovealHypothesis(const std::vector<Eigen::Vector3d>& points) {
  Hypothesis h;
  h.id = 0;
  h.kind = SurfaceKind::kFoveal;
  for (size_t i = 0; i < points.size(); ++i) h.points.push_back(static_cast<int>(i));
  h.centroid = Centroid(points, h.points);
  return h;
}

}  // namespace saccade
