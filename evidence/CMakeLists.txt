# evidence/: the reference's experiments explored by the code as it is, written as
# docs/experiments.md with pictures (scripts/evidence.sh), and the checks the integration
# tests assert.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(aex_evidence run.cc generated.cc pictures.cc experiments.cc sweep.cc performance.cc)
target_link_libraries(aex_evidence PUBLIC aex_daemon aex_blackboard aex_modeler aex_exploration
                      aex_ks_range nlohmann_json::nlohmann_json PRIVATE ${OpenCV_LIBS})

add_executable(evidence main.cc)
target_link_libraries(evidence PRIVATE aex_evidence)
target_compile_definitions(evidence PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}"
                           AEX_BENCH_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(evidence aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
