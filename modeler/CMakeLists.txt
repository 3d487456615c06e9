add_library(aex_modeler halfspace_modeler.cc features.cc)
target_link_libraries(aex_modeler PUBLIC aex_geometry)
