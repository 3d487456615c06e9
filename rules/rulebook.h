// Rulebook: the rules of sensor selection read from rules/ — the sensors (Table 3.2), the
// descriptors and their dependencies (Tables 3.3 and 3.4) and what each sensor costs to
// extract each descriptor (Table 3.5) with the three measures of section 3.1.2 (reliability,
// accuracy, complexity) kept apart.
//
// Loading validates everything: a malformed file, a missing or unknown key, a value of the
// wrong type, an unknown descriptor, sensor, level or value type, a duplicate, a negative
// cost, a measure out of range and a dependency cycle are each an error that names the file,
// the entry and what was expected. An immutable value once loaded; safe to share between
// threads.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/registry.h"

namespace aex::rules {

struct SensorRule {
  std::string name;       // "range"
  std::string reference;  // "s2"
  std::string title;
  bool contact = false;  // touches the object (force, tactile)
};

struct DescriptorRule {
  std::string name;  // "surface.plane"
  std::string reference;
  std::string title;
  blackboard::EntityKind level = blackboard::EntityKind::kObject;
  blackboard::ValueType type = blackboard::ValueType::kJson;
  std::string unit;                     // of the accuracy measure
  std::vector<std::string> depends_on;  // direct dependencies, as Table 3.4 lists them
};

// One cell of Table 3.5 with its measures.
struct Extraction {
  std::string descriptor;
  std::string sensor;
  double cost = 0;          // the normalized cost; > 0
  double reliability = 1;   // probability that one attempt succeeds, (0, 1]
  double accuracy = 0;      // expected error, in the descriptor's unit; >= 0
  double complexity_s = 0;  // expected sensing and computing time; >= 0
};

// The text of one rules file and the name to use for it in messages.
struct RulesText {
  std::string name;  // "rules/costs.json"
  std::string text;
};

class Rulebook {
 public:
  // Reads sensors.json, descriptors.json and costs.json from `directory`.
  static Result<Rulebook> LoadDirectory(const std::string& directory);
  static Result<Rulebook> Parse(const RulesText& sensors, const RulesText& descriptors,
                                const RulesText& costs);

  const std::vector<SensorRule>& sensors() const { return sensors_; }
  const std::vector<DescriptorRule>& descriptors() const { return descriptors_; }
  const std::vector<Extraction>& extractions() const { return extractions_; }

  // nullptr when unknown.
  const SensorRule* sensor(const std::string& name) const;
  const DescriptorRule* descriptor(const std::string& name) const;
  // nullptr when `sensor` cannot extract `descriptor` (the reference's 0).
  const Extraction* extraction(const std::string& descriptor, const std::string& sensor) const;
  // C(d, s) of Table 3.5: 0 when the sensor cannot extract the descriptor.
  double cost(const std::string& descriptor, const std::string& sensor) const;

  // Descriptor names with every dependency before the descriptors that need it.
  const std::vector<std::string>& dependency_order() const { return order_; }

  // Registers every descriptor with the blackboard's registry.
  Status RegisterDescriptors(blackboard::DescriptorRegistry* registry) const;

 private:
  std::vector<SensorRule> sensors_;
  std::vector<DescriptorRule> descriptors_;
  std::vector<Extraction> extractions_;
  std::map<std::string, size_t> sensor_index_;
  std::map<std::string, size_t> descriptor_index_;
  std::map<std::pair<std::string, std::string>, size_t> extraction_index_;
  std::vector<std::string> order_;
};

}  // namespace aex::rules
