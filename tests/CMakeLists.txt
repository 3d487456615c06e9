include(GoogleTest)

# One test program per source folder, named after it.
function(aex_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE AEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             AEX_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

aex_test(base_tests
  SOURCES base/json_file_test.cc base/base64_test.cc base/heap_test.cc
  LIBS aex_base)
aex_test(geometry_tests
  SOURCES geometry/pose_test.cc geometry/plane_test.cc geometry/polygon_test.cc
  LIBS aex_geometry)
# Qhull is an independent oracle for the modeler's tests and benchmark, nothing else.
find_package(Qhull REQUIRED)
add_library(aex_test_qhull STATIC support/qhull_halfspaces.cc)
target_link_libraries(aex_test_qhull PUBLIC aex_geometry Qhull::qhull_r)

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
aex_test(modeler_tests
  SOURCES modeler/halfspace_modeler_test.cc modeler/qhull_oracle_test.cc modeler/export_test.cc
          modeler/fusion_test.cc modeler/evidence_model_test.cc
  LIBS aex_modeler aex_ks_common aex_test_qhull ${OpenCV_LIBS})
aex_test(blackboard_tests
  SOURCES blackboard/value_test.cc blackboard/blackboard_test.cc blackboard/sqlite_store_test.cc
          blackboard/crash_test.cc blackboard/pending_test.cc
  LIBS aex_blackboard SQLite::SQLite3)
aex_test(schema_tests
  SOURCES schema/migrations_test.cc
  LIBS aex_schema aex_blackboard SQLite::SQLite3)
aex_test(drivers_tests
  SOURCES drivers/sim/scene_test.cc drivers/sim/devices_test.cc drivers/sim/touch_test.cc
          drivers/sim/random_scene_test.cc
  LIBS aex_sim nlohmann_json::nlohmann_json)
aex_test(knowledge_sources_tests
  SOURCES knowledge_sources/integration_test.cc knowledge_sources/coverage_test.cc
          knowledge_sources/dynamic_threshold_test.cc
          knowledge_sources/localize_test.cc knowledge_sources/line_fit_test.cc
          knowledge_sources/surface_normal_test.cc knowledge_sources/surface_count_test.cc
          knowledge_sources/segmentation_test.cc knowledge_sources/planar_patches_test.cc
          knowledge_sources/range_sources_test.cc knowledge_sources/face_view_test.cc
          knowledge_sources/outline_test.cc knowledge_sources/force_sources_test.cc
          knowledge_sources/force_normal_test.cc knowledge_sources/imprint_type_test.cc
          knowledge_sources/composite_test.cc knowledge_sources/tactile_sources_test.cc
          knowledge_sources/edges_test.cc knowledge_sources/tracking_test.cc
          knowledge_sources/vision_sources_test.cc
  LIBS aex_ks_integration aex_ks_vision aex_ks_range aex_ks_force aex_ks_tactile aex_sim aex_scheduler
       nlohmann_json::nlohmann_json)
# Plugins that must be refused, built into a directory of their own.
foreach(bad old_version bad_spec)
  add_library(aex_test_plugin_${bad} MODULE knowledge_sources/plugins/${bad}.cc)
  target_link_libraries(aex_test_plugin_${bad} PRIVATE aex_blackboard)
  set_target_properties(aex_test_plugin_${bad} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_plugins OUTPUT_NAME ${bad} PREFIX lib)
endforeach()
aex_test(plugin_tests
  SOURCES knowledge_sources/plugin_loader_test.cc
  LIBS aex_ks_registry aex_sim)
target_compile_definitions(plugin_tests PRIVATE AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}"
                           AEX_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins")
add_dependencies(plugin_tests aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin aex_test_plugin_old_version aex_test_plugin_bad_spec)
aex_test(rules_tests
  SOURCES rules/rulebook_test.cc
  LIBS aex_rules nlohmann_json::nlohmann_json)
aex_test(scheduler_tests
  SOURCES scheduler/cost_test.cc scheduler/agenda_test.cc scheduler/explanation_test.cc
  LIBS aex_scheduler nlohmann_json::nlohmann_json)
aex_test(exploration_tests
  SOURCES exploration/engine_test.cc exploration/recovery_test.cc exploration/haptic_test.cc
          exploration/views_test.cc
  LIBS aex_exploration aex_daemon nlohmann_json::nlohmann_json)
target_compile_definitions(exploration_tests PRIVATE AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(exploration_tests aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
aex_test(daemon_tests
  SOURCES daemon/demo_test.cc daemon/explore_test.cc daemon/explore_control_test.cc daemon/rpc_test.cc
          daemon/service_test.cc daemon/server_test.cc
  LIBS aex_daemon SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_tests PRIVATE AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(daemon_tests aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
add_dependencies(daemon_tests aexd aex aex_test_plugin_old_version aex_test_plugin_bad_spec)
aex_test(evidence_tests
  SOURCES evidence/experiments_test.cc evidence/sweep_test.cc evidence/performance_test.cc
          evidence/generated_test.cc
  LIBS aex_evidence ${OpenCV_LIBS})
target_compile_definitions(evidence_tests PRIVATE AEX_PLUGIN_DIR="${AEX_PLUGIN_DIR}")
add_dependencies(evidence_tests aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)

# deploy/: the systemd unit as systemd-analyze sees it.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  add_test(NAME deploy_unit_verifies
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/verify_unit.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:aexd>)
endif()

# The README's main job: scripts/demo.sh with this tree's programs.
add_test(NAME main_job_demo
         COMMAND env AEX_BUILD_DIR=${CMAKE_BINARY_DIR} AEX_DEMO_DIR=${CMAKE_BINARY_DIR}/demo-test
                 bash ${CMAKE_SOURCE_DIR}/scripts/demo.sh)
set_tests_properties(main_job_demo PROPERTIES
  PASS_REGULAR_EXPRESSION "stopped: nothing applicable is left.*compliant.*convex.*the report: ")
