adit_add_test(test_wire_config
  SOURCES participant_config_test.cpp
  LIBS adit::wire adit::idl fastrtps)
target_compile_definitions(test_wire_config PRIVATE ADIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

adit_add_test(test_wire_dds OWN_MAIN
  SOURCES dds_round_trip_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_bus
  SOURCES bus_contract_test.cpp presence_map_unit_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_multiprocess OWN_MAIN
  SOURCES multi_process_test.cpp
  LIBS adit::wire fastrtps)
