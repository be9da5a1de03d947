# overdamped-soft: the Durian bubble model (docs/engines/overdamped-soft.md).
add_library(jamscale_engine_overdamped_soft STATIC overdamped_soft.cpp)
# jamscale_minimize: transitional, for the callers of remove_overlaps that link it through
# jamscale_sim (the engine factory); the soft engine itself does not minimize.
target_link_libraries(jamscale_engine_overdamped_soft PUBLIC jamscale_sim_core jamscale_minimize)
add_subdirectory(tests)
