adit_add_test(test_agent
  SOURCES
    adit_cli_e2e_test.cpp
    aerial_test.cpp
    cli_test.cpp
    mission_harness.cpp
    mission_report_browser_test.cpp
    observed_map_test.cpp
    phases_test.cpp
    process_test.cpp
    real_worlds_test.cpp
    robustness_test.cpp
    scenario_test.cpp
    server_process_test.cpp
    tracking_controller_test.cpp
  LIBS adit::agent adit::dispatch_tool adit::sim adit::mapping adit::wire adit::octomap
       adit::cli_client adit::httplib nlohmann_json::nlohmann_json OpenSSL::Crypto PNG::PNG)
target_compile_definitions(test_agent PRIVATE ADIT_AGENT_EXE="$<TARGET_FILE:adit-agent>"
                                              ADIT_DISPATCH_EXE="$<TARGET_FILE:adit-dispatch>"
                                              ADIT_SERVER_EXE="$<TARGET_FILE:adit-server>"
                                              ADIT_CHROMIUM="${ADIT_CHROMIUM}")
# phases_test.cpp checks the executor's private phase units (agent/src).
target_include_directories(test_agent PRIVATE ${PROJECT_SOURCE_DIR}/agent/src)
add_dependencies(test_agent adit-agent adit-dispatch adit-server)

adit_add_bench(bench_agent
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_agent.cpp mission_harness.cpp
  LIBS adit::agent adit::dispatch_tool adit::sim adit::mapping adit::wire adit::octomap)
