# adit::server: the site coordinator behind adit-server (issue 12). It never depends on the
# simulator (adit::sim): the scenario-driven test tool adit-dispatch lives in tools/.
add_library(adit_server
  src/api_events.cpp
  src/api_history.cpp
  src/api_json.cpp
  src/api_routes.cpp
  src/api_routes_fleet.cpp
  src/api_routes_maps.cpp
  src/coordinator.cpp
  src/energy.cpp
  src/event_hub.cpp
  src/event_log.cpp
  src/fleet.cpp
  src/http_api.cpp
  src/json_reader.cpp
  src/json_writer.cpp
  src/markup.cpp
  src/logging.cpp
  src/mission_planner.cpp
  src/mission_report.cpp
  src/schedule.cpp
  src/server_app.cpp
  src/server_cli.cpp
  src/server_config.cpp
  src/site.cpp
  src/travel_cost.cpp
  src/view_planning.cpp
  src/webhooks.cpp
)
add_library(adit::server ALIAS adit_server)
# GET /api/v1/health answers the version.
set_property(SOURCE src/api_routes.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             ADIT_VERSION="${PROJECT_VERSION}")
target_include_directories(adit_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_server PUBLIC adit::core adit::wire adit::mapping adit::storage
                                         spdlog::spdlog nlohmann_json::nlohmann_json
                                  PRIVATE tomlplusplus::tomlplusplus adit::cli adit::httplib
                                          adit::options OpenSSL::Crypto)

# adit-server: a thin main over run_server_cli.
add_executable(adit-server main.cpp)
target_link_libraries(adit-server PRIVATE adit::server adit::options)

add_subdirectory(tools)

# adit: the operator CLI (HTTP only; never links adit::server).
add_subdirectory(cli)
