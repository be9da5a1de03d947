# inertial-soft: spring–dashpot DEM (docs/engines/inertial-soft.md). The descriptor's factory
# relaxes a random start by FIRE.
add_library(jamscale_engine_inertial_soft STATIC inertial_soft.cpp descriptor.cpp)
target_link_libraries(jamscale_engine_inertial_soft PUBLIC jamscale_sim_core jamscale_minimize)
add_subdirectory(tests)
