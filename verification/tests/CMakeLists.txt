jamscale_add_boost_test(NAME verification_claims_test SOURCES claims_test.cpp
                        LIBS jamscale_verification LABELS unit)
target_compile_definitions(verification_claims_test PRIVATE
  JAMSCALE_CLAIMS_FILE="${PROJECT_SOURCE_DIR}/verification/claims.toml")
jamscale_add_boost_test(NAME verification_report_test SOURCES report_test.cpp
                        LIBS jamscale_verification LABELS physics)
target_compile_definitions(verification_report_test PRIVATE
  JAMSCALE_VERIFY_EXE="$<TARGET_FILE:jamscale-verify>")
add_dependencies(verification_report_test jamscale-verify)
jamscale_add_boost_test(NAME verification_results_page_test SOURCES results_page_test.cpp
                        LIBS jamscale_verification LABELS unit)
# The results-page check itself (verification/cmake/check_results_page.cmake) on a stand-in for
# jamscale-verify: it must fail, naming exactly the one claim that has no row.
add_test(NAME verification_results_page_check_names_the_claim_without_a_row
         COMMAND ${CMAKE_COMMAND} -DVERIFY=${CMAKE_CURRENT_SOURCE_DIR}/fake_verify_for_page_check.sh
                 -DFROM=${CMAKE_CURRENT_BINARY_DIR} -DPAGE=${CMAKE_CURRENT_BINARY_DIR}/fake_results_page.md
                 -P ${PROJECT_SOURCE_DIR}/verification/cmake/check_results_page.cmake)
set_tests_properties(verification_results_page_check_names_the_claim_without_a_row PROPERTIES
                     LABELS unit PASS_REGULAR_EXPRESSION "claims without a row: b\\.two_more\n")
jamscale_add_boost_test(NAME verification_verdict_test SOURCES verdict_test.cpp
                        LIBS jamscale_verification jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME verification_envelopes_test SOURCES envelopes_test.cpp
                        LIBS jamscale_verification LABELS unit)
jamscale_add_boost_test(NAME verification_packing_forces_test SOURCES packing_forces_test.cpp
                        LIBS jamscale_verification LABELS unit)
jamscale_add_boost_test(NAME verification_crossover_test SOURCES crossover_test.cpp
                        LIBS jamscale_verification jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME verification_references_test SOURCES references_test.cpp
                        LIBS jamscale_verification jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME verification_campaign_test SOURCES campaign_test.cpp
                        LIBS jamscale_verification jamscale_sim_core LABELS unit)
jamscale_add_boost_test(NAME verification_paper_figures_test SOURCES paper_figures_test.cpp
                        LIBS jamscale_verification jamscale::theory LABELS unit)
# The Slurm executor with stand-ins for sbatch, squeue and jamscale-sim (slurm.hpp): the array
# script, a re-submission of only the missing point, --collect; and the provenance jamscale-sim
# writes into summary.json.
jamscale_add_boost_test(NAME verification_slurm_test SOURCES slurm_test.cpp
                        LIBS jamscale_verification LABELS unit)
target_compile_definitions(verification_slurm_test PRIVATE JAMSCALE_SIM_EXE="$<TARGET_FILE:jamscale-sim>")
add_dependencies(verification_slurm_test jamscale-sim)
# A campaign through a real one-node Slurm that the test starts (munged, slurmctld, slurmd in a
# temp dir; stopped on exit): one task cancelled, --collect, the re-submission of that task alone,
# the report equal to the local executor's. Exit 77 (skipped) when the daemons cannot start here.
add_test(NAME verification_slurm_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_integration.sh $<TARGET_FILE:jamscale-sim>
                 $<TARGET_FILE:jamscale-verify>)
set_tests_properties(verification_slurm_integration PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT 180)
# The HTML results page in a real headless Chromium (its filters and embedded figures). Exit 77
# (skipped) without one: CI does not install a browser.
add_test(NAME verification_html_report_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/html_report_browser.sh $<TARGET_FILE:jamscale-verify>)
set_tests_properties(verification_html_report_browser PROPERTIES LABELS integration
                     SKIP_RETURN_CODE 77 TIMEOUT 120)
jamscale_add_boost_test(NAME verification_axis_test SOURCES axis_test.cpp
                        LIBS jamscale_verification jamscale::theory LABELS unit)
