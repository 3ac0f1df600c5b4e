#include "ui/texture.h"

#include <GLFW/glfw3.h>

#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace saccade::ui {

Texture::~Texture() {
  if (id_ != 0) glDeleteTextures(1, &id_);
}

void Texture::Upload(const cv::Mat& image) {
  if (image.empty()) {
    width_ = height_ = 0;
    return;
  }
  cv::Mat rgba;
  if (image.type() == CV_8UC3)
    cv::cvtColor(image, rgba, cv::COLOR_BGR2RGBA);
  else if (image.type() == CV_8UC1)
    cv::cvtColor(image, rgba, cv::COLOR_GRAY2RGBA);
  else
    return;
  if (id_ == 0) glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  width_ = rgba.cols;
  height_ = rgba.rows;
}

ImTextureID Texture::id() const { return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(id_)); }

}  // namespace saccade::ui
