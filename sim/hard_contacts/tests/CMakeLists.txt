jamscale_add_boost_test(NAME sim_contact_solver_test SOURCES contact_solver_test.cpp
                        LIBS jamscale_hard_contacts LABELS unit)
