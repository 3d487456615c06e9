// docs/experiments.md: the reference's experiments (chapter 5's eight, Tables 4.1 and 4.3)
// explored by the code as it is, each figure beside the reference's and the truth's, with the
// pictures of what happened; and the checks — each figure with its aim — that the integration
// tests assert, so that the document and the tests cannot disagree.
//
// Not thread-safe: explores one scene after another on the calling thread.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "evidence/run.h"

namespace aex::evidence {

// One figure against its aim: `value relation aim`, relation one of "<=", ">=", "==".
struct Check {
  std::string scene;    // "experiment-1", "table-4.1", ...
  std::string subject;  // the scene object, or "" for the scene
  std::string what;     // "normal error mean (deg)"
  double value = 0;
  std::string relation;
  double aim = 0;
  bool yes_no = false;  // value 1 or 0: the text says only whether it is met
  bool ok() const;
  // "block: normal error mean (deg) 0.20 <= 1 (met)"
  std::string Text() const;
};

struct ExperimentsOptions {
  Paths paths;
  std::string work_dir;      // databases and the scenes made here (created)
  std::string picture_dir;   // the pictures (created); empty: none made
  std::string picture_link;  // how the document links them, "experiments"
  std::string stamp;         // when, where and from what the document was made
};

struct Experiments {
  std::string markdown;
  std::vector<Check> checks;
};

// Explores scenes 1-8 (auto mode), experiment 7's two orderings, scenes 1-8 again in the
// reference's fixed sequence, the alignment fixture of Table 4.1 and the wrist's calibration
// fixture of Table 4.3. Errors: a scene, rules file or picture that cannot be read or written.
Result<Experiments> RunExperiments(const ExperimentsOptions& options);

}  // namespace aex::evidence
