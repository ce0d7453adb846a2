# adit::robot_backend: the robot interface the agent drives (agent/include/adit/agent/).
add_library(adit_robot_backend
  src/robot_backend.cpp
)
add_library(adit::robot_backend ALIAS adit_robot_backend)
target_include_directories(adit_robot_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(adit_robot_backend PUBLIC adit::core adit::options)
