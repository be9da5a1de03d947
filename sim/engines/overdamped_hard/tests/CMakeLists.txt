jamscale_add_boost_test(NAME sim_overdamped_hard_test SOURCES overdamped_hard_test.cpp
                        LIBS jamscale::sim LABELS unit)
# The cases that take seconds: the dilute limit over 30 strains, the factor policy on 3D flows.
jamscale_add_boost_test(NAME sim_overdamped_hard_physics_test SOURCES overdamped_hard_physics_test.cpp
                        LIBS jamscale::sim LABELS physics)
