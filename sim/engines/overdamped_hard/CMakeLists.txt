# overdamped-hard: the Affine Solvent Model, hard particles with exact contact forces
# (docs/engines/overdamped-hard.md). The descriptor's factory relaxes a random start by FIRE.
add_library(jamscale_engine_overdamped_hard STATIC overdamped_hard.cpp descriptor.cpp)
target_link_libraries(jamscale_engine_overdamped_hard PUBLIC jamscale_sim_core jamscale_hard_contacts
                      jamscale_minimize)
add_subdirectory(tests)
