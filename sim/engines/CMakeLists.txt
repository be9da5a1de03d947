# One folder per engine (docs/architecture.md, "Adding an engine"): each defines the target
# jamscale_engine_<name>, which sim/CMakeLists.txt links into jamscale_sim.
add_subdirectory(overdamped_soft)
add_subdirectory(overdamped_hard)
add_subdirectory(quasistatic)
add_subdirectory(inertial_soft)
# sim/CMakeLists.txt names the engine targets that jamscale_sim links; inertial-soft's link is
# added from here, when sim/CMakeLists.txt has been read (jamscale_sim exists by then).
cmake_language(DEFER DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/.. CALL
               target_link_libraries jamscale_sim PUBLIC jamscale_engine_inertial_soft)
