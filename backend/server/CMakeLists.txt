# The embedded HTTP server (`wsmoe serve`): store, executor, event hub, routes,
# embedded dashboard files.
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library: its header must see the same
# CPPHTTPLIB_*_SUPPORT macros it was built with, which its pkg-config file gives.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The dashboard (frontend/ without node_modules/ and tests/) as a generated table.
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake)
set(frontend_dir ${PROJECT_SOURCE_DIR}/frontend)
# Globbed with CONFIGURE_DEPENDS so that an added or removed file re-runs the configuration.
file(GLOB_RECURSE frontend_probe CONFIGURE_DEPENDS LIST_DIRECTORIES false ${frontend_dir}/*)
wsmoe_frontend_files(${frontend_dir} frontend_files)
list(TRANSFORM frontend_files PREPEND ${frontend_dir}/)
set(embedded_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
add_custom_command(
  OUTPUT ${embedded_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DROOT=${frontend_dir} -DOUTPUT=${embedded_assets_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${frontend_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the dashboard's files"
  VERBATIM)

file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wsmoe_server ${server_sources} ${embedded_assets_cpp})
target_include_directories(wsmoe_server PUBLIC ${PROJECT_SOURCE_DIR}/backend)
target_link_libraries(wsmoe_server
  PUBLIC wsmoe_experiment PkgConfig::HTTPLIB Threads::Threads
  PRIVATE SQLite::SQLite3 wsmoe_flags)
