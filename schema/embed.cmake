# Generates a C++ file that holds every schema/migrations/NNNN_name.sql as a string literal.
# Called at build time: cmake -DMIGRATIONS_DIR=... -DOUTPUT=... -P embed.cmake
file(GLOB files "${MIGRATIONS_DIR}/[0-9][0-9][0-9][0-9]_*.sql")
list(SORT files)
set(body "")
set(expected 1)
foreach(f IN LISTS files)
  get_filename_component(base "${f}" NAME_WE)
  string(SUBSTRING "${base}" 0 4 number)
  string(SUBSTRING "${base}" 5 -1 name)
  math(EXPR version "${number}")
  if(NOT version EQUAL expected)
    message(FATAL_ERROR "schema migration ${f}: expected number ${expected}, found ${version}")
  endif()
  math(EXPR expected "${expected} + 1")
  file(READ "${f}" sql)
  string(APPEND body "  {${version}, \"${name}\", R\"aexsql(${sql})aexsql\"},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "// Generated from schema/migrations by schema/embed.cmake. Do not edit.
#include \"schema/migrations.h\"

namespace aex::schema {
namespace {
constexpr Migration kMigrations[] = {
${body}};
}  // namespace

std::span<const Migration> Migrations() { return kMigrations; }
int LatestVersion() { return kMigrations[std::size(kMigrations) - 1].version; }

}  // namespace aex::schema
")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT}.tmp" "${OUTPUT}")
