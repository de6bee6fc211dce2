find_package(doctest REQUIRED)

add_library(wsmoe_doctest_main OBJECT main.cpp)
target_link_libraries(wsmoe_doctest_main PUBLIC doctest::doctest)

# The headers that cost most to parse (doctest, Eigen, nlohmann/json), precompiled once with the flags of
# every test and reused by each test executable. A definition a test adds (WSMOE_BINARY, …) does not touch
# these headers, so GCC and clang accept the header there; a flag that does (-fPIC against -fPIE, say) makes
# CMake's -Winvalid-pch fail a -Werror build rather than parse the headers again in silence.
add_library(wsmoe_test_headers OBJECT test_headers.cpp)
target_link_libraries(wsmoe_test_headers PRIVATE wsmoe_experiment doctest::doctest wsmoe_flags)
target_precompile_headers(wsmoe_test_headers PRIVATE
  <doctest/doctest.h> <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <cmath> <filesystem> <fstream> <map> <set>
  <sstream> <string> <vector>)

# One executable and one ctest entry per test file (one feature each):
# tests/core/test_rls.cpp becomes the target and test `core_rls`.
function(wsmoe_add_tests folder libraries)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  foreach(source ${sources})
    get_filename_component(stem ${source} NAME_WE)
    string(REPLACE "test_" "" feature ${stem})
    set(target ${folder}_${feature})
    add_executable(${target} ${source} $<TARGET_OBJECTS:wsmoe_doctest_main>)
    target_link_libraries(${target} PRIVATE ${libraries} doctest::doctest wsmoe_flags)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_precompile_headers(${target} REUSE_FROM wsmoe_test_headers)
    add_test(NAME ${target} COMMAND ${target} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/..)
  endforeach()
endfunction()

# The core tests draw the built-in tasks (core/sine_fixture.hpp) from the experiment layer's table.
wsmoe_add_tests(core wsmoe_experiment)
wsmoe_add_tests(experiment wsmoe_experiment)
wsmoe_add_tests(server wsmoe_server)
wsmoe_add_tests(cli wsmoe_server)
# The hostile-input suite: tables of cases in hostile/cases, read by every entry point's test.
wsmoe_add_tests(hostile wsmoe_server)
file(GLOB hostile_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hostile/test_*.cpp)
foreach(source ${hostile_tests})
  get_filename_component(stem ${source} NAME_WE)
  string(REPLACE "test_" "hostile_" target ${stem})
  target_compile_definitions(${target} PRIVATE WSMOE_HOSTILE_CASES="${CMAKE_CURRENT_SOURCE_DIR}/hostile/cases")
endforeach()
# The CLI tests, hostile_cli and server_crash run the built binary.
set(binary_tests hostile_cli server_crash)
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.cpp)
foreach(source ${cli_tests})
  get_filename_component(stem ${source} NAME_WE)
  string(REPLACE "test_" "cli_" target ${stem})
  list(APPEND binary_tests ${target})
endforeach()
foreach(target ${binary_tests})
  target_compile_definitions(${target} PRIVATE WSMOE_BINARY="$<TARGET_FILE:wsmoe>")
  add_dependencies(${target} wsmoe)
endforeach()
# The variant choice is the command line's (cli/isa.hpp).
target_link_libraries(cli_isa_variants PRIVATE wsmoe_cli_commands)
# The sweep tests also run the binary under mpirun when it was built with MPI.
if(WSMOE_HAVE_MPI)
  target_compile_definitions(cli_sweep PRIVATE WSMOE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# docker/Dockerfile and docker/compose.yaml, checked against the built binary (no Docker engine needed).
add_test(NAME docker_dockerfile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/test_dockerfile.sh $<TARGET_FILE:wsmoe>)
