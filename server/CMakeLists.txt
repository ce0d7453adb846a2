# adit::server: for now the dispatcher that stands in for adit-server (issue 7) - publishes
# maps and assignments, records progress and results - and its report helpers.
add_library(adit_server
  src/dispatch_cli.cpp
  src/dispatcher.cpp
  src/energy.cpp
  src/mission_planner.cpp
  src/run_report.cpp
  src/schedule.cpp
  src/travel_cost.cpp
)
add_library(adit::server ALIAS adit_server)
target_include_directories(adit_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_server PUBLIC adit::core adit::wire adit::mapping
                                  PRIVATE adit::sim adit::cli nlohmann_json::nlohmann_json adit::options)

# adit-dispatch: a thin main over run_dispatch_cli.
add_executable(adit-dispatch main.cpp)
target_link_libraries(adit-dispatch PRIVATE adit::server adit::options)
