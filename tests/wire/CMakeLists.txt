adit_add_test(test_wire_config
  SOURCES participant_config_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_dds OWN_MAIN
  SOURCES dds_round_trip_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_bus
  SOURCES bus_contract_test.cpp
  LIBS adit::wire adit::idl fastrtps)
