# sim/: the simulators. Depends on nothing else in the repository (STYLE.md). Dimension is a
# template parameter, D = 2 and 3 instantiated in the .cpp files.
#
# Targets, each a folder (docs/architecture.md):
#   jamscale_sim_core        include/ + src/: box, particles, neighbour lists, the engine seam,
#                            the registries' types, observables, snapshots and checkpoints
#   jamscale_minimize        minimize/: energy minimization (FIRE)
#   jamscale_hard_contacts   hard_contacts/: the contact operator and its sparse factor (CHOLMOD)
#   jamscale_force_network   force_network/: force networks of packings (SuiteSparseQR), Appendix C
#   jamscale_engine_<name>   engines/<name>/: one engine with its descriptor
#   jamscale_sim             the registry of built-in engines (engines/registry.cpp) and scene
#                            validation: what applications link (jamscale::sim)
add_library(jamscale_sim_core STATIC
  src/particles.cpp
  src/contact_law.cpp
  src/neighbor_list.cpp
  src/observables.cpp
  src/snapshot_io.cpp
  src/registry.cpp
  src/scene_values.cpp
  src/initial_state.cpp
  src/observable_registry.cpp)
target_include_directories(jamscale_sim_core PUBLIC include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jamscale_sim_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE jamscale::cli)

add_subdirectory(minimize)
add_subdirectory(hard_contacts)
add_subdirectory(force_network)
add_subdirectory(engines)

add_library(jamscale_sim STATIC
  src/scene.cpp
  src/engines.cpp
  engines/registry.cpp)
target_link_libraries(jamscale_sim
  PUBLIC jamscale_sim_core jamscale_engine_overdamped_soft jamscale_engine_overdamped_hard
         jamscale_engine_quasistatic jamscale_engine_inertial_soft jamscale_engine_inertial_hard
  PRIVATE tomlplusplus::tomlplusplus jamscale::cli)
add_library(jamscale::sim ALIAS jamscale_sim)

# jamscale-sim's commands (the runner, bench, engines) as a library, so that tests run scenes as
# the binary does. The application (not the sim library) links analysis for the block errors of
# summary.json: the modules stay independent, the application composes them.
add_library(jamscale_sim_app STATIC app/runner.cpp app/accumulators.cpp app/bench.cpp app/lammps_input.cpp
            app/lammps_export.cpp app/engines_command.cpp app/number_format.cpp)
target_include_directories(jamscale_sim_app PUBLIC app)
target_link_libraries(jamscale_sim_app PUBLIC jamscale::sim
                      PRIVATE jamscale::analysis jamscale::cli jamscale::version)
# The reader of the LAMMPS round trip's dumps (jamscale-analyze lammps): frames into snapshots and
# through sim's observables. Its header has standard types only and it links the core alone (no
# engine, no CHOLMOD), so the analysis tool can call it without including the simulation stack.
add_library(jamscale_lammps_dump STATIC app/lammps_dump.cpp)
target_include_directories(jamscale_lammps_dump PUBLIC app)
target_link_libraries(jamscale_lammps_dump PRIVATE jamscale_sim_core nlohmann_json::nlohmann_json)
add_executable(jamscale-sim app/jamscale_sim.cpp)
target_link_libraries(jamscale-sim PRIVATE jamscale_sim_app jamscale::cli jamscale::version CLI11::CLI11)

add_subdirectory(tests)
