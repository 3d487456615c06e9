# drivers/: the device interfaces (header-only) and sim/, the simulated workcell.
add_library(aex_drivers devices.cc)
target_link_libraries(aex_drivers PUBLIC aex_geometry)

add_library(aex_sim sim/scene.cc sim/world.cc sim/profiles.cc sim/camera.cc sim/range.cc sim/arm.cc sim/touch.cc
  sim/workcell.cc sim/random_scene.cc sim/reachability.cc)
target_link_libraries(aex_sim PUBLIC aex_drivers PRIVATE nlohmann_json::nlohmann_json)
