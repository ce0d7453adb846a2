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

# adit_add_test(NAME SOURCES... LIBS ... [OWN_MAIN])
function(adit_add_test name)
  cmake_parse_arguments(T "OWN_MAIN" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE adit_test_support ${T_LIBS} adit::options GTest::gmock)
  if(NOT T_OWN_MAIN)
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

adit_add_test(test_core
  SOURCES core/types_test.cpp
  LIBS adit::core)

adit_add_test(test_wire_config
  SOURCES wire/participant_config_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_dds OWN_MAIN
  SOURCES wire/dds_round_trip_test.cpp
  LIBS adit::wire adit::idl fastrtps)

# Source formatting is part of the suite.
find_program(ADIT_CLANG_FORMAT clang-format)
if(ADIT_CLANG_FORMAT)
  add_test(NAME format_check
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${ADIT_CLANG_FORMAT}
                   -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/FormatCheck.cmake)
endif()

add_subdirectory(bench)
