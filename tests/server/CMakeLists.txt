adit_add_test(test_server
  SOURCES coordinator_test.cpp dispatch_cli_test.cpp event_hub_test.cpp event_log_test.cpp
          mission_planner_test.cpp run_report_test.cpp schedule_test.cpp server_cli_test.cpp
          server_config_test.cpp site_test.cpp webhooks_test.cpp
  LIBS adit::server adit::dispatch_tool adit::sim SQLite::SQLite3 adit::httplib
  SHARED_SUITES MissionPlanner TaskAnchorCache GraphTravelCost)
target_compile_definitions(test_server PRIVATE ADIT_SERVER_EXE="$<TARGET_FILE:adit-server>")
add_dependencies(test_server adit-server)
target_include_directories(test_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../mapping)

adit_add_bench(bench_server SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_server.cpp
  LIBS adit::server)
target_include_directories(bench_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/../mapping ${CMAKE_CURRENT_SOURCE_DIR}/../storage)

# The HTTP edge (issue 13): framework, routes and the OpenAPI document, over loopback HTTP.
adit_add_test(test_api
  SOURCES api_events_test.cpp api_history_test.cpp api_openapi_test.cpp api_routes_test.cpp
          http_api_test.cpp json_writer_test.cpp mission_report_test.cpp
  LIBS adit::server adit::httplib SQLite::SQLite3 yaml-cpp)
target_include_directories(test_api PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../mapping
  ${CMAKE_CURRENT_SOURCE_DIR}/../storage)
target_compile_definitions(test_api PRIVATE
  ADIT_OPENAPI_FILE="${PROJECT_SOURCE_DIR}/server/openapi.yaml")

# History queries over the REST API from 1 and 20 clients on the 2 M-row history.
adit_add_bench(bench_api SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_api.cpp
  LIBS adit::server adit::httplib)
target_include_directories(bench_api PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../storage)

# The adit CLI: in process against a fake server (httplib::Server on loopback); it links the
# CLI library only, never adit::server.
adit_add_test(test_adit_cli SOURCES adit_cli_test.cpp LIBS adit::cli_client adit::httplib)
