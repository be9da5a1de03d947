jamscale_add_boost_test(NAME sim_numerical_stack_test SOURCES numerical_stack_test.cpp
                        LIBS jamscale_sim_deps LABELS unit)
