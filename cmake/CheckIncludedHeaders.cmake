# Fails when an object file of the build included a header whose path matches FORBIDDEN.
#
#   cmake -DNINJA=ninja -DBUILD_DIR=dir -DOBJECTS="a.o;b.o" -DFORBIDDEN=regex
#         [-DEXPECT_FORBIDDEN=ON] -P CheckIncludedHeaders.cmake
#
# The headers are the ones the compiler reported while building each object (Ninja's deps log,
# `ninja -t deps`), so the check sees what was compiled, also header-only libraries (Eigen) that
# `ldd` cannot see and include paths that come from anywhere. An object without recorded deps
# (not built yet, or not by Ninja) is an error, never a pass. EXPECT_FORBIDDEN=ON inverts the
# verdict: the self-test that shows the check finds a forbidden header where there is one.
cmake_minimum_required(VERSION 3.25)  # policies of a script run by cmake -P (IN_LIST)
foreach(_var NINJA BUILD_DIR OBJECTS FORBIDDEN)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "CheckIncludedHeaders: -D${_var}=... is required")
  endif()
endforeach()

set(_targets)
foreach(_obj IN LISTS OBJECTS)
  file(RELATIVE_PATH _rel "${BUILD_DIR}" "${_obj}")
  list(APPEND _targets "${_rel}")
endforeach()
execute_process(COMMAND "${NINJA}" -C "${BUILD_DIR}" -t deps ${_targets}
                OUTPUT_VARIABLE _out ERROR_VARIABLE _err RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "CheckIncludedHeaders: ninja -t deps failed (${_rc}): ${_err}")
endif()

# Output: "OBJECT: #deps N, deps mtime T (VALID|STALE)" then one indented line per input.
string(REPLACE "\n" ";" _lines "${_out}")
set(_object "")
set(_seen)
set(_hits)
foreach(_line IN LISTS _lines)
  if(_line MATCHES "^([^ ].*): #deps ([0-9]+)")
    set(_object "${CMAKE_MATCH_1}")
    if(CMAKE_MATCH_2 GREATER 0)
      list(APPEND _seen "${_object}")
    endif()
  elseif(_line MATCHES "^ +(.+)$")
    set(_header "${CMAKE_MATCH_1}")
    if(_header MATCHES "${FORBIDDEN}")
      list(APPEND _hits "${_object} includes ${_header}")
    endif()
  endif()
endforeach()

set(_missing)
foreach(_t IN LISTS _targets)
  if(NOT _t IN_LIST _seen)
    list(APPEND _missing "${_t}")
  endif()
endforeach()
if(_missing)
  string(REPLACE ";" "\n  " _missing "${_missing}")
  message(FATAL_ERROR "CheckIncludedHeaders: no recorded headers for (build them with Ninja "
                      "first):\n  ${_missing}")
endif()

list(LENGTH _targets _n)
list(LENGTH _hits _nhits)
if(EXPECT_FORBIDDEN)
  if(_nhits EQUAL 0)
    message(FATAL_ERROR "CheckIncludedHeaders: expected a header matching '${FORBIDDEN}' in "
                        "${_n} objects, found none: the check cannot see what it looks for")
  endif()
  list(GET _hits 0 _first)
  message(STATUS "CheckIncludedHeaders: found as expected (${_nhits} headers), e.g. ${_first}")
elseif(_nhits GREATER 0)
  string(REPLACE ";" "\n  " _hits "${_hits}")
  message(FATAL_ERROR "CheckIncludedHeaders: forbidden headers ('${FORBIDDEN}'):\n  ${_hits}")
else()
  message(STATUS "CheckIncludedHeaders: ${_n} objects, no header matches '${FORBIDDEN}'")
endif()
