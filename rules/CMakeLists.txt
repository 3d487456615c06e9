# rules/: the rules as data (*.json) and the code that reads and checks them.
add_library(aex_rules rulebook.cc scheduling_policy.cc)
target_link_libraries(aex_rules PUBLIC aex_blackboard PRIVATE nlohmann_json::nlohmann_json)
