# adit::robot_backend: the robot interface the agent drives (agent/include/adit/agent/).
add_library(adit_robot_backend
  src/robot_backend.cpp
)
add_library(adit::robot_backend ALIAS adit_robot_backend)
target_include_directories(adit_robot_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(adit_robot_backend PUBLIC adit::core adit::options)

# adit::sim: the built-in simulator (true world ray-cast with Embree, sensors, kinematics,
# SimulatedRobot) and the scenario worlds (generator, files, historical OctoMap).
add_library(adit_sim
  src/drift_grid.cpp
  src/historical_map.cpp
  src/inspection_truth.cpp
  src/kinematics.cpp
  src/mesh.cpp
  src/ray_caster.cpp
  src/real_worlds.cpp
  src/scenario_cli.cpp
  src/scenario_generator.cpp
  src/scenario_io.cpp
  src/sensors.cpp
  src/simulated_robot.cpp
  src/world.cpp
)
add_library(adit::sim ALIAS adit_sim)
target_include_directories(adit_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_sim PUBLIC adit::robot_backend adit::core adit::mapping adit::octomap adit::options
                               PRIVATE embree nanoflann::nanoflann nlohmann_json::nlohmann_json adit::cli)

# adit-scenario: a thin main over run_scenario_cli.
add_executable(adit-scenario app/main.cpp)
target_link_libraries(adit-scenario PRIVATE adit::sim adit::options)
