# ctest script: redraws every figure from the per-claim reports of the verification ctests
# (`jamscale-verify --figures-only --from FROM --out OUT`) and fails when a paper figure
# (figures/paper/index.tsv) could not be drawn for a reason other than missing data — gnuplot
# failed, or the report's rows could not be read — or when one of the figures that need no fitted
# critical point (they are drawn from the points and curves alone) is missing.
# Arguments: -DVERIFY=<jamscale-verify> -DFROM=<verification-ctest dir> -DOUT=<report dir to write>.
cmake_minimum_required(VERSION 3.20)  # if(IN_LIST) in script mode
foreach(_arg VERIFY FROM OUT)
  if(NOT DEFINED ${_arg})
    message(FATAL_ERROR "check_paper_figures.cmake: -D${_arg}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${VERIFY}" --figures-only --from "${FROM}" --out "${OUT}"
                OUTPUT_VARIABLE _out ERROR_VARIABLE _error RESULT_VARIABLE _status)
if(NOT _status EQUAL 0)
  message(FATAL_ERROR "jamscale-verify --figures-only failed (${_status}): ${_error}")
endif()
message(STATUS "${_out}")

set(_index "${OUT}/figures/paper/index.tsv")
if(NOT EXISTS "${_index}")
  message(FATAL_ERROR "no ${_index}")
endif()
file(STRINGS "${_index}" _lines)
set(_failed "")
set(_drawn "")
foreach(_line IN LISTS _lines)
  if(_line MATCHES "^#" OR _line MATCHES "^name\t")
    continue()
  endif()
  string(REGEX MATCH "^[^\t]+" _name "${_line}")
  if(_line MATCHES "^[^\t]+\tyes\t")
    list(APPEND _drawn "${_name}")
    if(NOT EXISTS "${OUT}/figures/paper/${_name}.png" OR NOT EXISTS "${OUT}/figures/paper/${_name}.svg"
       OR NOT EXISTS "${OUT}/figures/paper/${_name}.tsv")
      list(APPEND _failed "${_name} (listed as drawn, files missing)")
    endif()
  elseif(_line MATCHES "gnuplot failed|could not be read")
    list(APPEND _failed "${_line}")
  endif()
endforeach()
foreach(_name fig5c_dz_vs_J fig6a_lever_vs_J fig6b_dlever_dgamma_vs_lever table1_exponents
              table1_error_vs_runtime appC_force_distribution appC_delta_mu_N)
  if(NOT _name IN_LIST _drawn)
    list(APPEND _failed "${_name} (not drawn)")
  endif()
endforeach()
if(NOT _drawn MATCHES "fig6c_velocity_correlation" OR NOT _drawn MATCHES "fig6d_velocity_correlation_collapse")
  list(APPEND _failed "fig6c/fig6d (no row drew them)")
endif()
if(_failed)
  string(REPLACE ";" "\n  " _failed "${_failed}")
  message(FATAL_ERROR "paper figures not drawn:\n  ${_failed}\n(${_index})")
endif()
list(LENGTH _drawn _n)
message(STATUS "${_n} paper figures drawn: ${_drawn}")
