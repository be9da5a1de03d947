# sim/: the simulators. Depends on nothing else in the repository (STYLE.md). Engines so far:
# overdamped-soft. Dimension is a template parameter, D = 2 and 3 instantiated in the .cpp files.
add_library(jamscale_sim_deps INTERFACE)
target_link_libraries(jamscale_sim_deps INTERFACE Eigen3::Eigen SuiteSparse::CHOLMOD
                      SuiteSparse::SPQR)

add_library(jamscale_sim STATIC
  src/particles.cpp
  src/neighbor_list.cpp
  src/overdamped_soft.cpp
  src/overdamped_hard.cpp
  src/contact_solver.cpp
  src/observables.cpp
  src/scene.cpp
  src/snapshot_io.cpp
  src/engines.cpp)
target_include_directories(jamscale_sim PUBLIC include PRIVATE src)
target_link_libraries(jamscale_sim PUBLIC jamscale_sim_deps nlohmann_json::nlohmann_json
                      PRIVATE tomlplusplus::tomlplusplus jamscale::cli)
add_library(jamscale::sim ALIAS jamscale_sim)

add_subdirectory(tests)

# jamscale-sim: the scene runner. The binary (not the sim library) links analysis for the block
# errors of summary.json: the modules stay independent, the application composes them.
add_executable(jamscale-sim app/jamscale_sim.cpp app/runner.cpp app/bench.cpp)
target_link_libraries(jamscale-sim PRIVATE jamscale::sim jamscale::analysis jamscale::cli
                      jamscale::version CLI11::CLI11)
