# Included by ctest (the directory's TEST_INCLUDE_FILES): registers one test per claim of the
# quick tier from `jamscale-verify --list --tier quick`. Set before the include:
# JAMSCALE_VERIFY_EXE, JAMSCALE_VERIFICATION_CTEST_DIR, JAMSCALE_VERIFICATION_WORKING_DIR,
# JAMSCALE_CMAKE_COMMAND.
# Before the binary is built there is one placeholder test that fails and says so, as
# gtest_discover_tests does; a --list that fails gives one failing test with its message.
if(NOT EXISTS "${JAMSCALE_VERIFY_EXE}")
  add_test(verification.NOT_BUILT "${JAMSCALE_CMAKE_COMMAND}" -E echo
           "jamscale-verify is not built: build it, then ctest lists the verification tests")
  set_tests_properties(verification.NOT_BUILT PROPERTIES LABELS verification WILL_FAIL TRUE)
  return()
endif()

execute_process(COMMAND "${JAMSCALE_VERIFY_EXE}" --list --tier quick
                OUTPUT_VARIABLE _jamscale_claims ERROR_VARIABLE _jamscale_list_error
                RESULT_VARIABLE _jamscale_list_status)
if(NOT _jamscale_list_status EQUAL 0)
  string(STRIP "${_jamscale_list_error}" _jamscale_list_error)
  add_test(verification.LIST_FAILED "${JAMSCALE_CMAKE_COMMAND}" -E echo
           "jamscale-verify --list --tier quick failed: ${_jamscale_list_error}")
  set_tests_properties(verification.LIST_FAILED PROPERTIES LABELS verification WILL_FAIL TRUE)
  return()
endif()

string(REPLACE "\n" ";" _jamscale_claims "${_jamscale_claims}")
foreach(_id IN LISTS _jamscale_claims)
  if(_id STREQUAL "")
    continue()
  endif()
  add_test(verification.${_id} "${JAMSCALE_VERIFY_EXE}" --tier quick --only ${_id}
           --out "${JAMSCALE_VERIFICATION_CTEST_DIR}/${_id}")
  set_tests_properties(verification.${_id} PROPERTIES
    LABELS verification SKIP_RETURN_CODE 77
    WORKING_DIRECTORY "${JAMSCALE_VERIFICATION_WORKING_DIR}"
    FIXTURES_SETUP jamscale_quick_claim_reports)
endforeach()
