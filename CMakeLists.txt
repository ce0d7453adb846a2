cmake_minimum_required(VERSION 3.25)
project(adit VERSION 0.1.0 LANGUAGES CXX)

option(ADIT_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(ADIT_BUILD_TESTS "Build the test executables and benchmarks" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(ADIT_CCACHE ccache)
if(ADIT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${ADIT_CCACHE}")
endif()

include(cmake/AditDependencies.cmake)

# Flags travel by linking this target (STYLE.md): no directory-scope flags.
add_library(adit_options INTERFACE)
add_library(adit::options ALIAS adit_options)
target_compile_features(adit_options INTERFACE cxx_std_20)
target_compile_options(adit_options INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${ADIT_WERROR}>:-Werror>)

# Dependencies point one way: server/agent -> wire/storage/mapping -> core.
add_subdirectory(shared)
add_subdirectory(idl)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(agent)

if(ADIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
