# One binary for the engine's suites (inertial_soft, inertial_soft_hertz, inertial_soft_friction):
# each test executable costs a link in the release and the sanitizer builds of CI.
jamscale_add_boost_test(NAME sim_inertial_soft_test
                        SOURCES inertial_soft_test.cpp hertz_test.cpp friction_test.cpp
                        LIBS jamscale_sim_app LABELS unit)
