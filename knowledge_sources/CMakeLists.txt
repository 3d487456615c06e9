add_library(aex_ks_integration integration/integrate.cc)
target_link_libraries(aex_ks_integration
  PUBLIC aex_blackboard aex_modeler
  PRIVATE nlohmann_json::nlohmann_json)

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(aex_ks_vision vision/dynamic_threshold.cc vision/localize.cc)
target_link_libraries(aex_ks_vision PUBLIC aex_drivers PRIVATE ${OpenCV_LIBS})
target_include_directories(aex_ks_vision PRIVATE ${OpenCV_INCLUDE_DIRS})

add_library(aex_ks_range range/line_fit.cc range/surface_normal.cc)
target_link_libraries(aex_ks_range PUBLIC aex_geometry)
