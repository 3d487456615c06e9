// The project's own rules files, read from the source tree, for tests to load as they are or
// with one mistake put in.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "rules/rulebook.h"

namespace aex::testing {

using rules::Rulebook;
using rules::RulesText;

inline RulesText ReadRules(const std::string& file) {
  const std::string path = std::string(AEX_SOURCE_DIR) + "/rules/" + file;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::ostringstream s;
  s << in.rdbuf();
  return RulesText{"rules/" + file, s.str()};
}

// Replaces the first `from` in `text` by `to`; fails the test when `from` is not there.
inline RulesText Edit(RulesText file, const std::string& from, const std::string& to) {
  const auto pos = file.text.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' is not in " << file.name;
  if (pos != std::string::npos) file.text.replace(pos, from.size(), to);
  return file;
}

struct RulesFiles {
  RulesText sensors = ReadRules("sensors.json");
  RulesText descriptors = ReadRules("descriptors.json");
  RulesText costs = ReadRules("costs.json");
  Result<Rulebook> Load() const { return Rulebook::Parse(sensors, descriptors, costs); }
};

}  // namespace aex::testing
