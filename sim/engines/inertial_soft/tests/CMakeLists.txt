jamscale_add_boost_test(NAME sim_inertial_soft_test SOURCES inertial_soft_test.cpp
                        LIBS jamscale_sim_app LABELS unit)
jamscale_add_boost_test(NAME sim_inertial_soft_friction_test SOURCES friction_test.cpp
                        LIBS jamscale_sim_app LABELS unit)
