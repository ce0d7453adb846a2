# adit: the operator command over adit-server's REST API (issue 13). It speaks only HTTP:
# no storage, wire or SQLite here. Everything is in adit::cli_client (tests call run_cli in
# process); main.cpp is a thin main over it.
add_library(adit_cli_client
  src/api_client.cpp
  src/args.cpp
  src/backup_site_commands.cpp
  src/fleet_commands.cpp
  src/history_commands.cpp
  src/json_view.cpp
  src/map_commands.cpp
  src/mission_watch.cpp
  src/progress.cpp
  src/report_command.cpp
  src/run_cli.cpp
  src/sse.cpp
  src/status_command.cpp
  src/table.cpp
  src/task_commands.cpp
)
add_library(adit::cli_client ALIAS adit_cli_client)
target_include_directories(adit_cli_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_cli_client PUBLIC nlohmann_json::nlohmann_json
                                      PRIVATE adit::cli adit::httplib Threads::Threads adit::options)

add_executable(adit main.cpp)
target_link_libraries(adit PRIVATE adit::cli_client adit::options)
