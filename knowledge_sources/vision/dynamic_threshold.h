// Dynamic thresholding of a grey-level histogram (reference section 4.1): the thresholds that
// separate the modes of a multimodal histogram, so that objects of different grey levels are
// each split from the table.
//
//  1. smooth the histogram with a 1 x 3 window;
//  2. find the zero crossings of its first derivative;
//  3. peaks at the negative-going crossings, valleys at the positive-going ones;
//  4. between each two neighbouring prominent peaks (at least min_peak_fraction of the highest
//     one, so that ripple in the tails does not count) that are at least min_peak_separation
//     grey levels apart, keep the lowest valley when both peaks stand above it by at least
//     min_depth (a fraction of the lower of the two).
//
// Pure functions; thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace aex::knowledge_sources::vision {

using Histogram = std::array<double, 256>;

struct ThresholdOptions {
  int min_peak_separation = 20;      // grey levels between the two peaks around a valley
  double min_depth = 0.2;            // the valley's depth below each peak, over the lower peak
  double min_peak_fraction = 0.005;  // of the highest peak, for a peak to count in step 4
};

struct HistogramFeatures {
  Histogram smoothed{};
  std::vector<int> peaks;       // every peak found in step 3, ascending
  std::vector<int> valleys;     // every valley found in step 3
  std::vector<int> thresholds;  // the valleys kept in step 4, ascending
};

Histogram HistogramOf(const std::vector<uint8_t>& pixels);

HistogramFeatures DynamicThresholds(const Histogram& histogram,
                                    const ThresholdOptions& options = {});

}  // namespace aex::knowledge_sources::vision
