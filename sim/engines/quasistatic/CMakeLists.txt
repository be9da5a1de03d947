# quasistatic: jammed packings at a target pressure by FIRE on the enthalpy
# (docs/engines/quasistatic.md); each packing's hard-particle force network and Appendix C by
# jamscale_force_network (network_summary.cpp).
add_library(jamscale_engine_quasistatic STATIC quasistatic.cpp descriptor.cpp network_summary.cpp)
target_link_libraries(jamscale_engine_quasistatic PUBLIC jamscale_sim_core jamscale_minimize
                      PRIVATE jamscale_force_network)
add_subdirectory(tests)
