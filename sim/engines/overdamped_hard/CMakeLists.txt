# overdamped-hard: the Affine Solvent Model, hard particles with exact contact forces
# (docs/engines/overdamped-hard.md).
add_library(jamscale_engine_overdamped_hard STATIC overdamped_hard.cpp)
target_link_libraries(jamscale_engine_overdamped_hard PUBLIC jamscale_sim_core jamscale_hard_contacts)
add_subdirectory(tests)
