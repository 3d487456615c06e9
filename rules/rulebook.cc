#include "rules/rulebook.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "rules/rules_json.h"

namespace aex::rules {

using nlohmann::json;
using namespace rules_json;

Result<Rulebook> Rulebook::LoadDirectory(const std::string& directory) {
  auto read = [&](const char* file) -> Result<RulesText> {
    const std::string path = directory + "/" + file;
    std::ifstream in(path);
    if (!in)
      return NotFound(path + ": cannot read the rules file (does the directory hold the rules?)");
    std::ostringstream text;
    text << in.rdbuf();
    return RulesText{path, text.str()};
  };
  Result<RulesText> sensors = read("sensors.json");
  if (!sensors.ok()) return sensors.status();
  Result<RulesText> descriptors = read("descriptors.json");
  if (!descriptors.ok()) return descriptors.status();
  Result<RulesText> costs = read("costs.json");
  if (!costs.ok()) return costs.status();
  return Parse(*sensors, *descriptors, *costs);
}

Result<Rulebook> Rulebook::Parse(const RulesText& sensors_file, const RulesText& descriptors_file,
                                 const RulesText& costs_file) {
  Rulebook book;

  // --- sensors ---
  {
    Result<json> root = ParseJson(sensors_file);
    if (!root.ok()) return root.status();
    const Where file(sensors_file.name);
    AEX_RETURN_IF_ERROR(CheckFormat(file, *root, "aex-sensors/1"));
    AEX_RETURN_IF_ERROR(CheckKeys(file, *root, {"format", "sensors"}, {"about"}));
    const json& list = (*root)["sensors"];
    if (!list.is_array() || list.empty()) return file.Error("'sensors' must be a non-empty array");
    for (size_t i = 0; i < list.size(); ++i) {
      Where at = file.At("sensors[" + std::to_string(i) + "]");
      AEX_RETURN_IF_ERROR(CheckKeys(at, list[i], {"name"}, {"reference", "title", "contact"}));
      SensorRule s;
      Result<std::string> name = GetString(at, list[i], "name");
      if (!name.ok()) return name.status();
      s.name = *name;
      at = file.At("sensors[" + std::to_string(i) + "] (" + s.name + ")");
      Result<std::string> ref = GetString(at, list[i], "reference", true);
      Result<std::string> title = GetString(at, list[i], "title", true);
      if (!ref.ok()) return ref.status();
      if (!title.ok()) return title.status();
      s.reference = *ref;
      s.title = *title;
      if (list[i].contains("contact")) {
        if (!list[i]["contact"].is_boolean()) return at.Error("'contact' must be true or false");
        s.contact = list[i]["contact"].get<bool>();
      }
      if (book.sensor_index_.count(s.name))
        return at.Error("sensor " + Quoted(s.name) + " is listed twice");
      book.sensor_index_[s.name] = book.sensors_.size();
      book.sensors_.push_back(std::move(s));
    }
  }

  // --- descriptors ---
  {
    Result<json> root = ParseJson(descriptors_file);
    if (!root.ok()) return root.status();
    const Where file(descriptors_file.name);
    AEX_RETURN_IF_ERROR(CheckFormat(file, *root, "aex-descriptors/1"));
    AEX_RETURN_IF_ERROR(CheckKeys(file, *root, {"format", "descriptors"}, {"about"}));
    const json& list = (*root)["descriptors"];
    if (!list.is_array() || list.empty()) {
      return file.Error("'descriptors' must be a non-empty array");
    }
    std::vector<Where> places;
    for (size_t i = 0; i < list.size(); ++i) {
      Where at = file.At("descriptors[" + std::to_string(i) + "]");
      AEX_RETURN_IF_ERROR(CheckKeys(at, list[i], {"name", "level", "value", "depends_on"},
                                    {"reference", "title", "unit"}));
      DescriptorRule d;
      Result<std::string> name = GetString(at, list[i], "name");
      if (!name.ok()) return name.status();
      d.name = *name;
      at = file.At("descriptors[" + std::to_string(i) + "] (" + d.name + ")");
      Result<std::string> level = GetString(at, list[i], "level");
      if (!level.ok()) return level.status();
      const auto kind = blackboard::ParseEntityKind(*level);
      if (!kind) {
        return at.Error(
            "unknown level " + Quoted(*level) + "; " +
            ExpectedOneOf(*level, {"workspace", "object", "surface", "edge", "vertex"}));
      }
      d.level = *kind;
      Result<std::string> value = GetString(at, list[i], "value");
      if (!value.ok()) return value.status();
      const auto type = blackboard::ParseValueType(*value);
      if (!type) {
        return at.Error("unknown value type " + Quoted(*value) + "; " +
                        ExpectedOneOf(*value, {"count", "scalar", "text", "point", "points", "box",
                                               "plane", "segment", "entities", "json"}));
      }
      d.type = *type;
      for (auto [key, field] : {std::pair{"reference", &d.reference}, std::pair{"title", &d.title},
                                std::pair{"unit", &d.unit}}) {
        Result<std::string> v = GetString(at, list[i], key, true);
        if (!v.ok()) return v.status();
        *field = *v;
      }
      const json& deps = list[i]["depends_on"];
      if (!deps.is_array()) return at.Error("'depends_on' must be an array of descriptor names");
      for (const json& dep : deps) {
        if (!dep.is_string())
          return at.Error("'depends_on' must hold descriptor names, got " + TypeName(dep));
        d.depends_on.push_back(dep.get<std::string>());
      }
      if (book.descriptor_index_.count(d.name)) {
        return at.Error("descriptor " + Quoted(d.name) + " is listed twice");
      }
      book.descriptor_index_[d.name] = book.descriptors_.size();
      book.descriptors_.push_back(std::move(d));
      places.push_back(at);
    }
    std::vector<std::string> names;
    for (const auto& d : book.descriptors_) names.push_back(d.name);
    for (size_t i = 0; i < book.descriptors_.size(); ++i) {
      const DescriptorRule& d = book.descriptors_[i];
      for (const auto& dep : d.depends_on) {
        if (!book.descriptor_index_.count(dep)) {
          return places[i].Error("depends on unknown descriptor " + Quoted(dep) + "; " +
                                 ExpectedOneOf(dep, names));
        }
        if (dep == d.name) return places[i].Error("depends on itself");
      }
    }
    // Depth-first search for cycles; the finishing order is the dependency order.
    enum Mark { kNew, kOpen, kDone };
    std::vector<Mark> mark(book.descriptors_.size(), kNew);
    std::vector<std::string> path;
    std::function<Status(size_t)> visit = [&](size_t i) -> Status {
      mark[i] = kOpen;
      path.push_back(book.descriptors_[i].name);
      for (const auto& dep : book.descriptors_[i].depends_on) {
        const size_t j = book.descriptor_index_.at(dep);
        if (mark[j] == kOpen) {
          std::string cycle;
          auto from = std::find(path.begin(), path.end(), dep);
          for (auto it = from; it != path.end(); ++it) cycle += *it + " -> ";
          return file.Error("dependency cycle: " + cycle + dep +
                            "; expected the dependencies to form a hierarchy (Table 3.4)");
        }
        if (mark[j] == kNew) AEX_RETURN_IF_ERROR(visit(j));
      }
      mark[i] = kDone;
      path.pop_back();
      book.order_.push_back(book.descriptors_[i].name);
      return Status::Ok();
    };
    for (size_t i = 0; i < book.descriptors_.size(); ++i) {
      if (mark[i] == kNew) AEX_RETURN_IF_ERROR(visit(i));
    }
  }

  // --- costs ---
  {
    Result<json> root = ParseJson(costs_file);
    if (!root.ok()) return root.status();
    const Where file(costs_file.name);
    AEX_RETURN_IF_ERROR(CheckFormat(file, *root, "aex-costs/1"));
    AEX_RETURN_IF_ERROR(CheckKeys(file, *root, {"format", "sensors"}, {"about"}));
    const json& list = (*root)["sensors"];
    if (!list.is_array()) return file.Error("'sensors' must be an array");
    std::vector<std::string> sensor_names, descriptor_names;
    for (const auto& s : book.sensors_) sensor_names.push_back(s.name);
    for (const auto& d : book.descriptors_) descriptor_names.push_back(d.name);
    std::set<std::string> seen_sensors;
    for (size_t i = 0; i < list.size(); ++i) {
      Where at = file.At("sensors[" + std::to_string(i) + "]");
      AEX_RETURN_IF_ERROR(CheckKeys(at, list[i], {"sensor", "extracts"}, {"about"}));
      Result<std::string> sensor = GetString(at, list[i], "sensor");
      if (!sensor.ok()) return sensor.status();
      at = file.At("sensors[" + std::to_string(i) + "] (" + *sensor + ")");
      if (!book.sensor_index_.count(*sensor)) {
        return at.Error("unknown sensor " + Quoted(*sensor) + "; " +
                        ExpectedOneOf(*sensor, sensor_names) + " (" + sensors_file.name + ")");
      }
      if (!seen_sensors.insert(*sensor).second) return at.Error("sensor listed twice");
      const json& extracts = list[i]["extracts"];
      if (!extracts.is_array()) return at.Error("'extracts' must be an array");
      for (size_t k = 0; k < extracts.size(); ++k) {
        Where cell = at.At("extracts[" + std::to_string(k) + "]");
        AEX_RETURN_IF_ERROR(CheckKeys(
            cell, extracts[k], {"descriptor", "cost", "reliability", "accuracy", "complexity_s"},
            {"about"}));
        Extraction x;
        x.sensor = *sensor;
        Result<std::string> descriptor = GetString(cell, extracts[k], "descriptor");
        if (!descriptor.ok()) return descriptor.status();
        x.descriptor = *descriptor;
        cell = at.At("extracts[" + std::to_string(k) + "] (" + x.descriptor + ")");
        if (!book.descriptor_index_.count(x.descriptor)) {
          return cell.Error("unknown descriptor " + Quoted(x.descriptor) + "; " +
                            ExpectedOneOf(x.descriptor, descriptor_names) + " (" +
                            descriptors_file.name + ")");
        }
        Result<double> cost = GetNumber(cell, extracts[k], "cost");
        Result<double> reliability = GetNumber(cell, extracts[k], "reliability");
        Result<double> accuracy = GetNumber(cell, extracts[k], "accuracy");
        Result<double> complexity = GetNumber(cell, extracts[k], "complexity_s");
        for (const auto* r : {&cost, &reliability, &accuracy, &complexity}) {
          if (!r->ok()) return r->status();
        }
        x.cost = *cost;
        x.reliability = *reliability;
        x.accuracy = *accuracy;
        x.complexity_s = *complexity;
        if (x.cost < 0) {
          return cell.Error("cost " + std::to_string(x.cost) +
                            " is negative; expected a positive number (leave the descriptor out "
                            "where the sensor cannot extract it)");
        }
        if (x.cost == 0) {
          return cell.Error(
              "cost 0 means the sensor cannot extract the descriptor; leave the "
              "entry out instead");
        }
        if (!(x.reliability > 0 && x.reliability <= 1)) {
          return cell.Error("reliability must be a probability in (0, 1]");
        }
        if (x.accuracy < 0) return cell.Error("accuracy is an expected error; expected >= 0");
        if (x.complexity_s < 0) return cell.Error("complexity_s is a time; expected >= 0");
        const auto key = std::make_pair(x.descriptor, x.sensor);
        if (book.extraction_index_.count(key)) return cell.Error("listed twice for this sensor");
        book.extraction_index_[key] = book.extractions_.size();
        book.extractions_.push_back(std::move(x));
      }
    }
  }
  return book;
}

const SensorRule* Rulebook::sensor(const std::string& name) const {
  auto it = sensor_index_.find(name);
  return it == sensor_index_.end() ? nullptr : &sensors_[it->second];
}

const DescriptorRule* Rulebook::descriptor(const std::string& name) const {
  auto it = descriptor_index_.find(name);
  return it == descriptor_index_.end() ? nullptr : &descriptors_[it->second];
}

const Extraction* Rulebook::extraction(const std::string& descriptor,
                                       const std::string& sensor) const {
  auto it = extraction_index_.find({descriptor, sensor});
  return it == extraction_index_.end() ? nullptr : &extractions_[it->second];
}

double Rulebook::cost(const std::string& descriptor, const std::string& sensor) const {
  const Extraction* x = extraction(descriptor, sensor);
  return x ? x->cost : 0.0;
}

Status Rulebook::RegisterDescriptors(blackboard::DescriptorRegistry* registry) const {
  for (const DescriptorRule& d : descriptors_) {
    AEX_RETURN_IF_ERROR(registry->Register({d.name, d.level, d.type, d.reference, d.title}));
  }
  return Status::Ok();
}

}  // namespace aex::rules
