add_library(aex_ks_integration integration/integrate.cc)
target_link_libraries(aex_ks_integration
  PUBLIC aex_blackboard aex_modeler
  PRIVATE nlohmann_json::nlohmann_json)

add_library(aex_ks_vision vision/dynamic_threshold.cc)
target_link_libraries(aex_ks_vision PUBLIC aex_base)
