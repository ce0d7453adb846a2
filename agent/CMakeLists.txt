# agent/sim/: the built-in simulator robot backend (adit::sim).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
# adit::agent (mission executor, tracker) and adit-agent: added by issue 7.
