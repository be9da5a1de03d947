# One executable per piece of the hard-contact machinery; dense_reference.hpp holds the dense
# twins they are checked against.
jamscale_add_boost_test(NAME sim_contact_solver_test SOURCES contact_solver_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
jamscale_add_boost_test(NAME sim_contact_geometry_test SOURCES contact_geometry_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
jamscale_add_boost_test(NAME sim_factor_cache_test SOURCES factor_cache_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
jamscale_add_boost_test(NAME sim_active_set_lcp_test SOURCES active_set_lcp_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
jamscale_add_boost_test(NAME sim_gap_restoration_test SOURCES gap_restoration_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
jamscale_add_boost_test(NAME sim_event_predictor_test SOURCES event_predictor_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
