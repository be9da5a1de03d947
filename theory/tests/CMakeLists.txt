jamscale_add_boost_test(NAME theory_exponents_test SOURCES exponents_test.cpp
                        LIBS jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME theory_power_balance_test SOURCES power_balance_test.cpp
                        LIBS jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME theory_paper_values_test SOURCES paper_values_test.cpp
                        LIBS jamscale::theory LABELS unit)
jamscale_add_boost_test(NAME theory_cli_test SOURCES cli_test.cpp
                        LIBS jamscale::theory nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(theory_cli_test PRIVATE
                           JAMSCALE_THEORY_EXE="$<TARGET_FILE:jamscale-theory>")
add_dependencies(theory_cli_test jamscale-theory)

# The calculator must not link any numerical library (INTERFACE.md: links the theory library only).
add_test(NAME theory_calculator_links_no_numerical_library
         COMMAND sh -c "! ldd \"$<TARGET_FILE:jamscale-theory>\" | grep -E 'cholmod|spqr|gsl|boost|tomlplusplus|eigen'")
set_tests_properties(theory_calculator_links_no_numerical_library PROPERTIES LABELS unit)
