# Fails when a listed file is not formatted as .clang-format says.
#
#   cmake -DCLANG_FORMAT=clang-format -DSOURCE_DIR=repo -DLIST=cmake/clang_formatted_files.txt
#         -P CheckFormat.cmake
#
# Only the listed files are checked: the tree was not formatted as a whole, and reformatting
# everything at once would collide with everybody's edits; a file joins the list once it is
# formatted. Before the files, a deliberately misformatted snippet must be reported, so that a
# clang-format that checks nothing (wrong version, ignored .clang-format) fails here, not passes.
cmake_minimum_required(VERSION 3.25)
foreach(_var CLANG_FORMAT SOURCE_DIR LIST)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "" OR "${${_var}}" MATCHES "NOTFOUND$")
    message(FATAL_ERROR "CheckFormat: -D${_var}=... is required (clang-format: Debian package "
                        "clang-format, which scripts/jamscale installs)")
  endif()
endforeach()

execute_process(COMMAND "${CLANG_FORMAT}" --version OUTPUT_VARIABLE _version
                OUTPUT_STRIP_TRAILING_WHITESPACE)

# The snippet: a 120-column line and a badly indented body under the 100-column style.
set(_canary "${CMAKE_CURRENT_BINARY_DIR}/check_format_canary.cpp")
file(WRITE "${_canary}" "int f(int a,int b){\n        return a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b+a+b;}\n")
execute_process(COMMAND "${CLANG_FORMAT}" --style=file:${SOURCE_DIR}/.clang-format --dry-run
                        --Werror "${_canary}"
                RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
file(REMOVE "${_canary}")
if(_rc EQUAL 0)
  message(FATAL_ERROR "CheckFormat: ${_version} reports nothing on a misformatted snippet: "
                      "it cannot check the files")
endif()

file(STRINGS "${LIST}" _files REGEX "^[^#]")
set(_missing)
foreach(_f IN LISTS _files)
  if(NOT EXISTS "${SOURCE_DIR}/${_f}")
    list(APPEND _missing "${_f}")
  endif()
endforeach()
# One clang-format run over all files: it names each violation "FILE:LINE:COL: error: ...".
set(_bad)
if(NOT _missing)
  execute_process(COMMAND "${CLANG_FORMAT}" --dry-run --Werror ${_files}
                  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE _rc
                  OUTPUT_QUIET ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    string(REGEX MATCHALL "[^\n:]+:[0-9]+:[0-9]+: error" _hits "${_err}")
    foreach(_h IN LISTS _hits)
      string(REGEX REPLACE ":[0-9]+:[0-9]+: error$" "" _h "${_h}")
      list(APPEND _bad "${_h}")
    endforeach()
    list(REMOVE_DUPLICATES _bad)
    if(NOT _bad)
      set(_bad "(clang-format failed: ${_err})")
    endif()
  endif()
endif()

list(LENGTH _files _n)
if(_missing)
  string(REPLACE ";" "\n  " _missing "${_missing}")
  message(FATAL_ERROR "CheckFormat: listed in ${LIST} but missing (moved? list the new path):\n"
                      "  ${_missing}")
endif()
if(_bad)
  string(REPLACE ";" "\n  " _bad "${_bad}")
  message(FATAL_ERROR "CheckFormat: not formatted (${_version}; run clang-format -i FILE):\n"
                      "  ${_bad}")
endif()
message(STATUS "CheckFormat: ${_n} listed files formatted (${_version})")
