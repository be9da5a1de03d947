# Precompiled headers: the standard library, nlohmann/json and Eigen/Core parsed once per build
# instead of once per object (and Boost.Test for the tests). Two donors, each an object library of
# one empty source; every other target of sim/, verification/ and of the tests reuses one of them
# (target_precompile_headers REUSE_FROM). Measured on 7 test objects: 25-35 % less compile time
# each (docs/benchmarks.md § Build and CI time).
#
# Left out, so that what they compile stays theirs alone: the theory library, its calculator and
# the paper checks (built with no numerical library), analysis and its tool (CheckIncludedHeaders:
# no header of the simulation stack), cli, the test main (it defines BOOST_TEST_MODULE before its
# include) and the version target. A reused header that the compiler refuses (other flags) would be
# parsed again as text, silently slower: -Winvalid-pch says so, and under JAMSCALE_WERROR (CI)
# fails the build. JAMSCALE_PCH=OFF builds without them.
option(JAMSCALE_PCH "Precompiled headers for the simulation, verification and test targets" ON)

set(_jamscale_pch_headers <algorithm> <cmath> <cstdint> <filesystem> <fstream> <limits> <map>
    <sstream> <stdexcept> <string> <vector> <nlohmann/json.hpp> <Eigen/Core>)

function(_jamscale_pch_donor name)
  cmake_parse_arguments(D "" "" "LIBS;HEADERS" ${ARGN})
  set(_src "${CMAKE_BINARY_DIR}/generated/${name}.cpp")
  file(WRITE "${_src}" "// The donor of a precompiled header (cmake/JamscalePch.cmake).\n")
  add_library(${name} OBJECT "${_src}")
  target_link_libraries(${name} PRIVATE ${D_LIBS})
  target_precompile_headers(${name} PRIVATE ${D_HEADERS})
  target_compile_options(${name} PRIVATE -Winvalid-pch)
endfunction()

# Every target defined in DIR and below.
function(_jamscale_targets_below dir out)
  get_property(_targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(_subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(_sub IN LISTS _subdirs)
    _jamscale_targets_below("${_sub}" _more)
    list(APPEND _targets ${_more})
  endforeach()
  set(${out} ${_targets} PARENT_SCOPE)
endfunction()

# Called once, after every target is defined (the top-level CMakeLists.txt).
function(jamscale_use_precompiled_headers)
  if(NOT JAMSCALE_PCH OR NOT JAMSCALE_COMPONENTS STREQUAL "all")
    return()
  endif()
  _jamscale_pch_donor(jamscale_pch_library LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
                      HEADERS ${_jamscale_pch_headers})
  _jamscale_pch_donor(jamscale_pch_test LIBS jamscale_test_main Eigen3::Eigen nlohmann_json::nlohmann_json
                      HEADERS ${_jamscale_pch_headers} <boost/test/unit_test.hpp>)
  target_compile_options(jamscale_pch_test PRIVATE ${JAMSCALE_TEST_CODE_OPTIONS})

  _jamscale_targets_below("${PROJECT_SOURCE_DIR}" _all)
  set(_excluded jamscale_pch_library jamscale_pch_test jamscale_test_main jamscale_header_check_canary)
  foreach(_t IN LISTS _all)
    if(_t IN_LIST _excluded)
      continue()
    endif()
    get_target_property(_type ${_t} TYPE)
    if(NOT _type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|OBJECT_LIBRARY)$")
      continue()
    endif()
    get_target_property(_src_dir ${_t} SOURCE_DIR)
    get_target_property(_links ${_t} LINK_LIBRARIES)
    if(_links AND "jamscale_test_main" IN_LIST _links)
      set(_donor jamscale_pch_test)
    elseif(_src_dir MATCHES "^${PROJECT_SOURCE_DIR}/(sim|verification)(/|$)")
      set(_donor jamscale_pch_library)
    else()
      continue()  # theory, paper-checks, analysis, cli, fuzz, version: their own headers only
    endif()
    target_precompile_headers(${_t} REUSE_FROM ${_donor})
    target_compile_options(${_t} PRIVATE -Winvalid-pch)
  endforeach()
endfunction()
