# The shared physics parts (contact laws, the pair loop), each with hand-computable cases and a
# brute-force twin.
jamscale_add_boost_test(NAME sim_parts_test SOURCES contact_law_test.cpp pair_loop_test.cpp
                        LIBS jamscale_sim_core LABELS unit)
