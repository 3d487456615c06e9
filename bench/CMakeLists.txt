add_executable(blackboard_bench blackboard_bench.cc)
target_link_libraries(blackboard_bench PRIVATE aex_blackboard SQLite::SQLite3 benchmark::benchmark
                      Threads::Threads)
