# ctest script: fails when any C++ source under the project differs from .clang-format.
# Usage: cmake -DCLANG_FORMAT=... -DSOURCE_DIR=... -P FormatCheck.cmake
execute_process(COMMAND git -C ${SOURCE_DIR} ls-files --cached --others --exclude-standard
                        -- "*.cpp" "*.hpp"
                OUTPUT_VARIABLE _files RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  file(GLOB_RECURSE _files RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/*.cpp ${SOURCE_DIR}/*.hpp)
  list(FILTER _files EXCLUDE REGEX "^build")
else()
  string(REPLACE "\n" ";" _files "${_files}")
endif()
list(FILTER _files EXCLUDE REGEX "^$")
set(_abs)
foreach(_f IN LISTS _files)
  if(EXISTS ${SOURCE_DIR}/${_f})
    list(APPEND _abs ${SOURCE_DIR}/${_f})
  endif()
endforeach()
execute_process(COMMAND ${CLANG_FORMAT} --dry-run -Werror ${_abs} RESULT_VARIABLE _fmt)
if(NOT _fmt EQUAL 0)
  message(FATAL_ERROR "clang-format: sources above are not formatted; run "
                      "'clang-format -i' on them (style in .clang-format)")
endif()
list(LENGTH _abs _n)
message(STATUS "clang-format: ${_n} files formatted")
