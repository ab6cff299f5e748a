# auger: DEM–FEM design optimizer for soil augers.
cmake_minimum_required(VERSION 3.22)
project(auger VERSION 0.1.0 LANGUAGES C CXX)   # C is needed by FindHDF5

# ---------------------------------------------------------------- options
option(AUGER_WITH_FEM "Build the deal.II blade-structure module (fem/)" ON)
option(AUGER_WITH_OPTIMIZE "Build the Ipopt design optimizer (optimize/)" ON)
option(AUGER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AUGER_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(AUGER_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# ---------------------------------------------------------------- warnings and sanitizers
add_library(auger_warnings INTERFACE)
target_compile_options(auger_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(AUGER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- dependencies (Debian 12 packages)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Boost 1.74 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI REQUIRED COMPONENTS C CXX)

# ---------------------------------------------------------------- version stamped into every result
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE AUGER_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT AUGER_GIT_DESCRIBE)
  set(AUGER_GIT_DESCRIBE "unknown")
endif()

# ---------------------------------------------------------------- modules (one library each)
# A module folder joins the build when it has a CMakeLists.txt.
foreach(module core meshes io dem calibrate coupling fem optimize gap)
  if(module STREQUAL "fem" AND NOT AUGER_WITH_FEM)
    continue()
  endif()
  if(module STREQUAL "optimize" AND NOT AUGER_WITH_OPTIMIZE)
    continue()
  endif()
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(apps)
add_subdirectory(validation)  # the cross-check driver (validation/README.md)

# ---------------------------------------------------------------- tests and benchmarks
if(AUGER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AUGER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
