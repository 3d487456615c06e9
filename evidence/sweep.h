// The noise sweep of docs/experiments.md: experiments 1-3 and a fixed sample of generated
// objects explored with the sensors' noise, their calibration errors and the arm's repeatability
// all scaled by 0.5, 1, 2 and 4 times the default profile's, several draws of the noise each: the
// normal and vertex errors and the share of objects exact at each level, as a table and a plot
// (gnuplot); and a sheet of the generated shapes with their models beside them.
//
// Not thread-safe: explores one scene after another on the calling thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "evidence/run.h"

namespace aex::evidence {

struct SweepOptions {
  Paths paths;
  std::string work_dir;
  std::string picture_dir;  // the plot and the sheet; empty: none made
  std::string picture_link;
  std::vector<double> levels = {0.5, 1, 2, 4};
  int draws = 5;  // explorations of each scene at each level, the noise drawn anew
  // The generated sample: single-object scenes from this seed on, convex and concave by turns
  // (seeds that no tuning looked at: the tuning runs use 1000-1999 and 5000-5999).
  uint64_t first_seed = 7000;
  int generated = 8;
  std::vector<std::string> experiments = {"experiment-1", "experiment-2", "experiment-3"};
};

// One level's figures for one group of objects ("experiments 1-3" or "generated").
struct SweepRow {
  double level = 1;
  std::string group;
  int objects = 0;   // explorations of an object
  int modelled = 0;  // with a solid model
  int exact = 0;     // surfaces, vertices and parallel pairs as the truth's
  int extra = 0;     // explored objects matched to a scene object already counted
  double normal_mean_deg = 0, normal_worst_deg = 0;
  double vertex_mean_mm = 0, vertex_worst_mm = 0;  // of the objects' RMS errors
};

struct Sweep {
  std::string markdown;  // a section of docs/experiments.md
  std::vector<SweepRow> rows;
};

// Errors: a scene that cannot be made or explored, a picture that cannot be written.
Result<Sweep> RunSweep(const SweepOptions& options);

// `scene` (aex-scene/1 JSON) with every noise, calibration error and the arm's repeatability
// `factor` times what the scene or, where it says nothing, the profiles (`profiles`: the
// contents of rules/sensor_profiles.json) give.
nlohmann::json ScaledNoise(nlohmann::json scene, const nlohmann::json& profiles, double factor);

}  // namespace aex::evidence
