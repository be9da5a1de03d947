jamscale_add_boost_test(NAME sim_overdamped_soft_test SOURCES overdamped_soft_test.cpp
                        LIBS jamscale::sim LABELS unit)
