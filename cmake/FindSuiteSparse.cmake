# FindSuiteSparse: CHOLMOD and SPQR as Debian 12 ships them (libsuitesparse-dev 5.12), which has no
# CMake config and no pkg-config file. Headers live in /usr/include/suitesparse/.
#
#   find_package(SuiteSparse REQUIRED COMPONENTS CHOLMOD SPQR)
#
# Imported targets: SuiteSparse::config, SuiteSparse::CHOLMOD, SuiteSparse::SPQR (SPQR links CHOLMOD).
# Result variables: SuiteSparse_FOUND, SuiteSparse_<C>_FOUND, SuiteSparse_INCLUDE_DIR.
include(FindPackageHandleStandardArgs)

find_path(SuiteSparse_INCLUDE_DIR NAMES cholmod.h SuiteSparse_config.h
          PATH_SUFFIXES suitesparse)
find_library(SuiteSparse_config_LIBRARY NAMES suitesparseconfig)

if(SuiteSparse_INCLUDE_DIR AND SuiteSparse_config_LIBRARY AND NOT TARGET SuiteSparse::config)
  add_library(SuiteSparse::config UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::config PROPERTIES
    IMPORTED_LOCATION "${SuiteSparse_config_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}")
endif()

set(_ss_CHOLMOD_header cholmod.h)
set(_ss_CHOLMOD_lib cholmod)
set(_ss_CHOLMOD_deps SuiteSparse::config)
set(_ss_SPQR_header SuiteSparseQR.hpp)
set(_ss_SPQR_lib spqr)
set(_ss_SPQR_deps SuiteSparse::CHOLMOD)

foreach(_c IN LISTS SuiteSparse_FIND_COMPONENTS)
  if(NOT DEFINED _ss_${_c}_lib)
    message(FATAL_ERROR "FindSuiteSparse: unknown component '${_c}' (known: CHOLMOD, SPQR)")
  endif()
  find_library(SuiteSparse_${_c}_LIBRARY NAMES ${_ss_${_c}_lib})
  find_file(SuiteSparse_${_c}_HEADER NAMES ${_ss_${_c}_header} PATHS "${SuiteSparse_INCLUDE_DIR}"
            NO_DEFAULT_PATH)
  if(SuiteSparse_${_c}_LIBRARY AND SuiteSparse_${_c}_HEADER AND TARGET SuiteSparse::config)
    set(SuiteSparse_${_c}_FOUND TRUE)
    if(NOT TARGET SuiteSparse::${_c})
      add_library(SuiteSparse::${_c} UNKNOWN IMPORTED)
      set_target_properties(SuiteSparse::${_c} PROPERTIES
        IMPORTED_LOCATION "${SuiteSparse_${_c}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}"
        INTERFACE_LINK_LIBRARIES "${_ss_${_c}_deps}")
    endif()
  else()
    set(SuiteSparse_${_c}_FOUND FALSE)
  endif()
endforeach()

find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_INCLUDE_DIR SuiteSparse_config_LIBRARY
  HANDLE_COMPONENTS
  REASON_FAILURE_MESSAGE "install the Debian package libsuitesparse-dev")
mark_as_advanced(SuiteSparse_INCLUDE_DIR SuiteSparse_config_LIBRARY)
