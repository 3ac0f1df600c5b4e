#pragma once
// Portable float maps (PFM), as the Middlebury ground-truth disparities are stored: a header
// "Pf" (grey) or "PF" (colour), width and height, a scale whose sign gives the byte order, then
// rows from the bottom of the image to the top.

#include <opencv2/core.hpp>
#include <string>

namespace saccade {

/// Reads a grey PFM into a CV_32F image with the top row first. Throws std::runtime_error naming
/// the file and the problem.
cv::Mat ReadPfm(const std::string& path);

}  // namespace saccade
