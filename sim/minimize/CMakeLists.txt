# Energy minimization: FIRE (fire.hpp) and the relaxation of states for hard particles
# (remove_overlaps.hpp); FIRE drives the quasistatic engine (engines/quasistatic/).
add_library(jamscale_minimize STATIC fire.cpp remove_overlaps.cpp)
target_link_libraries(jamscale_minimize PUBLIC jamscale_sim_core)
add_subdirectory(tests)
