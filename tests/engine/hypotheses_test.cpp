#include "engine/hypotheses/hypotheses.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace saccade {
namespace {

struct Cloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> truth;  // object label per point; -1 table, -2 outlier
  std::mt19937 rng{5};
  double Noise(double sigma) { return std::normal_distribution<double>(0, sigma)(rng); }
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  /// A point of normal noise, its coordinates drawn in turn, the last first: the order of a call's
  /// arguments is unspecified (GCC and clang differ), and the cloud must not depend on the compiler.
  Eigen::Vector3d NoisePoint(double sigma) {
    const double z = Noise(sigma), y = Noise(sigma), x = Noise(sigma);
    return {x, y, z};
  }
  void Add(const Eigen::Vector3d& p, int label, double sigma = 0.002) {
    points.push_back(p + NoisePoint(sigma));
    truth.push_back(label);
  }
  void Table(int n) {
    for (int i = 0; i < n; ++i) Add({U(0.5, 1.3), U(-0.5, 0.5), 0.0}, -1);
  }
  void BoxFront(const Eigen::Vector3d& c, double w, double h, int n, int label) {  // face towards -x
    for (int i = 0; i < n; ++i) Add({c.x(), c.y() + U(-w / 2, w / 2), U(0.01, h)}, label);
  }
  void Can(const Eigen::Vector3d& c, double r, double h, int n, int label) {  // visible half, facing -x
    for (int i = 0; i < n; ++i) {
      const double a = U(M_PI / 2, 3 * M_PI / 2);
      Add({c.x() + r * std::cos(a), c.y() + r * std::sin(a), U(0.01, h)}, label);
    }
  }
  void Ball(const Eigen::Vector3d& c, double r, int n, int label) {
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d d = NoisePoint(1);
      d.x() = -std::abs(d.x());
      Add(c + r * d.normalized(), label);
    }
  }
  void Outliers(int n) {
    for (int i = 0; i < n; ++i) Add({U(0.5, 1.5), U(-0.6, 0.6), U(0.0, 0.5)}, -2, 0);
  }
};

TEST(Ransac, FitsAPlaneAmongOutliers) {
  Cloud c;
  for (int i = 0; i < 200; ++i) c.Add({c.U(-1, 1), c.U(-1, 1), 0.3}, 0, 0.001);
  c.Outliers(150);
  RansacOptions o;
  o.inlier_threshold = 0.005;
  const auto r = Ransac(PlaneEstimator{}, c.points, o);
  ASSERT_TRUE(r.success);
  EXPECT_NEAR(std::abs(r.model.normal.z()), 1.0, 1e-3);
  EXPECT_NEAR(std::abs(r.model.offset), 0.3, 1e-3);
  int correct = 0;
  for (int i : r.inliers) correct += c.truth[static_cast<size_t>(i)] == 0;
  EXPECT_GE(correct, 195);
  EXPECT_LE(static_cast<int>(r.inliers.size()) - correct, 10);  // a few outliers lie near the plane by chance
}

TEST(Ransac, FitsASphereAndAnUprightCylinder) {
  Cloud c;
  c.Ball({1.0, 0.1, 0.2}, 0.05, 120, 0);
  c.Outliers(60);
  RansacOptions o;
  o.inlier_threshold = 0.005;
  const auto s = Ransac(SphereEstimator{}, c.points, o);
  ASSERT_TRUE(s.success);
  EXPECT_LT((s.model.centre - Eigen::Vector3d(1.0, 0.1, 0.2)).norm(), 0.005);
  EXPECT_NEAR(s.model.radius, 0.05, 0.003);

  Cloud d;
  d.Can({0.9, -0.1, 0}, 0.034, 0.1, 150, 0);
  d.Outliers(60);
  const auto cyl = Ransac(UprightCylinderEstimator{}, d.points, o);
  ASSERT_TRUE(cyl.success);
  EXPECT_NEAR(cyl.model.radius, 0.034, 0.003);
  EXPECT_LT((cyl.model.point_on_axis.head<2>() - Eigen::Vector2d(0.9, -0.1)).norm(), 0.004);
  // A plane of points is no cylinder of household size.
  Cloud flat;
  for (int i = 0; i < 100; ++i) flat.Add({flat.U(-1, 1), 0.5, flat.U(0, 1)}, 0, 0.0005);
  EXPECT_FALSE(Ransac(UprightCylinderEstimator{}, flat.points, o).success);
}

TEST(Ransac, SameSeedSameResult) {
  Cloud c;
  for (int i = 0; i < 100; ++i) c.Add({c.U(-1, 1), c.U(-1, 1), 0.0}, 0);
  c.Outliers(100);
  const auto a = Ransac(PlaneEstimator{}, c.points, {});
  const auto b = Ransac(PlaneEstimator{}, c.points, {});
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.trials, b.trials);
}

TEST(XMeans, FindsTheNumberOfWellSeparatedBlobs) {
  Cloud c;
  const std::vector<Eigen::Vector3d> centres = {{0.8, 0.2, 0.1}, {1.0, -0.1, 0.05}, {0.9, 0.0, 0.3}, {1.2, 0.3, 0.1}};
  for (size_t k = 0; k < centres.size(); ++k)
    for (int i = 0; i < 40; ++i) c.Add(centres[k], static_cast<int>(k), 0.015);
  const Clustering clusters = XMeans(c.points, {});
  EXPECT_EQ(clusters.size(), 4);
  // Each cluster holds one blob.
  std::map<int, std::map<int, int>> count;
  for (size_t i = 0; i < c.points.size(); ++i) count[clusters.labels[i]][c.truth[i]]++;
  for (const auto& [cluster, labels] : count) EXPECT_EQ(labels.size(), 1u) << "cluster " << cluster;
  Cloud one;
  for (int i = 0; i < 80; ++i) one.Add({1, 0, 0.1}, 0, 0.02);
  EXPECT_EQ(XMeans(one.points, {}).size(), 1);
}

TEST(Hypotheses, TabletopObjectsGetPureHypothesesAndTheTableNone) {
  Cloud c;
  c.Table(300);
  c.BoxFront({0.85, 0.25, 0}, 0.16, 0.21, 60, 0);
  c.BoxFront({0.95, -0.05, 0}, 0.10, 0.18, 45, 1);
  c.Can({0.80, -0.30, 0}, 0.034, 0.10, 50, 2);
  c.Ball({1.05, 0.15, 0.06}, 0.05, 40, 3);
  c.Outliers(25);
  const HypothesisReport r = GenerateHypotheses(c.points, {});
  ASSERT_TRUE(r.table.found);
  EXPECT_NEAR(r.table.plane.offset, 0.0, 0.003);
  int table_in_hypotheses = 0;
  std::map<int, int> majority_of;  // object -> hypotheses it is the majority of
  for (const Hypothesis& h : r.hypotheses) {
    std::map<int, int> labels;
    for (int i : h.points) labels[c.truth[static_cast<size_t>(i)]]++;
    table_in_hypotheses += labels[-1];
    int best_label = -3, best = 0;
    for (auto [label, n] : labels)
      if (n > best) {
        best = n;
        best_label = label;
      }
    if (h.points.size() >= 10) {
      EXPECT_GE(best, 0.8 * h.points.size()) << SurfaceName(h.kind) << " hypothesis " << h.id << " is impure";
    }
    if (best_label >= 0) majority_of[best_label]++;
  }
  EXPECT_LE(table_in_hypotheses, 3);
  for (int object = 0; object < 4; ++object)
    EXPECT_GE(majority_of[object], 1) << "object " << object << " has no hypothesis";
  // The curved objects are recognised as such.
  bool cylinder = false, sphere = false;
  for (const Hypothesis& h : r.hypotheses) {
    cylinder |= h.kind == SurfaceKind::kCylinder;
    sphere |= h.kind == SurfaceKind::kSphere;
  }
  EXPECT_TRUE(cylinder);
  EXPECT_TRUE(sphere);
}

TEST(Hypotheses, FovealHypothesisIsTheWholeCloud) {
  std::vector<Eigen::Vector3d> pts = {{1, 0, 0}, {1, 0.1, 0}, {1.1, 0, 0.1}};
  const Hypothesis h = FovealHypothesis(pts);
  EXPECT_EQ(h.points.size(), 3u);
  EXPECT_LT((h.centroid - Eigen::Vector3d(3.1 / 3, 0.1 / 3, 0.1 / 3)).norm(), 1e-12);
}

}  // namespace
}  // namespace saccade
