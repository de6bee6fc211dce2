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
# wsmoe_experiment for the programs; wsmoe_experiment_pic over wsmoe_core_pic for the Python module.
set(experiment_targets wsmoe_experiment:wsmoe_core)  # each library : the core it builds on
if(WSMOE_HAVE_PYTHON)
  list(APPEND experiment_targets wsmoe_experiment_pic:wsmoe_core_pic)
endif()
foreach(pair IN LISTS experiment_targets)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 target)
  list(GET pair 1 core_target)
  add_library(${target} ${experiment_sources})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/backend)
  target_link_libraries(${target} PUBLIC ${core_target} nlohmann_json::nlohmann_json PRIVATE wsmoe_flags)
  target_compile_definitions(${target} PRIVATE
    WSMOE_SOURCE_DATASET_DIR="${PROJECT_SOURCE_DIR}/datasets"
    WSMOE_VERSION="${PROJECT_VERSION}"
    WSMOE_GIT_COMMIT="${WSMOE_GIT_COMMIT}")
endforeach()
if(WSMOE_HAVE_PYTHON)
  set_target_properties(wsmoe_experiment_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
