# The `wsmoe` command line, built at build/wsmoe.
find_package(CLI11 REQUIRED)
add_library(wsmoe_cli_commands STATIC bench.cpp commands.cpp healthcheck.cpp input.cpp isa.cpp progress.cpp schema.cpp serve.cpp
            suite.cpp sweep.cpp)
target_include_directories(wsmoe_cli_commands PUBLIC ${PROJECT_SOURCE_DIR}/backend)
target_link_libraries(wsmoe_cli_commands PUBLIC wsmoe_experiment CLI11::CLI11 PRIVATE wsmoe_server wsmoe_flags)
# `wsmoe sweep` under mpirun: MPI stays in sweep_mpi.cpp.
if(WSMOE_HAVE_MPI)
  target_sources(wsmoe_cli_commands PRIVATE sweep_mpi.cpp)
  target_link_libraries(wsmoe_cli_commands PRIVATE MPI::MPI_CXX)
  target_compile_definitions(wsmoe_cli_commands PRIVATE WSMOE_HAVE_MPI)
endif()

add_executable(wsmoe main.cpp)
target_link_libraries(wsmoe PRIVATE wsmoe_cli_commands wsmoe_flags)
set_target_properties(wsmoe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The portable build's variants (cli/isa.hpp): this source tree built again for each level, wsmoe alone, with
# the options that shape the program passed on; each lands beside wsmoe as wsmoe-<level>.
include(ExternalProject)
foreach(level IN LISTS WSMOE_VARIANTS_BUILT)
  string(REPLACE "-" "_" target_level "${level}")
  ExternalProject_Add(wsmoe_variant_${target_level}
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/variants/${level}
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
               -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
               -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
               -DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}
               -DWSMOE_NATIVE=OFF -DWSMOE_VARIANT_OF_LEVEL=${level}
               -DWSMOE_OPENMP=${WSMOE_OPENMP} -DWSMOE_MPI=${WSMOE_MPI} -DWSMOE_WERROR=${WSMOE_WERROR}
               -DWSMOE_GIT_COMMIT=${WSMOE_GIT_COMMIT}
               -DWSMOE_BUILD_TESTS=OFF -DWSMOE_PYTHON=OFF
    BUILD_ALWAYS ON
    INSTALL_COMMAND ${CMAKE_COMMAND} -E copy <BINARY_DIR>/wsmoe ${CMAKE_BINARY_DIR}/wsmoe-${level})
  add_dependencies(wsmoe wsmoe_variant_${target_level})
endforeach()
