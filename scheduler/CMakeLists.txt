add_library(aex_scheduler rulebook.cc cost.cc agenda.cc controller.cc)
target_link_libraries(aex_scheduler PUBLIC aex_blackboard PRIVATE nlohmann_json::nlohmann_json)
