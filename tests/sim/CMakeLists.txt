adit_add_test(test_sim
  SOURCES
    inspection_truth_test.cpp
    ray_caster_test.cpp
    sensors_test.cpp
    scenario_test.cpp
    simulated_robot_test.cpp
  LIBS adit::sim adit::octomap nlohmann_json::nlohmann_json)

adit_add_bench(bench_sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_sim.cpp
               LIBS adit::sim adit::octomap)
