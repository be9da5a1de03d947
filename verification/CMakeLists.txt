# verification/: claims as data, the report, and jamscale-verify. May use every other module.
add_library(jamscale_verification STATIC src/claims.cpp src/verdict.cpp src/envelopes.cpp src/report.cpp src/figures.cpp src/convergence.cpp src/crossover.cpp
            src/campaign.cpp src/claim_fit.cpp src/results_page.cpp
            src/packing_forces.cpp src/references.cpp src/paper_figures.cpp src/point_curves.cpp
            src/slurm.cpp src/axis.cpp)
target_include_directories(jamscale_verification PUBLIC include)
target_link_libraries(jamscale_verification
  PUBLIC jamscale::theory jamscale::cli nlohmann_json::nlohmann_json
  PRIVATE jamscale::analysis jamscale_sim_core jamscale::version tomlplusplus::tomlplusplus)
target_compile_definitions(jamscale_verification PRIVATE
  JAMSCALE_FIGURES_DIR="${PROJECT_SOURCE_DIR}/figures"
  JAMSCALE_GNUPLOT="${GNUPLOT_EXECUTABLE}")

add_executable(jamscale-verify app/jamscale_verify.cpp)
add_dependencies(jamscale-verify jamscale-sim)
target_link_libraries(jamscale-verify PRIVATE jamscale_verification jamscale::version CLI11::CLI11)
target_compile_definitions(jamscale-verify PRIVATE
  JAMSCALE_DEFAULT_REPORT_DIR="${CMAKE_BINARY_DIR}/report"
  JAMSCALE_DEFAULT_RUNS_DIR="${CMAKE_BINARY_DIR}/verification-runs"
  JAMSCALE_SIM_EXE="$<TARGET_FILE:jamscale-sim>"
  JAMSCALE_CLAIMS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/claims.toml"
  JAMSCALE_ENVELOPES_FILE="${CMAKE_CURRENT_SOURCE_DIR}/envelopes.toml")

# One ctest per claim of the quick tier, labelled `verification`, enumerated by the built binary
# (`jamscale-verify --list --tier quick`) when ctest reads its test files, as CMake's
# gtest_discover_tests does: the claim list has one source, the claims parser. A claim that
# cannot run yet exits 77 and is reported by ctest as skipped. Each writes
# verification-ctest/<id>/claim-<id>.json; together they set up the fixture that the results
# page test below requires.
set(JAMSCALE_VERIFICATION_CTEST_DIR "${CMAKE_BINARY_DIR}/verification-ctest")
file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/verification_ctests.cmake"
     CONTENT "set(JAMSCALE_VERIFY_EXE \"$<TARGET_FILE:jamscale-verify>\")
set(JAMSCALE_VERIFICATION_CTEST_DIR \"${JAMSCALE_VERIFICATION_CTEST_DIR}\")
set(JAMSCALE_VERIFICATION_WORKING_DIR \"${CMAKE_CURRENT_BINARY_DIR}\")
set(JAMSCALE_CMAKE_COMMAND \"${CMAKE_COMMAND}\")
include(\"${CMAKE_CURRENT_SOURCE_DIR}/cmake/add_claim_ctests.cmake\")
")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/verification_ctests.cmake")

# docs/results.md's generator on what the claim ctests wrote: fails when a claim of the quick tier
# has no row on the page (verification/cmake/check_results_page.cmake).
add_test(NAME verification.results_page_has_a_row_for_every_claim_of_the_quick_tier
         COMMAND ${CMAKE_COMMAND} -DVERIFY=$<TARGET_FILE:jamscale-verify>
                 -DFROM=${JAMSCALE_VERIFICATION_CTEST_DIR}
                 -DPAGE=${JAMSCALE_VERIFICATION_CTEST_DIR}/results.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_results_page.cmake)
set_tests_properties(verification.results_page_has_a_row_for_every_claim_of_the_quick_tier
                     PROPERTIES LABELS verification FIXTURES_REQUIRED jamscale_quick_claim_reports)

# `scripts/jamscale figures` on what the claim ctests wrote: every paper figure drawn, or not
# drawn for want of data only (verification/cmake/check_paper_figures.cmake).
add_test(NAME verification.paper_figures_are_drawn_from_the_quick_tier_reports
         COMMAND ${CMAKE_COMMAND} -DVERIFY=$<TARGET_FILE:jamscale-verify>
                 -DFROM=${JAMSCALE_VERIFICATION_CTEST_DIR}
                 -DOUT=${JAMSCALE_VERIFICATION_CTEST_DIR}/report
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_paper_figures.cmake)
set_tests_properties(verification.paper_figures_are_drawn_from_the_quick_tier_reports
                     PROPERTIES LABELS verification FIXTURES_REQUIRED jamscale_quick_claim_reports)

add_subdirectory(tests)
