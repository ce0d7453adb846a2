# adit::core: the inspection method as a pure library (Eigen only).
add_library(adit_core
  src/adaptive_planner.cpp
  src/alignment.cpp
  src/allocation.cpp
  src/allocation_exact.cpp
  src/camera.cpp
  src/checksum.cpp
  src/frechet.cpp
  src/geometry.cpp
  src/inspection_quality.cpp
  src/local_planner.cpp
  src/mission.cpp
  src/nearest_point.cpp
  src/platform.cpp
  src/polygon.cpp
  src/tour.cpp
  src/utility.cpp
  src/view_plan.cpp
)
add_library(adit::core ALIAS adit_core)
target_include_directories(adit_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_core PUBLIC Eigen3::Eigen PUBLIC adit::options PRIVATE nanoflann::nanoflann)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mapping/CMakeLists.txt)
  add_subdirectory(mapping)
endif()
add_subdirectory(cli)
