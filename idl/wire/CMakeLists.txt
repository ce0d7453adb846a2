# adit::wire: the DDS layer (participants, QoS, typed publish/subscribe, conversions).
add_library(adit_wire
  src/bus_stats.cpp
  src/convert.cpp
  src/dds_bus.cpp
  src/in_memory_bus.cpp
  src/log.cpp
  src/map_transfer.cpp
  src/participant_options.cpp
  src/participant_profile.cpp
  src/presence_monitor.cpp
  src/shutdown_signal.cpp
  src/topic_qos.cpp
  src/wire_limits.cpp
)
add_library(adit::wire ALIAS adit_wire)
target_include_directories(adit_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_wire PUBLIC adit::core adit::options PRIVATE adit::idl fastrtps tinyxml2::tinyxml2)
