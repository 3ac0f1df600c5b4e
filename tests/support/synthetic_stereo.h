#pragma once
// Synthetic stereo views for the stereo matcher's and the image search's tests: a textured image,
// the cameras of a verging pair, and the views of a textured plane through plane-induced
// homographies.

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <string>

#include "engine/geometry/stereo.h"

namespace saccade::test {

/// A richly textured grey image: blobs, lines and text, deterministic.
inline cv::Mat Texture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat img(size, CV_8UC3, cv::Scalar(120, 120, 120));
  cv::Mat noise(size.height / 16, size.width / 16, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::resize(noise, noise, size, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(noise, img, cv::Size(0, 0), 4);
  // The order of a call's arguments is unspecified (GCC and clang differ): each draw in turn, the
  // last argument first, so that the image is the same whichever compiler built the test.
  for (int i = 0; i < 150; ++i) {
    const int py = rng.uniform(0, size.height), px = rng.uniform(0, size.width);
    const cv::Point p(px, py);
    const int c2 = rng.uniform(0, 255), c1 = rng.uniform(0, 255), c0 = rng.uniform(0, 255);
    const cv::Scalar c(c0, c1, c2);
    if (i % 3 == 0) cv::circle(img, p, rng.uniform(3, 15), c, cv::FILLED, cv::LINE_AA);
    if (i % 3 == 1) {
      const int h = rng.uniform(4, 30), w = rng.uniform(4, 30);
      cv::rectangle(img, p, p + cv::Point(w, h), c, cv::FILLED);
    }
    if (i % 3 == 2)
      cv::putText(img, std::to_string(rng.uniform(10, 999)), p, cv::FONT_HERSHEY_SIMPLEX, 0.6, c, 2, cv::LINE_AA);
  }
  return img;
}

inline CameraIntrinsics Intrinsics(double f) {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = f;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

/// The view, in a camera of intrinsics `dst`, of the plane z = `depth` of the left camera (seen
/// there as `left`) after the linear map `b` of its points into that camera's frame (for a point
/// X of the plane, b X is where the camera sees it): the homography K_dst b K_left^-1.
inline cv::Mat PlaneView(const cv::Mat& left, const CameraIntrinsics& kl, const CameraIntrinsics& dst,
                         const Eigen::Matrix3d& b) {
  Eigen::Matrix3d Kl, Kd;
  Kl << kl.fx, 0, kl.cx, 0, kl.fy, kl.cy, 0, 0, 1;
  Kd << dst.fx, 0, dst.cx, 0, dst.fy, dst.cy, 0, 0, 1;
  const Eigen::Matrix3d H = Kd * b * Kl.inverse();
  cv::Mat h(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h.at<double>(r, c) = H(r, c);
  cv::Mat out;
  cv::warpPerspective(left, out, h, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

/// Right view of a fronto-parallel textured plane at depth `depth` in the left camera: a left ray
/// x meets the plane at X = depth K_l^-1 x, which the right camera sees at K_r (R X + t).
inline cv::Mat RightView(const cv::Mat& left, const StereoGeometry& g, double depth) {
  const Eigen::Matrix3d b =
      g.right_from_left.linear() + g.right_from_left.translation() * Eigen::RowVector3d(0, 0, 1.0 / depth);
  return PlaneView(left, g.left.intrinsics(), g.right.intrinsics(), b);
}

/// A verging pair: eyes 93 mm apart, each turned 2.7 degrees inwards.
inline StereoGeometry VergingPair() {
  StereoGeometry g;
  g.left = PinholeCamera(Intrinsics(533));
  g.right = PinholeCamera(Intrinsics(533));
  Isometry3d world_from_left = Isometry3d::Identity(), world_from_right = Isometry3d::Identity();
  world_from_left.linear() = Eigen::AngleAxisd(0.047, Eigen::Vector3d::UnitY()).toRotationMatrix();
  world_from_left.translation() = Eigen::Vector3d(-0.0465, 0, 0);
  world_from_right.linear() = Eigen::AngleAxisd(-0.047, Eigen::Vector3d::UnitY()).toRotationMatrix();
  world_from_right.translation() = Eigen::Vector3d(0.0465, 0, 0);
  g.right_from_left = world_from_right.inverse() * world_from_left;
  return g;
}

}  // namespace saccade::test
