add_library(aex_modeler polyhedron.cc halfspace_modeler.cc features.cc)
target_link_libraries(aex_modeler PUBLIC aex_geometry)
