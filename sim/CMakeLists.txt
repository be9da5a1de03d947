# sim/: the simulators (overdamped-hard, overdamped-soft, inertial-soft, inertial-hard,
# quasistatic). Depends on nothing else in the repository. The engines arrive with later issues;
# for now this module provides the link interface of its numerical stack and a test that the
# stack (Eigen, CHOLMOD with its Modify module, SPQR) is found and works as Debian ships it.
add_library(jamscale_sim_deps INTERFACE)
target_link_libraries(jamscale_sim_deps INTERFACE Eigen3::Eigen SuiteSparse::CHOLMOD
                      SuiteSparse::SPQR)
add_subdirectory(tests)
