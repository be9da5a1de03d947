# The shared physics parts (contact laws, the pair loop), each with hand-computable cases and a
# brute-force twin.
jamscale_add_boost_test(NAME sim_parts_test SOURCES contact_law_test.cpp pair_loop_test.cpp
                        LIBS jamscale_sim_core LABELS unit)
# Two test files with file-local constants of the same names (kRoundOff): compiled apart in a
# unity build (JAMSCALE_UNITY_BUILD).
set_target_properties(sim_parts_test PROPERTIES UNITY_BUILD OFF)
