adit_add_test(test_storage OWN_MAIN
  SOURCES main.cpp store_contract_test.cpp keyset_test.cpp migration_test.cpp corruption_test.cpp crash_test.cpp
  LIBS adit::storage SQLite::SQLite3)
# The durability test opens internal::Connection directly (storage/src/sqlite.hpp).
target_include_directories(test_storage PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
target_compile_definitions(test_storage PRIVATE
  ADIT_STORAGE_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")

adit_add_bench(bench_storage SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_storage.cpp
  LIBS adit::storage)
target_include_directories(bench_storage PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
