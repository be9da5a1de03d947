#pragma once
/// \file test_support.hpp
/// Helpers shared by the tests that run the binaries as a user would (header-only, standard
/// library and POSIX): run a shell command capturing exit code, stdout and stderr; read a file.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace jamscale::testing {

/// The whole content of a file ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Exit code of `sh -c command` (−1 if it did not exit normally, e.g. killed by a signal).
inline int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct CommandResult {
  int exit_code;
  std::string out, err;
};

/// Runs `command` in `directory` (created if missing) with stdout and stderr captured.
inline CommandResult run_captured(const std::string& command, const std::filesystem::path& directory) {
  std::filesystem::create_directories(directory);
  const auto out = directory / ("out." + std::to_string(::getpid()));
  const auto err = directory / ("err." + std::to_string(::getpid()));
  const int code = shell("cd '" + directory.string() + "' && " + command + " > '" + out.string() +
                         "' 2> '" + err.string() + "'");
  return {code, slurp(out), slurp(err)};
}

/// Number of newline characters.
inline int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace jamscale::testing
