adit_add_test(test_wire_config
  SOURCES participant_config_test.cpp
  LIBS adit::wire adit::idl fastrtps)
target_compile_definitions(test_wire_config PRIVATE ADIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

adit_add_test(test_wire_dds OWN_MAIN
  SOURCES dds_round_trip_test.cpp
  LIBS adit::wire adit::idl fastrtps)

adit_add_test(test_wire_bus
  SOURCES bus_contract_test.cpp convert_test.cpp presence_map_unit_test.cpp
  LIBS adit::wire adit::idl fastrtps)
# The conversion test calls internal::to_idl / from_idl directly (idl/wire/src/convert.hpp).
target_include_directories(test_wire_bus PRIVATE ${PROJECT_SOURCE_DIR}/idl/wire/src)

adit_add_test(test_wire_multiprocess OWN_MAIN
  SOURCES multi_process_test.cpp
  LIBS adit::wire fastrtps)

adit_add_bench(bench_wire
  SOURCES ../bench/bench_wire.cpp
  LIBS adit::wire)

# A raw Fast DDS participant sends bad samples to a DdsBus, the Dispatcher, and the real
# adit-dispatch and adit-agent processes.
adit_add_test(test_wire_bad_peer
  SOURCES bad_peer_test.cpp
  LIBS adit::dispatch_tool adit::sim adit::wire adit::idl fastrtps)
target_compile_definitions(test_wire_bad_peer PRIVATE ADIT_AGENT_EXE="$<TARGET_FILE:adit-agent>"
                                                      ADIT_DISPATCH_EXE="$<TARGET_FILE:adit-dispatch>")
add_dependencies(test_wire_bad_peer adit-agent adit-dispatch)
