#include "knowledge_sources/common/png.h"

#include <opencv2/imgcodecs.hpp>

namespace aex::knowledge_sources {

std::vector<uint8_t> EncodePngGrey(const std::vector<uint8_t>& pixels, int width, int height) {
  if (width <= 0 || height <= 0 || pixels.size() != static_cast<size_t>(width) * height) return {};
  const cv::Mat image(height, width, CV_8UC1, const_cast<uint8_t*>(pixels.data()));
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png)) return {};
  return png;
}

}  // namespace aex::knowledge_sources
