adit_add_test(test_mapping
  SOURCES map_io_test.cpp planning_test.cpp jinchuan_test.cpp coarsen_test.cpp
          registration_test.cpp ground_test.cpp
  LIBS adit::mapping adit::ompl adit::octomap)

adit_add_bench(bench_mapping SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_mapping.cpp
  LIBS adit::mapping adit::ompl)
target_include_directories(bench_mapping PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
