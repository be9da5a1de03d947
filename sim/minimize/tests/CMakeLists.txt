jamscale_add_boost_test(NAME sim_minimize_test SOURCES fire_test.cpp remove_overlaps_test.cpp
                        LIBS jamscale_minimize LABELS unit)
