#pragma once
/// \file bench.hpp
/// `jamscale-sim bench`: throughput of an engine near jamming (a benchmark, not a test): steps,
/// strain per second of wall time and seconds per unit strain after a warm-up, and every engine
/// counter that grew (pair evaluations, factorizations, contact events, ...) per unit strain.

#include <string>

namespace jamscale::simapp {

struct BenchOptions {
  int dimension = 0;   ///< 0: both 2D N = 1024 and 3D N = 1000
  int particles = 0;   ///< 0: 1024 (2D) / 1000 (3D)
  double seconds = 10; ///< timed wall time per case
  std::string engine;  ///< a registered engine; empty: the registry's first
  double viscous_number = 1e-2;
  std::string factor = "auto";  ///< [numerics] factor, for engines that have the key
  double warmup = 0.0;  ///< strain before timing; 0: 0.1 (compressed from φ = 0.8 first)
};

/// Prints one table row per case; returns the exit code.
int run_bench(const BenchOptions& options);

}  // namespace jamscale::simapp
