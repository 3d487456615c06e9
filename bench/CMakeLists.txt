add_executable(blackboard_bench blackboard_bench.cc)
target_link_libraries(blackboard_bench PRIVATE aex_blackboard SQLite::SQLite3 benchmark::benchmark
                      Threads::Threads)

find_package(Qhull REQUIRED)
add_executable(modeler_bench modeler_bench.cc ../tests/support/qhull_halfspaces.cc)
target_link_libraries(modeler_bench PRIVATE aex_modeler Qhull::qhull_r benchmark::benchmark)

add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE aex_sim benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_executable(knowledge_sources_bench knowledge_sources_bench.cc)
target_link_libraries(knowledge_sources_bench PRIVATE aex_ks_vision aex_ks_range aex_sim
                      ${OpenCV_LIBS} benchmark::benchmark)
target_compile_definitions(knowledge_sources_bench PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(scheduler_bench scheduler_bench.cc)
target_link_libraries(scheduler_bench PRIVATE aex_scheduler benchmark::benchmark)
target_compile_definitions(scheduler_bench PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(service_bench service_bench.cc)
target_link_libraries(service_bench PRIVATE aex_daemon nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(service_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(service_bench PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(service_bench aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)

add_executable(generality generality.cc)
target_link_libraries(generality PRIVATE aex_evidence)
target_compile_definitions(generality PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(generality aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
