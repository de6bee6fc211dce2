# Experiments: config and its validation, datasets, splits, trials, metrics,
# output files and the JSON (de)serialisation of configs and models.
find_package(nlohmann_json 3 REQUIRED)

# The commit config.json records: -DWSMOE_GIT_COMMIT=… (docker/Dockerfile, which builds outside a
# checkout), else git's HEAD, else "unknown".
if(NOT WSMOE_GIT_COMMIT)
  execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE WSMOE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_result)
  if(NOT git_result EQUAL 0 OR NOT WSMOE_GIT_COMMIT)
    set(WSMOE_GIT_COMMIT "unknown")
  endif()
endif()
file(GLOB experiment_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wsmoe_experiment ${experiment_sources})
set_target_properties(wsmoe_experiment PROPERTIES POSITION_INDEPENDENT_CODE ON)  # the Python module links it too
target_include_directories(wsmoe_experiment PUBLIC ${PROJECT_SOURCE_DIR}/backend)
target_link_libraries(wsmoe_experiment PUBLIC wsmoe_core nlohmann_json::nlohmann_json PRIVATE wsmoe_flags)
target_compile_definitions(wsmoe_experiment PRIVATE
  WSMOE_SOURCE_DATASET_DIR="${PROJECT_SOURCE_DIR}/datasets"
  WSMOE_VERSION="${PROJECT_VERSION}"
  WSMOE_GIT_COMMIT="${WSMOE_GIT_COMMIT}")
