adit_add_test(test_server
  SOURCES dispatch_cli_test.cpp mission_planner_test.cpp run_report_test.cpp schedule_test.cpp
  LIBS adit::server adit::sim)

adit_add_bench(bench_server SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_server.cpp
  LIBS adit::server)
target_include_directories(bench_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
