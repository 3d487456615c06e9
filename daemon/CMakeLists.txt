find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(aex_daemon print.cc demo.cc sim_render.cc explore.cc sim_cell.cc config.cc rpc.cc service.cc server.cc sessions.cc sim_random.cc
            serve.cc)
target_link_libraries(aex_daemon PUBLIC aex_blackboard aex_scheduler aex_sim aex_modeler aex_ks_registry aex_exploration aex_ks_common
                      aex_ks_integration aex_ks_force PRIVATE nlohmann_json::nlohmann_json Boost::headers Threads::Threads PkgConfig::SYSTEMD)

add_executable(aexd main.cc)
target_link_libraries(aexd PRIVATE aex_daemon aex_ks_registry CLI11::CLI11)
target_compile_definitions(aexd PRIVATE AEX_DEFAULT_RULES_DIR="${CMAKE_SOURCE_DIR}/rules"
                           AEX_DEFAULT_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(aexd aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
