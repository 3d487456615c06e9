add_library(aex_blackboard types.cc value.cc registry.cc state.cc memory_store.cc
            sqlite_store.cc pending.cc blackboard.cc)
target_link_libraries(aex_blackboard
  PUBLIC aex_geometry
  PRIVATE aex_schema SQLite::SQLite3 nlohmann_json::nlohmann_json Threads::Threads)
