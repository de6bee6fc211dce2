cmake_minimum_required(VERSION 3.25)
project(wsmoe VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WSMOE_OPENMP "Use OpenMP for trials and large EM (off for sanitizer and fuzz builds)" ON)
option(WSMOE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(WSMOE_NATIVE "Tune for this machine (-march=native); OFF gives a portable x86-64 build" ON)
option(WSMOE_BUILD_TESTS "Build the test suite" ON)
option(WSMOE_MPI "Run wsmoe sweep across the ranks of mpirun when MPI (Open MPI) is found" ON)
set(WSMOE_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined or thread (clang, with WSMOE_OPENMP=OFF; scripts/test-sanitizers.sh)")
option(WSMOE_FUZZ "Build the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh)" OFF)
option(WSMOE_PYTHON "Build the Python module (python/) when Debian's python3, its headers and pybind11 are found" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(WSMOE_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
# WSMOE_HAVE_MPI: MPI found and wanted; without it `wsmoe sweep` runs in one process only.
set(WSMOE_HAVE_MPI OFF)
if(WSMOE_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(WSMOE_HAVE_MPI ON)
  else()
    message(STATUS "MPI not found: wsmoe sweep is built without MPI (install libopenmpi-dev)")
  endif()
endif()

# Common compile settings for every wsmoe target.
add_library(wsmoe_flags INTERFACE)
target_compile_options(wsmoe_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 reports false positives inside its own AVX-512 intrinsics as inlined by Eigen.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(WSMOE_WERROR)
  target_compile_options(wsmoe_flags INTERFACE -Werror)
endif()
# The engine's libraries are position-independent code (backend/core, backend/experiment), so that one build
# of them serves the programs and the Python module (a shared object). -fno-semantic-interposition lets the
# compiler inline and optimise their own functions as it does in an executable: the arithmetic is the same,
# instruction for instruction, as without -fPIC, so the programs' figures do not depend on the module.
target_compile_options(wsmoe_flags INTERFACE -fno-semantic-interposition)
# The portable build: x86-64-v2, plus the same program for each level of WSMOE_ISA_VARIANTS, built as
# sub-builds of this tree with WSMOE_VARIANT_OF_LEVEL set and placed beside build/wsmoe as build/wsmoe-<level>;
# wsmoe runs the widest of them the CPU runs (backend/cli/isa.hpp). None in sanitizer or fuzz builds.
set(WSMOE_VARIANT_OF_LEVEL "" CACHE STRING
    "Set by the portable build for its sub-builds: the x86-64 level (-march) of this variant")
set(WSMOE_ISA_VARIANTS "x86-64-v3;x86-64-v4" CACHE STRING
    "The portable build's variants (empty: the x86-64-v2 build alone); native, sanitizer and fuzz builds have none")
set(WSMOE_VARIANTS_BUILT "")
if(NOT WSMOE_NATIVE AND NOT WSMOE_VARIANT_OF_LEVEL AND NOT WSMOE_SANITIZE AND NOT WSMOE_FUZZ)
  set(WSMOE_VARIANTS_BUILT "${WSMOE_ISA_VARIANTS}")
endif()
if(WSMOE_NATIVE)
  set(WSMOE_ARCH_FLAG -march=native)
  set(WSMOE_BUILD_KIND "native")
elseif(WSMOE_VARIANT_OF_LEVEL)
  set(WSMOE_ARCH_FLAG -march=${WSMOE_VARIANT_OF_LEVEL})
  set(WSMOE_BUILD_KIND "portable, ${WSMOE_VARIANT_OF_LEVEL} variant")
  target_compile_definitions(wsmoe_flags INTERFACE WSMOE_ISA_VARIANT)
else()
  set(WSMOE_ARCH_FLAG -march=x86-64-v2)
  set(WSMOE_BUILD_KIND "portable")
endif()
target_compile_options(wsmoe_flags INTERFACE ${WSMOE_ARCH_FLAG})
# The flags `wsmoe --version` and `wsmoe bench` report: the build type's optimisation flags and the -march.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}} ${WSMOE_ARCH_FLAG}" WSMOE_BUILD_FLAGS)
string(REGEX REPLACE " +" " " WSMOE_BUILD_FLAGS "${WSMOE_BUILD_FLAGS}")
target_compile_definitions(wsmoe_flags INTERFACE
  WSMOE_BUILD_KIND="${WSMOE_BUILD_KIND}"
  WSMOE_BUILD_FLAGS="${WSMOE_BUILD_FLAGS}"
  WSMOE_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

if(WSMOE_SANITIZE)
  # A finding stops the program (and so fails its test) instead of only printing.
  add_compile_options(-fsanitize=${WSMOE_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${WSMOE_SANITIZE})
endif()
if(WSMOE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# WSMOE_HAVE_PYTHON: the Python module (python/) wanted, and Debian's python3, its headers and pybind11 found.
set(WSMOE_HAVE_PYTHON OFF)
if(WSMOE_PYTHON)
  # Debian's interpreter, not one a pyenv puts first on PATH (its numpy and pytest are Debian's too).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(WSMOE_HAVE_PYTHON ON)
  else()
    message(STATUS "Python module not built: install pybind11-dev and python3-dev (or -DWSMOE_PYTHON=OFF)")
  endif()
endif()

add_subdirectory(backend)
if(WSMOE_HAVE_PYTHON)
  add_subdirectory(python)
endif()
if(WSMOE_FUZZ)
  add_subdirectory(fuzz)
endif()

if(WSMOE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
