add_library(aex_geometry pose.cc frames.cc plane.cc ray.cc polygon.cc polytope.cc polyhedron.cc union_boundary.cc)
target_link_libraries(aex_geometry PUBLIC aex_base Eigen3::Eigen)
