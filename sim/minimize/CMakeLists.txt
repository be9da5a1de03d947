# Energy minimization (FIRE): placeholder target until the minimizer moves here.
add_library(jamscale_minimize INTERFACE)
target_link_libraries(jamscale_minimize INTERFACE jamscale_sim_core)
