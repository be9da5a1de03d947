#pragma once
// Small scenes and helpers for the runner's robustness tests (runner_robustness_test.cpp,
// runner_io_test.cpp, runner_kill_test.cpp): a 2D overdamped-soft flow of N = 64 at p/k = 1e-2,
// whose steps are large, so that a run of a strain of 1 takes a fraction of a second.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "jamscale/test_support.hpp"

namespace jamscale::testing {

inline std::filesystem::path write_small_scene(const std::filesystem::path& dir,
                                               const std::string& name, double strain,
                                               double checkpoint_every) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / (name + ".toml");
  std::ofstream(p) << "name = \"" << name << "\"\n[system]\nparticles = 64\nseed = 5\n"
                   << "[model]\nengine = \"overdamped-soft\"\n"
                   << "[drive]\ncontrol = \"pressure\"\npressure = 1e-2\nviscous_number = 2e-2\n"
                   << "strain = " << strain << "\ntransient = 0.1\n"
                   << "[measure]\nevery = 0.01\nsnapshot_every = 0.5\n"
                   << "observables = [\"stress\", \"coordination\", \"lever\", "
                      "\"velocity_decorrelation_strain\"]\n"
                   << "[numerics]\ncheckpoint_every = " << checkpoint_every << "\n";
  return p;
}

/// Runs argv (argv[0] a path) in a child with stderr to `err`, after `setup` ran in the child
/// (a resource limit, a signal disposition); returns the exit code, or 128 + signal.
template <class Setup>
int run_child(const std::vector<std::string>& argv, const std::filesystem::path& err,
              const Setup& setup) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* e = std::freopen(err.c_str(), "w", stderr);  // before setup: it may drop privileges
    (void)e;
    setup();
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Whether no file of `dir` (recursively) is a temporary of write_atomic (".NAME.tmp.PID").
inline bool no_temporaries(const std::filesystem::path& dir) {
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir)) {
    if (f.path().filename().string().find(".tmp.") != std::string::npos) return false;
  }
  return true;
}

}  // namespace jamscale::testing
