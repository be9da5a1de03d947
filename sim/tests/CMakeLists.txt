jamscale_add_boost_test(NAME sim_numerical_stack_test SOURCES numerical_stack_test.cpp
                        LIBS jamscale_sim_deps LABELS unit)
jamscale_add_boost_test(NAME sim_core_test SOURCES core_test.cpp LIBS jamscale::sim LABELS unit)
jamscale_add_boost_test(NAME sim_overdamped_soft_test SOURCES overdamped_soft_test.cpp
                        LIBS jamscale::sim LABELS unit)
