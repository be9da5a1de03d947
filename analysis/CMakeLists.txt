# analysis/: block averaging, autocorrelation, power-law fits, bootstrap and window scans, a TSV
# reader, and jamscale-analyze. Consumes arrays and files, never sim/ types (STYLE.md): it links
# GSL and the standard-library helpers of jamscale::cli, nothing else of the repository.
add_library(jamscale_analysis_deps INTERFACE)
target_link_libraries(jamscale_analysis_deps INTERFACE GSL::gsl)

add_library(jamscale_analysis STATIC
  src/autocorrelation.cpp
  src/blocking.cpp
  src/bootstrap.cpp
  src/critical_fit.cpp
  src/estimators.cpp
  src/fit_points.cpp
  src/fit_uncertainty.cpp
  src/force_distribution.cpp
  src/gsl_support.cpp
  src/power_law_fit.cpp
  src/profile_likelihood.cpp
  src/tsv_table.cpp
  src/validation.cpp)
target_include_directories(jamscale_analysis PUBLIC include PRIVATE src)
# GSL stays private: no GSL type appears in the public headers.
target_link_libraries(jamscale_analysis PRIVATE jamscale_analysis_deps jamscale::cli)
add_library(jamscale::analysis ALIAS jamscale_analysis)

add_executable(jamscale-analyze app/jamscale_analyze.cpp app/fit_command.cpp app/series_commands.cpp
               app/column_set.cpp app/lammps_command.cpp)
# `lammps` reads a LAMMPS run's dumps with sim's reader (jamscale_lammps_dump: standard types in
# its header, the core's observables behind it, no engine): z and the lever are sim's code, not
# written again here. The checks below still hold: no simulation header in these objects, no
# CHOLMOD, SPQR, toml++ or Boost in the binary.
target_link_libraries(jamscale-analyze PRIVATE jamscale::analysis jamscale::cli jamscale::version
                      CLI11::CLI11 nlohmann_json::nlohmann_json jamscale_lammps_dump)

add_subdirectory(tests)

# One-way dependencies (STYLE.md): the tool links GSL and the standard-library helpers, none of the
# simulation stack. ldd sees the shared libraries; the header-only ones (Eigen) only the header
# check below sees: no object of the library or the tool includes a header of the simulation stack
# (cmake/CheckIncludedHeaders.cmake, Ninja's deps log; its self-test is in theory/tests).
set(_forbidden "cholmod|spqr|tomlplusplus|boost")
add_test(NAME analysis_tool_links_no_simulation_library
         COMMAND sh -c "! ldd \"$<TARGET_FILE:jamscale-analyze>\" | grep -E '${_forbidden}'")
set_tests_properties(analysis_tool_links_no_simulation_library PROPERTIES LABELS unit)
if(CMAKE_GENERATOR MATCHES "Ninja")
  add_test(NAME analysis_sources_include_no_simulation_library_header
           COMMAND ${CMAKE_COMMAND} -DNINJA=${CMAKE_MAKE_PROGRAM} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   "-DOBJECTS=$<TARGET_OBJECTS:jamscale_analysis>;$<TARGET_OBJECTS:jamscale-analyze>"
                   "-DFORBIDDEN=/(eigen3|suitesparse|boost|toml\\+\\+)/"
                   -P "${PROJECT_SOURCE_DIR}/cmake/CheckIncludedHeaders.cmake")
  set_tests_properties(analysis_sources_include_no_simulation_library_header PROPERTIES LABELS unit)
endif()
