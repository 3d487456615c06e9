// An observation whose numbers are all in its meta JSON (a mechanism's readings and how it
// took them), for the knowledge sources that keep what they sensed that way.
#pragma once

#include <string>
#include <utility>

#include "blackboard/records.h"

namespace aex::knowledge_sources {

inline blackboard::Observation JsonObservation(std::string kind, std::string sensor,
                                               std::string meta_json,
                                               const std::string& data = "") {
  blackboard::Observation o;
  o.info.kind = std::move(kind);
  o.info.sensor = std::move(sensor);
  o.info.encoding = "json";
  o.info.meta_json = std::move(meta_json);
  o.data.assign(data.begin(), data.end());
  return o;
}

}  // namespace aex::knowledge_sources
