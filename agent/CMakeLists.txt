# agent/sim/: the built-in simulator robot backend (adit::sim).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
# adit::agent (mission executor, tracker) and adit-agent: added by issue 7.
add_library(adit_agent
  src/agent.cpp
  src/agent_cli.cpp
  src/agent_config.cpp
  src/current_map.cpp
  src/detour_phase.cpp
  src/inspection_phase.cpp
  src/mission_executor.cpp
  src/return_phase.cpp
  src/route.cpp
  src/route_phase.cpp
  src/sensing.cpp
  src/task_context.cpp
  src/tracking_controller.cpp
)
add_library(adit::agent ALIAS adit_agent)
target_include_directories(adit_agent PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(adit_agent PUBLIC adit::core adit::robot_backend adit::wire
                                 PRIVATE adit::mapping adit::sim adit::cli adit::options)

# adit-agent: a thin main over run_agent_cli.
add_executable(adit-agent main.cpp)
target_link_libraries(adit-agent PRIVATE adit::agent adit::options)
