# The hard-contact machinery, one responsibility per file: contact geometry and the matrix S
# (contact_geometry.hpp), the factors of S W Sᵀ (contact_solver), which factor serves what
# (factor_cache), the contact forces (active_set_lcp), the projection back to contact
# (gap_restoration), the first closing within a step (event_predictor.hpp). SuiteSparse stays
# PRIVATE: no CHOLMOD header leaks out of this folder (STYLE.md).
add_library(jamscale_hard_contacts STATIC contact_solver.cpp factor_cache.cpp active_set_lcp.cpp
                                          gap_restoration.cpp)
target_link_libraries(jamscale_hard_contacts PUBLIC jamscale_sim_core Eigen3::Eigen
                      PRIVATE SuiteSparse::CHOLMOD)
add_subdirectory(tests)
