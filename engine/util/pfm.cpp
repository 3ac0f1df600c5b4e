#include "engine/util/pfm.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace saccade {

cv::Mat ReadPfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the PFM file");
  std::string magic;
  int width = 0, height = 0;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  if (!in || magic != "Pf") throw std::runtime_error(path + ": not a grey PFM file (expected 'Pf' header)");
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
    throw std::runtime_error(path + ": PFM size " + std::to_string(width) + "x" + std::to_string(height) +
                             " is invalid");
  }
  in.get();  // the single white-space character after the scale
  cv::Mat out(height, width, CV_32F);
  const bool little = scale < 0;
  const bool swap = little != (std::endian::native == std::endian::little);
  std::vector<char> row(static_cast<size_t>(width) * 4);
  for (int y = height - 1; y >= 0; --y) {
    if (!in.read(row.data(), static_cast<std::streamsize>(row.size()))) {
      throw std::runtime_error(path + ": PFM file is truncated");
    }
    if (swap) {
      for (size_t k = 0; k < row.size(); k += 4) {
        std::swap(row[k], row[k + 3]);
        std::swap(row[k + 1], row[k + 2]);
      }
    }
    std::memcpy(out.ptr(y), row.data(), row.size());
  }
  return out;
}

}  // namespace saccade
