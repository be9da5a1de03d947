# quasistatic: jammed packings at a target pressure by FIRE on the enthalpy
# (docs/engines/quasistatic.md).
add_library(jamscale_engine_quasistatic STATIC quasistatic.cpp descriptor.cpp)
target_link_libraries(jamscale_engine_quasistatic PUBLIC jamscale_sim_core jamscale_minimize)
add_subdirectory(tests)
