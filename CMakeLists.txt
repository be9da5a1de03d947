# jamscale: scaling theory, simulators and verification suite for dense flows of hard frictionless
# particles near jamming (DeGiuli, Düring, Lerner & Wyart, PRE 91, 062206 (2015)).
cmake_minimum_required(VERSION 3.25)
project(jamscale VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Reference code for dense flows of hard frictionless particles near jamming")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Which parts to build. "theory" builds the theory library, its calculator and the paper checks
# with no numerical library present (no Eigen, SuiteSparse, GSL, Boost); "all" builds everything.
set(JAMSCALE_COMPONENTS "all" CACHE STRING "theory | all")
set_property(CACHE JAMSCALE_COMPONENTS PROPERTY STRINGS theory all)
if(NOT JAMSCALE_COMPONENTS MATCHES "^(theory|all)$")
  message(FATAL_ERROR "JAMSCALE_COMPONENTS='${JAMSCALE_COMPONENTS}': accepted values are theory, all")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# Warnings as errors: CI turns this on (scripts/jamscale under CI=true) so that a warning cannot
# land unnoticed; off by default so that a newer compiler's new warning does not stop a user's build.
option(JAMSCALE_WERROR "Treat compiler warnings as errors" OFF)
# libFuzzer targets of the input readers (fuzz/, preset `fuzz`, clang only; run by scripts/fuzz).
option(JAMSCALE_FUZZ "Build the libFuzzer targets fuzz_scene, fuzz_xyz, fuzz_tsv, fuzz_checkpoint" OFF)
if(JAMSCALE_WERROR)
  add_compile_options(-Werror)
endif()
# CMake's unity build: each target's sources compiled in batches of up to eight, the headers
# parsed once per batch (docs/benchmarks.md § Build and CI time). Needs file-local names to be
# unique within a target; a target whose files cannot be merged sets UNITY_BUILD OFF.
option(JAMSCALE_UNITY_BUILD "Compile each target's sources in batches (CMake unity build)" ON)
set(CMAKE_UNITY_BUILD ${JAMSCALE_UNITY_BUILD})
if(JAMSCALE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Every source is then #included, and GCC takes each file-local type used by a named one (a
  # test case deriving from its fixture, a lambda's capture) for a header's: -Wsubobject-linkage,
  # an ODR hazard only when a header is shared between files. A build with the option off
  # keeps the warning.
  add_compile_options(-Wno-subobject-linkage)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positives inside libstdc++'s char_traits on std::string concatenation and
  # assignment at -O2 (GCC bugs 105329, 105651, 105762), seen or not as inlining goes: the last
  # three showed in 11 objects, all at char_traits.h:407 and :431, once they were built with
  # precompiled headers (cmake/JamscalePch.cmake). ASan checks the bounds at run time.
  add_compile_options(-Wno-restrict -Wno-stringop-overflow -Wno-stringop-overread -Wno-array-bounds)
endif()

include(JamscaleVersion)   # build-time git commit -> jamscale::version target
enable_testing()

# Header-only helpers every command-line tool uses (both from Debian packages).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

if(JAMSCALE_COMPONENTS STREQUAL "all")
  find_package(Eigen3 3.4 CONFIG REQUIRED)
  find_package(SuiteSparse REQUIRED COMPONENTS CHOLMOD SPQR)
  find_package(GSL REQUIRED)
  find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)
  find_package(tomlplusplus REQUIRED)
  find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
  include(JamscaleTesting)
  jamscale_boost_test_setup()
  # .clang-format is enforced on the files listed in cmake/clang_formatted_files.txt (the tree is
  # not formatted as a whole): cmake/CheckFormat.cmake. Without clang-format the test fails.
  find_program(CLANG_FORMAT_EXECUTABLE NAMES clang-format clang-format-14)
  add_test(NAME listed_files_are_clang_formatted
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT_EXECUTABLE}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DLIST=${PROJECT_SOURCE_DIR}/cmake/clang_formatted_files.txt
                   -P ${PROJECT_SOURCE_DIR}/cmake/CheckFormat.cmake)
  set_tests_properties(listed_files_are_clang_formatted PROPERTIES LABELS unit)
endif()

# One-way dependencies (STYLE.md): cli <- nothing (standard-library helpers); theory <- nothing; analysis <- nothing in the repo;
# sim <- nothing in the repo; verification <- everything. Enforced by target visibility.
add_subdirectory(cli)
add_subdirectory(theory)
add_subdirectory(paper-checks)
if(JAMSCALE_COMPONENTS STREQUAL "all")
  add_subdirectory(analysis)
  add_subdirectory(sim)
  add_subdirectory(verification)
  add_subdirectory(fuzz)
endif()

# After every target: which of them reuse a precompiled header (cmake/JamscalePch.cmake).
include(JamscalePch)
jamscale_use_precompiled_headers()
