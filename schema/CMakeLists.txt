file(GLOB AEX_MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
set(AEX_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/migrations.cc)
add_custom_command(
  OUTPUT ${AEX_MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} -DMIGRATIONS_DIR=${CMAKE_CURRENT_SOURCE_DIR}/migrations
          -DOUTPUT=${AEX_MIGRATIONS_CC} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${AEX_MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding schema migrations")
add_library(aex_schema ${AEX_MIGRATIONS_CC})
target_link_libraries(aex_schema PUBLIC aex_base)
