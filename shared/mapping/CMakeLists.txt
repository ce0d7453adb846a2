# adit::mapping: maps (OctoMap), import, collision checks, pathway graph, OMPL planning.
add_library(adit_mapping
  src/collision_checker.cpp
  src/distance_map.cpp
  src/free_space.cpp
  src/occupancy_map.cpp
  src/point_cloud_io.cpp
  src/voxel_grid.cpp
)
add_library(adit::mapping ALIAS adit_mapping)
target_include_directories(adit_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(adit_mapping
  PUBLIC adit::core adit::octomap
  PRIVATE dynamicedt3d adit::ompl liblzf::liblzf adit::options)
