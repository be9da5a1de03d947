# The hard-contact linear algebra: the contact operator and its sparse LDLᵀ factor. SuiteSparse
# stays PRIVATE: no CHOLMOD header leaks out of this folder (STYLE.md).
add_library(jamscale_hard_contacts STATIC contact_solver.cpp)
target_link_libraries(jamscale_hard_contacts PUBLIC jamscale_sim_core Eigen3::Eigen
                      PRIVATE SuiteSparse::CHOLMOD)
add_subdirectory(tests)
