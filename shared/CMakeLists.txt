# adit::core: the inspection method as a pure library (Eigen only).
add_library(adit_core
  src/camera.cpp
  src/checksum.cpp
  src/geometry.cpp
  src/mission.cpp
  src/platform.cpp
  src/polygon.cpp
  src/tour.cpp
  src/allocation.cpp
)
add_library(adit::core ALIAS adit_core)
target_include_directories(adit_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_core PUBLIC Eigen3::Eigen PUBLIC adit::options)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mapping/CMakeLists.txt)
  add_subdirectory(mapping)
endif()
