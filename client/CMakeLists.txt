# client/: aex, the operator's command-line client of aexd.
find_package(Boost 1.74 REQUIRED)
add_executable(aex aex.cc)
target_link_libraries(aex PRIVATE aex_base nlohmann_json::nlohmann_json Boost::headers Threads::Threads CLI11::CLI11)
