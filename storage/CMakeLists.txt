# adit::storage: the server's SQLite database (schema, migrations, repositories, history).
add_library(adit_storage
  src/keyset.cpp
  src/records.cpp
  src/rows.cpp
  src/schema.cpp
  src/sqlite.cpp
  src/sqlite_store.cpp
  src/store_history.cpp
  src/store_missions.cpp
  src/store_schedules.cpp
)
add_library(adit::storage ALIAS adit_storage)
target_include_directories(adit_storage PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_storage PUBLIC adit::core adit::options PRIVATE SQLite::SQLite3)
