# adit::cli: command-line helpers of the executables (CLI11 validators, help, exit codes).
add_library(adit_cli INTERFACE)
add_library(adit::cli ALIAS adit_cli)
target_include_directories(adit_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(adit_cli INTERFACE CLI11::CLI11 adit::options)
