# verification/: claims as data, the report, and jamscale-verify. May use every other module.
add_library(jamscale_verification STATIC src/claims.cpp src/report.cpp src/figures.cpp src/convergence.cpp
            src/campaign.cpp src/claim_fit.cpp)
target_include_directories(jamscale_verification PUBLIC include)
target_link_libraries(jamscale_verification
  PUBLIC jamscale::theory jamscale::cli nlohmann_json::nlohmann_json
  PRIVATE jamscale::analysis jamscale::version tomlplusplus::tomlplusplus)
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
  JAMSCALE_CLAIMS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/claims.toml")

# One ctest per claim of the quick tier, labelled `verification`. A claim that cannot run yet
# exits 77 and is reported by ctest as skipped.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/claims.toml")
file(STRINGS claims.toml _lines)
set(_in_claim FALSE)
foreach(_line IN LISTS _lines)
  if(_line MATCHES "^\\[\\[(claim|campaign)\\]\\]")
    set(_in_claim FALSE)
    if(CMAKE_MATCH_1 STREQUAL "claim")
      set(_in_claim TRUE)
    endif()
  elseif(_in_claim AND _line MATCHES "^id = \"([^\"]+)\"")
    set(_id "${CMAKE_MATCH_1}")
    add_test(NAME verification.${_id}
             COMMAND jamscale-verify --tier quick --only ${_id}
                     --out "${CMAKE_BINARY_DIR}/verification-ctest/${_id}")
    set_tests_properties(verification.${_id} PROPERTIES LABELS verification SKIP_RETURN_CODE 77)
  endif()
endforeach()

add_subdirectory(tests)
