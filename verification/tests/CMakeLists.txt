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
