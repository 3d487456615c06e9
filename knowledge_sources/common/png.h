// PNG pictures (a composite imprint, what a sensor sees, a model's picture) encoded by OpenCV.
// Pure function; thread-safe.
#pragma once

#include <cstdint>
#include <vector>

namespace aex::knowledge_sources {

// The bytes of a PNG file of an 8-bit grey image, `pixels` row by row from the top (width x
// height of them). Empty when the sizes do not match the pixels.
std::vector<uint8_t> EncodePngGrey(const std::vector<uint8_t>& pixels, int width, int height);

}  // namespace aex::knowledge_sources
