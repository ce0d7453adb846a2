adit_add_test(test_core
  SOURCES types_test.cpp
          tour_test.cpp
          allocation_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/../support/tsplib.cpp
  LIBS adit::core)

adit_add_bench(bench_core SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_core.cpp LIBS adit::core)
adit_add_bench(bench_tour_allocation
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_tour_allocation.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/../support/tsplib.cpp
  LIBS adit::core)
