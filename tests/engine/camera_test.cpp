#include "engine/geometry/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace saccade {
namespace {

CameraIntrinsics Model(std::vector<double> distortion) {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 533.0;
  k.fy = 531.0;
  k.cx = 321.3;
  k.cy = 238.7;
  k.distortion = std::move(distortion);
  return k;
}

std::vector<Eigen::Vector3d> PointsInView(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), z(0.3, 3.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double depth = z(rng);
    // The order of a call's arguments is unspecified (GCC and clang differ): each draw in turn.
    const double y = 0.75 * xy(rng) * depth;
    const double x = xy(rng) * depth;
    out.emplace_back(x, y, depth);
  }
  return out;
}

TEST(PinholeCamera, ProjectionAgreesWithOpenCvProjectPoints) {
  for (const auto& d : std::vector<std::vector<double>>{{},
                                                        {-0.28, 0.09, 0.001, -0.0007},
                                                        {-0.28, 0.09, 0.001, -0.0007, -0.015},
                                                        {0.1, -0.05, 0.0005, 0.0003, 0.01, 0.08, -0.02, 0.005}}) {
    const PinholeCamera cam(Model(d));
    const auto points = PointsInView(200, 3);
    std::vector<cv::Point3d> object;
    for (const auto& p : points) object.emplace_back(p.x(), p.y(), p.z());
    const cv::Mat k = (cv::Mat_<double>(3, 3) << cam.intrinsics().fx, 0, cam.intrinsics().cx, 0, cam.intrinsics().fy,
                       cam.intrinsics().cy, 0, 0, 1);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d.empty() ? cv::Mat() : cv::Mat(d), expected);
    for (size_t i = 0; i < points.size(); ++i) {
      const auto pixel = cam.Project(points[i]);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_NEAR(pixel->x(), expected[i].x, 1e-6) << "distortion terms: " << d.size();
      EXPECT_NEAR(pixel->y(), expected[i].y, 1e-6) << "distortion terms: " << d.size();
    }
  }
}

TEST(PinholeCamera, BackProjectionInvertsProjectionWithDistortion) {
  const PinholeCamera cam(Model({-0.28, 0.09, 0.001, -0.0007, -0.015}));
  double worst_pixel = 0, worst_point = 0;
  for (const auto& p : PointsInView(500, 5)) {
    const Eigen::Vector2d pixel = *cam.Project(p);
    const Eigen::Vector3d back = cam.Unproject(pixel, p.z());
    worst_point = std::max(worst_point, (back - p).norm());
    const Eigen::Vector2d again = cam.NormalizedToPixel(cam.PixelToNormalized(pixel));
    worst_pixel = std::max(worst_pixel, (again - pixel).norm());
    const Eigen::Vector3d ray = cam.PixelToRay(pixel);
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    EXPECT_LT((ray - p.normalized()).norm(), 1e-8);
  }
  EXPECT_LT(worst_pixel, 1e-6);
  EXPECT_LT(worst_point, 1e-8);
}

TEST(PinholeCamera, RefusesPointsBehindTheCamera) {
  const PinholeCamera cam(Model({}));
  EXPECT_FALSE(cam.Project({0.1, 0.1, -1.0}).has_value());
  EXPECT_FALSE(cam.Project({0.1, 0.1, 0.0}).has_value());
  EXPECT_TRUE(cam.Project({0.1, 0.1, 0.5}).has_value());
}

TEST(PinholeCamera, PrincipalPointIsTheImageOfTheOpticalAxis) {
  const PinholeCamera cam(Model({-0.2, 0.05, 0, 0}));
  const Eigen::Vector2d pixel = *cam.Project({0, 0, 2.0});
  EXPECT_NEAR(pixel.x(), cam.intrinsics().cx, 1e-12);
  EXPECT_NEAR(pixel.y(), cam.intrinsics().cy, 1e-12);
}

TEST(CameraIntrinsics, ReportsWhatIsWrong) {
  CameraIntrinsics k = Model({});
  EXPECT_EQ(k.Problem(), "");
  k.fx = -1;
  EXPECT_NE(k.Problem().find("focal"), std::string::npos);
  EXPECT_THROW(PinholeCamera{k}, std::invalid_argument);
  k = Model({0.1, 0.2, 0.3});
  EXPECT_NE(k.Problem().find("distortion"), std::string::npos);
  k = Model({});
  k.width = 0;
  EXPECT_NE(k.Problem().find("image size"), std::string::npos);
}

TEST(CameraIntrinsics, FieldOfViewOfTheModelCameras) {
  CameraIntrinsics peripheral = Model({});
  peripheral.fx = peripheral.fy = 533.0;
  peripheral.cx = 319.5;
  CameraIntrinsics foveal = peripheral;
  foveal.fx = foveal.fy = 1600.0;
  EXPECT_NEAR(peripheral.HorizontalFov() * 180 / M_PI, 62.0, 0.5);
  EXPECT_NEAR(foveal.HorizontalFov() * 180 / M_PI, 22.6, 0.2);
}

}  // namespace
}  // namespace saccade
