# The maths of wsmoe: Eigen and OpenMP only; no files, JSON or HTTP.
set(core_sources
  gaussian.cpp
  linalg.cpp
  rng.cpp
  model.cpp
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
  learner.cpp
)
# wsmoe_core for the programs; wsmoe_core_pic, compiled as position-independent code, for the Python module
# (a shared object), so that the programs keep the code they had without it.
set(core_targets wsmoe_core)
if(WSMOE_HAVE_PYTHON)
  list(APPEND core_targets wsmoe_core_pic)
endif()
foreach(target IN LISTS core_targets)
  add_library(${target} ${core_sources})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/backend)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen PRIVATE wsmoe_flags)
  # The block kernels' `omp simd` loops vectorise with or without WSMOE_OPENMP (batch.hpp).
  target_compile_options(${target} PRIVATE -fopenmp-simd)
  if(WSMOE_OPENMP)
    target_link_libraries(${target} PUBLIC OpenMP::OpenMP_CXX)
    target_compile_definitions(${target} PUBLIC WSMOE_HAVE_OPENMP=1)
  endif()
endforeach()
if(WSMOE_HAVE_PYTHON)
  set_target_properties(wsmoe_core_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
