find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(aex_ks_integration integration/coverage.cc integration/integrate.cc integration/pose_doubt.cc
            integration/source.cc)
target_link_libraries(aex_ks_integration
  PUBLIC aex_blackboard aex_modeler aex_drivers
  PRIVATE nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(aex_ks_integration PRIVATE ${OpenCV_INCLUDE_DIRS})

# What several modalities' knowledge sources share.
add_library(aex_ks_common common/post_objects.cc common/flange.cc common/png.cc)
target_link_libraries(aex_ks_common PUBLIC aex_blackboard aex_geometry
                      PRIVATE nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(aex_ks_common PRIVATE ${OpenCV_INCLUDE_DIRS})
add_library(aex_ks_vision vision/dynamic_threshold.cc vision/localize.cc vision/sources.cc)
target_link_libraries(aex_ks_vision PUBLIC aex_drivers aex_blackboard PRIVATE aex_ks_common nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(aex_ks_vision PRIVATE ${OpenCV_INCLUDE_DIRS})

add_library(aex_ks_range
  range/line_fit.cc range/surface_normal.cc range/surface_count.cc range/segmentation.cc range/planar_patches.cc range/face_view.cc
  range/workspace_scan.cc range/scan.cc range/outline.cc range/sources.cc)
target_link_libraries(aex_ks_range
  PUBLIC aex_geometry aex_blackboard aex_drivers aex_ks_common
  PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(aex_ks_range PRIVATE ${OpenCV_INCLUDE_DIRS})

add_library(aex_ks_force force/force_normal.cc force/probe.cc force/calibration.cc force/sources.cc)
target_link_libraries(aex_ks_force PUBLIC aex_geometry aex_blackboard aex_drivers PRIVATE aex_ks_common nlohmann_json::nlohmann_json)

add_library(aex_ks_tactile tactile/composite.cc tactile/edges.cc tactile/tracking.cc tactile/imprint_type.cc
            tactile/sources.cc)
target_link_libraries(aex_ks_tactile PUBLIC aex_geometry aex_blackboard aex_drivers
  PRIVATE aex_ks_common aex_modeler nlohmann_json::nlohmann_json)

# The knowledge-source interface and the plugin registry.
add_library(aex_ks_registry plugin_loader.cc)
target_link_libraries(aex_ks_registry PUBLIC aex_blackboard aex_drivers aex_rules PRIVATE ${CMAKE_DL_LIBS})

# Plugins: one shared library per modality, loaded by aexd from the plugin directory. Only the
# two entry points are exported: the plugin's own code is compiled with hidden visibility and
# the static libraries it links are kept out of its dynamic symbol table.
function(aex_plugin target)
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL)
endfunction()
add_library(aex_vision_plugin MODULE vision/plugin.cc)
target_link_libraries(aex_vision_plugin PRIVATE aex_ks_vision)
aex_plugin(aex_vision_plugin)
set_target_properties(aex_vision_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AEX_PLUGIN_DIR}
                      OUTPUT_NAME aex_vision PREFIX lib)
add_library(aex_range_plugin MODULE range/plugin.cc)
target_link_libraries(aex_range_plugin PRIVATE aex_ks_range)
aex_plugin(aex_range_plugin)
set_target_properties(aex_range_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AEX_PLUGIN_DIR}
                      OUTPUT_NAME aex_range PREFIX lib)
add_library(aex_force_plugin MODULE force/plugin.cc)
target_link_libraries(aex_force_plugin PRIVATE aex_ks_force)
aex_plugin(aex_force_plugin)
set_target_properties(aex_force_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AEX_PLUGIN_DIR}
                      OUTPUT_NAME aex_force PREFIX lib)
add_library(aex_tactile_plugin MODULE tactile/plugin.cc)
target_link_libraries(aex_tactile_plugin PRIVATE aex_ks_tactile)
aex_plugin(aex_tactile_plugin)
set_target_properties(aex_tactile_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AEX_PLUGIN_DIR}
                      OUTPUT_NAME aex_tactile PREFIX lib)

# Every plugin, for building only what aexd runs.
add_custom_target(aex_plugins DEPENDS aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin)
