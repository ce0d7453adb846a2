# adit::wire: the DDS layer (participants, QoS, typed publish/subscribe, conversions).
add_library(adit_wire
  src/participant_profile.cpp
)
add_library(adit::wire ALIAS adit_wire)
target_include_directories(adit_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_wire PUBLIC adit::core adit::options PRIVATE adit::idl fastrtps)
