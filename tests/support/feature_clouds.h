#pragma once
// Synthetic feature clouds for the validation and accumulation tests.

#include <random>

#include "engine/validation/validation.h"

namespace saccade::test {

/// A cloud of `n` points with random descriptors (two of them about 460 apart, as unrelated SIFT
/// descriptors are); point i at (1, i cm, 0), seen at pixel (10 i, 0).
inline FeatureCloud RandomCloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 100);
  FeatureCloud c;
  c.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 128; ++k) c.descriptors.at<float>(i, k) = u(rng);
    const Eigen::Vector3d p(1.0, 0.01 * i, 0.0);
    c.world.push_back(p);
    c.in_camera.push_back(p);
    c.image.emplace_back(static_cast<float>(10 * i), 0.f);
  }
  return c;
}

}  // namespace saccade::test
