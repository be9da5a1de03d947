# ctest script: writes the results page from the per-claim reports of the verification ctests and
# fails when a claim of the quick tier (`jamscale-verify --list`) has no table row on the page.
# Arguments: -DVERIFY=<jamscale-verify> -DFROM=<verification-ctest dir> -DPAGE=<page to write>.
foreach(_arg VERIFY FROM PAGE)
  if(NOT DEFINED ${_arg})
    message(FATAL_ERROR "check_results_page.cmake: -D${_arg}=... is required")
  endif()
endforeach()

execute_process(COMMAND "${VERIFY}" --list --tier quick OUTPUT_VARIABLE _claims
                ERROR_VARIABLE _error RESULT_VARIABLE _status)
if(NOT _status EQUAL 0)
  message(FATAL_ERROR "jamscale-verify --list --tier quick failed (${_status}): ${_error}")
endif()
execute_process(COMMAND "${VERIFY}" --results-markdown "${PAGE}" --from "${FROM}"
                OUTPUT_VARIABLE _out ERROR_VARIABLE _error RESULT_VARIABLE _status)
if(NOT _status EQUAL 0)
  message(FATAL_ERROR "jamscale-verify --results-markdown failed (${_status}): ${_error}")
endif()

file(READ "${PAGE}" _page)
string(REPLACE "\n" ";" _claims "${_claims}")
set(_missing "")
set(_count 0)
foreach(_id IN LISTS _claims)
  if(_id STREQUAL "")
    continue()
  endif()
  math(EXPR _count "${_count} + 1")
  # A claim's rows start a table line: "| <id> |" or "| <id>@<label> |".
  string(REGEX REPLACE "([][.+*?^$(){}|\\\\])" "\\\\\\1" _re "${_id}")
  if(NOT _page MATCHES "\n\\| ${_re}(@[^ |]+)? \\|")
    list(APPEND _missing "${_id}")
  endif()
endforeach()
if(_missing)
  string(REPLACE ";" " " _missing "${_missing}")
  message("claims without a row: ${_missing}")  # one unwrapped line, for tests and logs
  message(FATAL_ERROR "${PAGE} has no row for: ${_missing}")
endif()
message(STATUS "${PAGE}: a row for each of the ${_count} claims of the quick tier")
