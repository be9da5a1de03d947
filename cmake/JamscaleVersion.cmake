# Provides the target jamscale::version: a tiny library with jamscale::version_string() and
# jamscale::git_commit(). The commit is read at build time (not configure time), so it follows
# new commits without re-running CMake; the generated file is only rewritten when it changes.
set(_jv_dir "${CMAKE_BINARY_DIR}/generated")
file(MAKE_DIRECTORY "${_jv_dir}/jamscale")
file(WRITE "${_jv_dir}/jamscale/version.hpp"
"#pragma once
#include <string_view>
namespace jamscale {
/// The project version from CMakeLists.txt, e.g. \"0.1.0\".
std::string_view version_string();
/// The git commit the binary was built from (\"unknown\" outside a git checkout; \"+dirty\" appended
/// when the work tree had uncommitted changes at build time).
std::string_view git_commit();
}  // namespace jamscale
")
add_custom_target(jamscale_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${_jv_dir}/git_commit.cpp
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_LIST_DIR}/WriteGitCommit.cmake
  BYPRODUCTS ${_jv_dir}/git_commit.cpp
  COMMENT "Reading git commit")
add_library(jamscale_version STATIC ${_jv_dir}/git_commit.cpp)
add_dependencies(jamscale_version jamscale_git_commit)
target_include_directories(jamscale_version PUBLIC ${_jv_dir})
add_library(jamscale::version ALIAS jamscale_version)
