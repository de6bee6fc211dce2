# The maths of wsmoe: Eigen and OpenMP only; no files, JSON or HTTP.
set(core_sources
  gaussian.cpp
  linalg.cpp
  rng.cpp
  model.cpp
  row_figures_cache.cpp
  batch.cpp
  rls.cpp
  online_experts.cpp
  online.cpp
  expert_statistics.cpp
  em.cpp
  evidence.cpp
  trust_region.cpp
  em_init.cpp
  merging.cpp
  pruning.cpp
  validation.cpp
  replay.cpp
  learner.cpp
)
add_library(wsmoe_core ${core_sources})
set_target_properties(wsmoe_core PROPERTIES POSITION_INDEPENDENT_CODE ON)  # the Python module links it too
target_include_directories(wsmoe_core PUBLIC ${PROJECT_SOURCE_DIR}/backend)
target_link_libraries(wsmoe_core PUBLIC Eigen3::Eigen PRIVATE wsmoe_flags)
# The block kernels' `omp simd` loops vectorise with or without WSMOE_OPENMP (batch.hpp).
target_compile_options(wsmoe_core PRIVATE -fopenmp-simd)
if(WSMOE_OPENMP)
  target_link_libraries(wsmoe_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(wsmoe_core PUBLIC WSMOE_HAVE_OPENMP=1)
endif()
