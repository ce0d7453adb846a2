adit_add_test(test_core
  SOURCES
    adaptive_planner_test.cpp
    alignment_test.cpp
    allocation_test.cpp
    frechet_test.cpp
    inspection_quality_test.cpp
    local_planner_test.cpp
    nearest_point_test.cpp
    tour_test.cpp
    types_test.cpp
    utility_test.cpp
    view_plan_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../support/tsplib.cpp
  LIBS adit::core nlohmann_json::nlohmann_json Threads::Threads)

adit_add_bench(bench_core SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_core.cpp LIBS adit::core)
adit_add_bench(bench_tour_allocation
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_tour_allocation.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/../support/tsplib.cpp
  LIBS adit::core)
