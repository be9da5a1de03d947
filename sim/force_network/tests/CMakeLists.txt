# The force-network module's tests (networks.hpp: the lattices, clusters, random networks and
# soft packings they use) and force_network_bench, which times the null space on random 2D
# networks (not a test: run it by hand, its numbers go to docs/benchmarks.md).
jamscale_add_boost_test(NAME sim_force_network_test SOURCES force_network_test.cpp
                        LIBS jamscale_force_network LABELS unit)
jamscale_add_boost_test(NAME sim_force_network_appendix_c_test SOURCES appendix_c_test.cpp
                        LIBS jamscale_force_network jamscale_minimize LABELS unit)
jamscale_add_boost_test(NAME sim_force_network_nnls_test SOURCES nnls_test.cpp
                        LIBS jamscale_force_network jamscale_minimize LABELS unit)
jamscale_add_boost_test(NAME sim_force_network_contact_classes_test SOURCES contact_classes_test.cpp
                        LIBS jamscale_force_network jamscale_minimize LABELS unit)
add_executable(force_network_bench force_network_bench.cpp)
target_link_libraries(force_network_bench PRIVATE jamscale_force_network jamscale_minimize)
