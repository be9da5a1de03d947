jamscale_add_boost_test(NAME sim_inertial_soft_test SOURCES inertial_soft_test.cpp hertz_test.cpp
                        LIBS jamscale_sim_app LABELS unit)
