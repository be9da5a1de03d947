# analysis/: block averaging, fits, bootstrap (consumes arrays and files, never sim/ types). The
# library arrives with the simulation-core issue; for now a test that GSL is found and usable.
add_library(jamscale_analysis_deps INTERFACE)
target_link_libraries(jamscale_analysis_deps INTERFACE GSL::gsl)
jamscale_add_boost_test(NAME analysis_gsl_test SOURCES tests/gsl_test.cpp
                        LIBS jamscale_analysis_deps LABELS unit)
