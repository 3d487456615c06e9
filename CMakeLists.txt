cmake_minimum_required(VERSION 3.25)
project(aex VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(AEX_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(AEX_BUILD_TESTS "Build the tests" ON)
option(AEX_BUILD_BENCH "Build the benchmarks" ON)
option(AEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer, -O1, assertions on" OFF)
set(AEX_SANITIZER_TREE "" CACHE PATH
    "A build tree made with AEX_SANITIZE=ON whose whole test suite runs as one test of this tree")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(AEX_SANITIZE)
  # Optimised (the exploration tests run 10-30x slower without), assertions kept.
  set(AEX_SANITIZER_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
      -fno-sanitize-recover=undefined)
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
  string(REPLACE "-O2" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
  add_compile_options(${AEX_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()

# Every target of the project gets the same warnings.
add_library(aex_warnings INTERFACE)
target_compile_options(aex_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wimplicit-fallthrough)
if(AEX_WERROR)
  target_compile_options(aex_warnings INTERFACE -Werror)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Knowledge-source plugins are shared libraries that link the project's static libraries.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(AEX_PLUGIN_DIR ${CMAKE_BINARY_DIR}/plugins)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Source folders are included from the top: #include "geometry/pose.h".
add_library(aex_base base/status.cc base/heap.cc base/json_file.cc base/base64.cc)
target_include_directories(aex_base PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(aex_base PUBLIC aex_warnings nlohmann_json::nlohmann_json)

add_subdirectory(geometry)
add_subdirectory(modeler)
add_subdirectory(schema)
add_subdirectory(blackboard)
add_subdirectory(rules)
add_subdirectory(drivers)
add_subdirectory(knowledge_sources)
add_subdirectory(scheduler)
add_subdirectory(exploration)
add_subdirectory(daemon)
add_subdirectory(evidence)
add_subdirectory(client)

# `cmake --install build --prefix /usr/local` (deploy/README.md).
include(GNUInstallDirs)
install(TARGETS aexd aex RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS aex_vision_plugin aex_range_plugin aex_force_plugin aex_tactile_plugin
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/aex/plugins)
install(DIRECTORY rules/ DESTINATION ${CMAKE_INSTALL_DATADIR}/aex/rules FILES_MATCHING PATTERN "*.json")
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/aex/scenes)
install(FILES docs/protocol.md docs/schema.md docs/design.md docs/scene-format.md docs/report-format.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES client/aex.bash-completion DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME aex)
install(FILES deploy/aexd.service DESTINATION lib/systemd/system)
install(FILES deploy/aexd.sysusers DESTINATION lib/sysusers.d RENAME aexd.conf)
install(FILES deploy/aexd.json DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/aexd)

if(AEX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  # The tree is formatted as .clang-format says.
  find_program(CLANG_FORMAT clang-format)
  if(CLANG_FORMAT AND NOT AEX_SANITIZE)
    add_test(NAME clang_format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-format.sh ${CLANG_FORMAT}
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  endif()
  if(AEX_SANITIZER_TREE)
    add_test(NAME sanitizers COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${AEX_SANITIZER_TREE} --output-on-failure)
    set_tests_properties(sanitizers PROPERTIES TIMEOUT 2400)
  endif()
endif()
if(AEX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
