# One test executable per module; gtest_discover_tests makes each test a ctest entry.

# Real data from ../shared/data (never copied into the repository).
set(_default_data "")
if(EXISTS "${CMAKE_SOURCE_DIR}/../shared/data")
  get_filename_component(_default_data "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
set(ADIT_DATA_DIR "${_default_data}" CACHE PATH "Folder of the real test data (shared/data)")

add_library(adit_test_support STATIC support/test_support.cpp)
target_include_directories(adit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(adit_test_support PUBLIC GTest::gtest adit::options)
if(ADIT_DATA_DIR)
  target_compile_definitions(adit_test_support PRIVATE ADIT_DATA_DIR="${ADIT_DATA_DIR}")
endif()

# adit_add_test(NAME SOURCES... LIBS ... [OWN_MAIN] [SHARED_SUITES SUITE...])
# SHARED_SUITES: suites whose tests share one costly fixture built once per process (a static
# graph, say); they run as one ctest entry per executable (`NAME.shared_suites`) instead of one
# process per test, which would build the fixture again for each.
function(adit_add_test name)
  cmake_parse_arguments(T "OWN_MAIN" "" "SOURCES;LIBS;SHARED_SUITES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE adit_test_support ${T_LIBS} adit::options GTest::gmock)
  if(NOT T_OWN_MAIN)
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
  endif()
  if(T_SHARED_SUITES)
    list(TRANSFORM T_SHARED_SUITES APPEND ".*" OUTPUT_VARIABLE _patterns)
    list(JOIN _patterns ":" _filter)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${_filter}"
                         PROPERTIES TIMEOUT 300)
    add_test(NAME ${name}.shared_suites COMMAND ${name} --gtest_filter=${_filter})
    set_tests_properties(${name}.shared_suites PROPERTIES TIMEOUT 600)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

# adit_add_bench(NAME SOURCES... LIBS ...): Google Benchmark executables in tests/bench/,
# built with the tests and never run by ctest.
function(adit_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
  target_link_libraries(${name} PRIVATE ${B_LIBS} adit_test_support adit::options
                                        benchmark::benchmark)
endfunction()

# Each module's tests (and its benchmarks in tests/bench/) are declared in its own folder.
foreach(_module core mapping storage wire sim agent server deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_module}/CMakeLists.txt)
    add_subdirectory(${_module})
  endif()
endforeach()

# Source formatting is part of the suite.
find_program(ADIT_CLANG_FORMAT clang-format)
if(ADIT_CLANG_FORMAT)
  add_test(NAME format_check
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${ADIT_CLANG_FORMAT}
                   -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/FormatCheck.cmake)
endif()

