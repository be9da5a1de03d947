# Included by ctest (the directory's TEST_INCLUDE_FILES): registers one test per claim of the
# quick tier from `jamscale-verify --list-campaigns --tier quick`, and one per campaign those claims
# run (verification.campaign.<id>: `jamscale-verify --tier quick --campaign <id>`), a fixture the
# claims that use it require. Each campaign is then run once, in a ctest slot of its own; its
# claims start when their campaigns are in and reuse the runs. (When the claims ran their
# campaigns themselves, the second claim of a campaign waited for the first's file lock in a ctest
# slot: a core idle for 60 s of the 3D packings' campaign.) Set before the include:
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

execute_process(COMMAND "${JAMSCALE_VERIFY_EXE}" --list-campaigns --tier quick
                OUTPUT_VARIABLE _jamscale_claims ERROR_VARIABLE _jamscale_list_error
                RESULT_VARIABLE _jamscale_list_status)
if(NOT _jamscale_list_status EQUAL 0)
  string(STRIP "${_jamscale_list_error}" _jamscale_list_error)
  add_test(verification.LIST_FAILED "${JAMSCALE_CMAKE_COMMAND}" -E echo
           "jamscale-verify --list-campaigns --tier quick failed: ${_jamscale_list_error}")
  set_tests_properties(verification.LIST_FAILED PROPERTIES LABELS verification WILL_FAIL TRUE)
  return()
endif()

# One line a claim: its id, a tab, its campaigns (space-separated; none for a claim the tier does
# not measure).
string(REPLACE "\n" ";" _jamscale_claims "${_jamscale_claims}")
set(_jamscale_campaigns)
foreach(_line IN LISTS _jamscale_claims)
  if(_line STREQUAL "")
    continue()
  endif()
  if(NOT _line MATCHES "^([^\t]+)\t(.*)$")
    message(FATAL_ERROR "jamscale-verify --list-campaigns: a line without a tab: '${_line}'")
  endif()
  set(_id "${CMAKE_MATCH_1}")
  string(REPLACE " " ";" _campaigns "${CMAKE_MATCH_2}")
  list(APPEND _jamscale_campaigns ${_campaigns})
  list(TRANSFORM _campaigns PREPEND "jamscale_quick_campaign_")
  add_test(verification.${_id} "${JAMSCALE_VERIFY_EXE}" --tier quick --only ${_id}
           --out "${JAMSCALE_VERIFICATION_CTEST_DIR}/${_id}")
  set_tests_properties(verification.${_id} PROPERTIES
    LABELS verification SKIP_RETURN_CODE 77
    WORKING_DIRECTORY "${JAMSCALE_VERIFICATION_WORKING_DIR}"
    FIXTURES_SETUP jamscale_quick_claim_reports
    FIXTURES_REQUIRED "${_campaigns}")
endforeach()

list(REMOVE_DUPLICATES _jamscale_campaigns)
foreach(_campaign IN LISTS _jamscale_campaigns)
  add_test(verification.campaign.${_campaign} "${JAMSCALE_VERIFY_EXE}" --tier quick --campaign ${_campaign})
  set_tests_properties(verification.campaign.${_campaign} PROPERTIES
    LABELS verification
    WORKING_DIRECTORY "${JAMSCALE_VERIFICATION_WORKING_DIR}"
    FIXTURES_SETUP jamscale_quick_campaign_${_campaign})
endforeach()
