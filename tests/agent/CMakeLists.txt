adit_add_test(test_agent
  SOURCES
    mission_harness.cpp
    robustness_test.cpp
    scenario_test.cpp
    tracking_controller_test.cpp
  LIBS adit::agent adit::server adit::sim adit::mapping adit::wire adit::octomap)
