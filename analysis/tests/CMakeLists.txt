# Unit tests of analysis/ (label unit: each well under a second). Synthetic data comes from
# synthetic.hpp, seeded, so every stochastic check is deterministic.
jamscale_add_boost_test(NAME analysis_gsl_test SOURCES gsl_test.cpp
                        LIBS jamscale_analysis_deps LABELS unit)

foreach(_name blocking estimators autocorrelation power_law_fit profile_likelihood fit_uncertainty bootstrap tsv_table)
  jamscale_add_boost_test(NAME analysis_${_name}_test SOURCES ${_name}_test.cpp
                          LIBS jamscale::analysis LABELS unit)
endforeach()
# physics: ~2 s (bootstraps over 10 000-force samples).
jamscale_add_boost_test(NAME analysis_force_distribution_test SOURCES force_distribution_test.cpp
                        LIBS jamscale::analysis LABELS physics)

jamscale_add_boost_test(NAME analysis_cli_test SOURCES cli_test.cpp
                        LIBS jamscale::analysis nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(analysis_cli_test PRIVATE
                           JAMSCALE_ANALYZE_EXE="$<TARGET_FILE:jamscale-analyze>")
add_dependencies(analysis_cli_test jamscale-analyze)

# The measurement behind the plateau rule's documented bias (blocking.hpp, README.md): not a
# test, built on demand: cmake --build BUILD --target analysis_blocking_calibration.
add_executable(analysis_blocking_calibration EXCLUDE_FROM_ALL blocking_calibration.cpp)
target_link_libraries(analysis_blocking_calibration PRIVATE jamscale::analysis)
# The same for the ratio-of-means jackknife (estimators.hpp, estimators_test.cpp's bands).
add_executable(analysis_estimators_calibration EXCLUDE_FROM_ALL estimators_calibration.cpp)
target_link_libraries(analysis_estimators_calibration PRIVATE jamscale::analysis)
