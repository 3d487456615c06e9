#include "knowledge_sources/vision/dynamic_threshold.h"

#include <algorithm>
#include <cmath>

namespace aex::knowledge_sources::vision {

Histogram HistogramOf(const std::vector<uint8_t>& pixels) {
  // Four integer tallies, one for every fourth pixel: most pixels of an image are the table's
  // few grey levels, and one tally would wait on its own last increment of the same bin.
  std::array<std::array<uint32_t, 256>, 4> count{};
  const size_t n = pixels.size();
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    ++count[0][pixels[i]];
    ++count[1][pixels[i + 1]];
    ++count[2][pixels[i + 2]];
    ++count[3][pixels[i + 3]];
  }
  for (; i < n; ++i) ++count[0][pixels[i]];
  Histogram h{};
  for (int g = 0; g < 256; ++g)
    h[g] = static_cast<double>(count[0][g]) + count[1][g] + count[2][g] + count[3][g];
  return h;
}

HistogramFeatures DynamicThresholds(const Histogram& h, const ThresholdOptions& options) {
  HistogramFeatures f;
  // Step 1: a 1 x 3 moving average (the ends average what they have).
  for (int i = 0; i < 256; ++i) {
    double sum = 0;
    int n = 0;
    for (int k = std::max(0, i - 1); k <= std::min(255, i + 1); ++k) sum += h[k], ++n;
    f.smoothed[i] = sum / n;
  }
  // Step 2: the first derivative's sign, with flat runs taking the sign that follows them so
  // that a plateau top counts as one peak (at its middle).
  std::array<int, 255> sign{};
  for (int i = 0; i < 255; ++i) {
    const double d = f.smoothed[i + 1] - f.smoothed[i];
    sign[i] = d > 0 ? 1 : (d < 0 ? -1 : 0);
  }
  // Step 3: + then - is a peak, - then + a valley; a run of zeros between them is one extremum.
  // Beyond both ends the histogram counts as falling away, so that a mode at black or white
  // (a clipped one) is a peak too.
  int last = 1, last_at = -1;
  for (int i = 0; i < 255; ++i) {
    if (sign[i] == 0) continue;
    if (sign[i] != last) {
      const int at = (last_at + 1 + i) / 2;  // middle of any flat run between
      (last > 0 ? f.peaks : f.valleys).push_back(at);
    }
    last = sign[i];
    last_at = i;
  }
  if (last > 0) f.peaks.push_back((last_at + 1 + 255) / 2);
  // Step 4: between neighbouring prominent peaks, the lowest valley, if deep enough.
  double highest = 0;
  for (int p : f.peaks) highest = std::max(highest, f.smoothed[p]);
  std::vector<int> prominent;
  for (int p : f.peaks) {
    if (f.smoothed[p] >= options.min_peak_fraction * highest) prominent.push_back(p);
  }
  for (size_t k = 0; k + 1 < prominent.size(); ++k) {
    const int left = prominent[k], right = prominent[k + 1];
    if (right - left < options.min_peak_separation) continue;
    int lowest = -1;
    for (int v : f.valleys) {
      if (v > left && v < right && (lowest < 0 || f.smoothed[v] < f.smoothed[lowest])) lowest = v;
    }
    if (lowest < 0) continue;
    const double depth = options.min_depth * std::min(f.smoothed[left], f.smoothed[right]);
    if (f.smoothed[left] - f.smoothed[lowest] >= depth &&
        f.smoothed[right] - f.smoothed[lowest] >= depth) {
      f.thresholds.push_back(lowest);
    }
  }
  return f;
}

}  // namespace aex::knowledge_sources::vision
