# exploration/: the engine every front end shares, the order replayer and the report.
add_library(aex_exploration engine.cc order.cc report.cc)
target_link_libraries(aex_exploration
  PUBLIC aex_blackboard aex_rules aex_scheduler aex_ks_registry aex_drivers
  PRIVATE aex_ks_integration aex_ks_force nlohmann_json::nlohmann_json)
