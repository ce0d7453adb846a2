# adit::mapping: maps (OctoMap), import, collision checks, pathway graph, OMPL planning.
add_library(adit_mapping
  src/collision_checker.cpp
  src/distance_map.cpp
  src/free_space.cpp
  src/map_change.cpp
  src/map_import.cpp
  src/occupancy_map.cpp
  src/path_planner.cpp
  src/pathway_graph.cpp
  src/point_cloud.cpp
  src/point_cloud_io.cpp
  src/pose_repair.cpp
  src/registration.cpp
  src/voxel_grid.cpp
)
add_library(adit::mapping ALIAS adit_mapping)
target_include_directories(adit_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(adit_mapping
  PUBLIC adit::core adit::octomap
  PRIVATE dynamicedt3d adit::ompl adit::pcl liblzf::liblzf adit::options)
# GCC 12 -Warray-bounds false positive in Eigen's SSE float code inlined from PCL's GICP.
set_source_files_properties(src/registration.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
