add_library(aex_modeler halfspace_modeler.cc features.cc mesh_export.cc render.cc fusion.cc evidence_model.cc)
target_link_libraries(aex_modeler PUBLIC aex_geometry)
