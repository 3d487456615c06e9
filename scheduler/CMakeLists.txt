add_library(aex_scheduler cost.cc agenda.cc controller.cc explanation.cc)
target_link_libraries(aex_scheduler PUBLIC aex_blackboard aex_rules PRIVATE nlohmann_json::nlohmann_json)
