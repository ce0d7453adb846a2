adit_add_test(test_mapping
  SOURCES map_io_test.cpp planning_test.cpp jinchuan_test.cpp coarsen_test.cpp
          registration_test.cpp ground_test.cpp
  LIBS adit::mapping adit::ompl adit::octomap)

adit_add_bench(bench_mapping SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_mapping.cpp
  LIBS adit::mapping adit::ompl)
target_include_directories(bench_mapping PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The ground models against the raw-point truth on the Jinchuan scan at 0.2, 0.3 and 0.5 m
# (longer than a test: a driver; ADIT_DATA_DIR or ../shared/data).
adit_add_bench(ground_report SOURCES ground_report.cpp LIBS adit::mapping adit::ompl)
