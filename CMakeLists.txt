cmake_minimum_required(VERSION 3.25)
project(hjzones VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HJZONES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HJZONES_BUILD_TESTS "Build the unit tests" ON)
option(HJZONES_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(HJZONES_BUILD_PYTHON "Build the Python module (pybind11) and its tests; not in sanitizer or fuzz builds" ON)
option(HJZONES_WERROR "Treat compiler warnings as errors (developer and CI builds)" OFF)
option(HJZONES_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; ASan + UBSan)" OFF)
option(HJZONES_MPI "Build the distributed solver (hjzones_mpi) and its tests when MPI is found" ON)
# The CPU the binaries are built for, as GCC's -march value: `native` (this machine, fastest),
# `x86-64-v3` (AVX2 + FMA: a portable binary for a package or a cluster), `x86-64` (any x86-64
# CPU), or any other -march value the compiler accepts; empty: the compiler's default.
set(HJZONES_ARCH "native" CACHE STRING "Target CPU (-march value): native, x86-64-v3, x86-64, ...")

if(HJZONES_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HJZONES_FUZZ=ON needs clang (libFuzzer), but the C++ compiler is "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}: configure a fresh "
                      "build folder with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "
                      "(scripts/fuzz.sh does)")
endif()

# Compiler cache: the Python package's build (pip, in a folder of its own) then reuses the objects
# of the project's build with the same flags instead of compiling the library again. Only where
# ccache is installed (scripts/install-deps.sh installs it) and no launcher is set already.
option(HJZONES_CCACHE "Compile through ccache when it is installed" ON)
if(HJZONES_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(HJZONES_CCACHE_PROGRAM ccache)
  if(HJZONES_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${HJZONES_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${HJZONES_CCACHE_PROGRAM})
  endif()
endif()

find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
# MPI is optional: without it (or with HJZONES_MPI=OFF) everything but the distributed solver
# builds and runs as one process. Not in fuzz builds (libFuzzer targets are single-process).
set(HJZONES_MPI_BUILT OFF)
if(HJZONES_MPI AND NOT HJZONES_FUZZ)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(HJZONES_MPI_BUILT ON)
  else()
    message(STATUS "hjzones: MPI not found, building without the distributed solver "
                   "(scripts/install-deps.sh installs Open MPI)")
  endif()
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(HJZONES_WERROR)
  add_compile_options(-Werror)
endif()
# clang 14 does not vectorise the `omp simd` float max reductions without -ffast-math and warns
# (-Wpass-failed): a remark about its optimiser, not about the code (GCC vectorises them).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-Wno-pass-failed)
endif()
# GCC 12 reports false -Wrestrict positives inside libstdc++ string code at -O3 (GCC PR 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
# Nothing reads errno: without it std::sqrt is one instruction and loops using it vectorise.
add_compile_options(-fno-math-errno)
if(HJZONES_ARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=${HJZONES_ARCH}" HJZONES_ARCH_SUPPORTED_${HJZONES_ARCH})
  if(NOT HJZONES_ARCH_SUPPORTED_${HJZONES_ARCH})
    message(FATAL_ERROR "HJZONES_ARCH=${HJZONES_ARCH}: the compiler rejects -march=${HJZONES_ARCH}")
  endif()
  add_compile_options(-march=${HJZONES_ARCH})
endif()
message(STATUS "hjzones: -march=${HJZONES_ARCH}, warnings as errors: ${HJZONES_WERROR}, "
               "MPI: ${HJZONES_MPI_BUILT}")
if(HJZONES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HJZONES_FUZZ)
  # Everything (library, fuzz targets) gets coverage instrumentation for libFuzzer plus ASan and
  # UBSan, every UBSan finding aborting; fuzz/CMakeLists.txt links the targets with
  # -fsanitize=fuzzer, other executables get the sanitizer runtimes only. Line tables are all a
  # crash report needs (file and line of each frame).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module links the static libraries into a shared object: they need -fPIC.
set(HJZONES_PYTHON_BUILT OFF)
if(HJZONES_BUILD_PYTHON AND NOT HJZONES_SANITIZE AND NOT HJZONES_FUZZ)
  set(HJZONES_PYTHON_BUILT ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
add_subdirectory(src)
# A fuzz build needs only the library; the command line is built when the tests (which run it)
# are.
if(NOT HJZONES_FUZZ OR HJZONES_BUILD_TESTS)
  add_subdirectory(apps)
endif()
if(HJZONES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HJZONES_BUILD_BENCHMARKS AND NOT HJZONES_SANITIZE AND NOT HJZONES_FUZZ)
  add_subdirectory(bench)
endif()
if(HJZONES_FUZZ)
  add_subdirectory(fuzz)
endif()
if(HJZONES_PYTHON_BUILT)
  add_subdirectory(python)
endif()
