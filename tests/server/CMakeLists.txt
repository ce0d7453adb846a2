adit_add_test(test_server
  SOURCES coordinator_test.cpp dispatch_cli_test.cpp event_hub_test.cpp event_log_test.cpp
          mission_planner_test.cpp run_report_test.cpp schedule_test.cpp server_cli_test.cpp
          server_config_test.cpp site_test.cpp webhooks_test.cpp
  LIBS adit::server adit::dispatch_tool adit::sim SQLite::SQLite3 PkgConfig::httplib)
target_compile_definitions(test_server PRIVATE ADIT_SERVER_EXE="$<TARGET_FILE:adit-server>")
add_dependencies(test_server adit-server)
target_include_directories(test_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../mapping)

adit_add_bench(bench_server SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_server.cpp
  LIBS adit::server)
target_include_directories(bench_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/../mapping ${CMAKE_CURRENT_SOURCE_DIR}/../storage)
