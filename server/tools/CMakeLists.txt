# adit-dispatch, a test tool (no longer the server): hands one scenario task to one robot over
# Fast DDS and reports the run. It reads scenarios (adit::sim), which adit::server must not.
add_library(adit_dispatch_tool
  src/comparison_figure.cpp
  src/dispatch_cli.cpp
  src/dispatcher.cpp
  src/run_report.cpp
)
add_library(adit::dispatch_tool ALIAS adit_dispatch_tool)
target_include_directories(adit_dispatch_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_dispatch_tool PUBLIC adit::server adit::core adit::wire adit::mapping
                                         PRIVATE adit::sim adit::cli nlohmann_json::nlohmann_json
                                                 adit::options)

# adit-dispatch: a thin main over run_dispatch_cli; built where it always was (build/server/).
add_executable(adit-dispatch main.cpp)
set_target_properties(adit-dispatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/server)
target_link_libraries(adit-dispatch PRIVATE adit::dispatch_tool adit::options)
