# overdamped-soft: the Durian bubble model (docs/engines/overdamped-soft.md).
add_library(jamscale_engine_overdamped_soft STATIC overdamped_soft.cpp descriptor.cpp)
target_link_libraries(jamscale_engine_overdamped_soft PUBLIC jamscale_sim_core)
add_subdirectory(tests)
