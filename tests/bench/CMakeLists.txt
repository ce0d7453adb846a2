# Google Benchmark executables: built with the tests, never run by ctest.
function(adit_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} adit_test_support adit::options
                                        benchmark::benchmark)
endfunction()

adit_add_bench(bench_core SOURCES bench_core.cpp LIBS adit::core)
