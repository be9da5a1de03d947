jamscale_add_boost_test(NAME sim_overdamped_hard_test SOURCES overdamped_hard_test.cpp
                        LIBS jamscale::sim LABELS unit)
