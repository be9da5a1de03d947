# Test helpers. Labels (ctest -L): unit (each well under a second), paper (one per printed number
# of the paper), physics (seconds), verification (one per claim of the quick tier), full (opt-in).

# One shared object with Boost.Test's main, so each test executable compiles only its own cases.
function(jamscale_boost_test_setup)
  if(TARGET jamscale_test_main)
    return()
  endif()
  file(WRITE "${CMAKE_BINARY_DIR}/generated/boost_test_main.cpp"
       "#define BOOST_TEST_MODULE jamscale\n#include <boost/test/unit_test.hpp>\n")
  add_library(jamscale_test_main STATIC "${CMAKE_BINARY_DIR}/generated/boost_test_main.cpp")
  target_link_libraries(jamscale_test_main PUBLIC Boost::unit_test_framework)
  # jamscale/test_support.hpp: running binaries and reading files in the end-to-end tests.
  target_include_directories(jamscale_test_main PUBLIC "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/testing")
  target_compile_definitions(jamscale_test_main PUBLIC BOOST_TEST_DYN_LINK)
endfunction()

# The tests' own code is compiled at -O1 in the optimized builds (Release, RelWithDebInfo): it
# calls the libraries it tests, which keep the build's -O3 or -O2, and -O1 compiles a test object
# in 0.6-0.7 of the time -O3 takes (5 test objects, 2026-12-24). The test donor of the
# precompiled header takes the same option (cmake/JamscalePch.cmake).
set(JAMSCALE_TEST_CODE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O1>")

# Tests a build leaves out entirely (neither built nor registered): the sanitizer preset asan-fast
# names the integration tests (CMakePresets.json), which its CI run does not execute, so that
# their compilation under ASan does not count against the CI budget either.
set(JAMSCALE_OMITTED_TESTS "" CACHE STRING "test executables not built in this build (a list)")

# jamscale_add_boost_test(NAME name SOURCES a.cpp ... LIBS lib ... LABELS unit ...
#                         [APART test_name suite/case])
# Builds one executable and registers it as one ctest. APART registers one of its cases as a ctest
# of its own (same executable, same labels; the first runs all the others): a long case that runs
# beside the rest under `ctest --parallel` (the runner's hard speed scene, ~85 s under ASan).
function(jamscale_add_boost_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS;APART" ${ARGN})
  if(T_NAME IN_LIST JAMSCALE_OMITTED_TESTS)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE jamscale_test_main ${T_LIBS})
  target_compile_options(${T_NAME} PRIVATE ${JAMSCALE_TEST_CODE_OPTIONS})
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  set(_filter)
  if(T_APART)
    list(LENGTH T_APART _n)
    if(NOT _n EQUAL 2)
      message(FATAL_ERROR "jamscale_add_boost_test(${T_NAME}): APART takes a test name and suite/case")
    endif()
    list(GET T_APART 0 _apart_name)
    list(GET T_APART 1 _apart_case)
    set(_filter "--run_test=!${_apart_case}")
    add_test(NAME ${_apart_name} COMMAND ${T_NAME} --run_test=${_apart_case} --log_level=warning
             --report_level=short)
    set_tests_properties(${_apart_name} PROPERTIES LABELS "${T_LABELS}")
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${_filter} --log_level=warning --report_level=short)
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
endfunction()
