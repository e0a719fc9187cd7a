cmake_minimum_required(VERSION 3.22)
project(imp VERSION 0.1.0 LANGUAGES CXX)

# Learning robot joint impedance: one build for the libraries, services, CLI, tests and benchmarks.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IMP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(IMP_BUILD_BENCHMARKS "Build the benchmarks in tests/bench" ON)

# Warnings apply to the project's own targets only (added through imp_set_warnings).
function(imp_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(IMP_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
# Double-precision Bullet: the -float64 libraries and BT_USE_DOUBLE_PRECISION must go together
# (btScalar is part of the mangled names, see PHYSICS-PITFALLS.md).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services/generator)
add_subdirectory(services/physics)
add_subdirectory(policy)
add_subdirectory(services/learner)
add_subdirectory(services/logger)
add_subdirectory(services/arm_bridge)
add_subdirectory(services/cli)
add_subdirectory(services/viewer)
add_subdirectory(tools/netns)
if(EXISTS ${PROJECT_SOURCE_DIR}/cmake/install.cmake)
  include(cmake/install.cmake)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
