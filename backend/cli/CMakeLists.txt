# The `wsmoe` command line, built at build/wsmoe.
find_package(CLI11 REQUIRED)
add_library(wsmoe_cli_commands STATIC bench.cpp commands.cpp healthcheck.cpp input.cpp progress.cpp schema.cpp serve.cpp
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
