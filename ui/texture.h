#pragma once
// An OpenGL texture made from a cv::Mat, for ImGui::Image. Lives on the UI thread (the one whose
// GL context is current).

#include <imgui.h>

#include <opencv2/core.hpp>

namespace saccade::ui {

class Texture {
 public:
  Texture() = default;
  ~Texture();
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;

  /// Uploads a BGR (CV_8UC3) or grey (CV_8UC1) image; an empty one clears the texture.
  void Upload(const cv::Mat& image);
  bool empty() const { return id_ == 0 || width_ == 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  ImTextureID id() const;

 private:
  unsigned int id_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace saccade::ui
