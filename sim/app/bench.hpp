#pragma once
/// \file bench.hpp
/// `jamscale-sim bench`: throughput of an engine near jamming (a benchmark, not a test): pair
/// evaluations, integration steps and strain per second of wall time, after a warm-up.

namespace jamscale::simapp {

struct BenchOptions {
  int dimension = 0;   ///< 0: both 2D N = 1024 and 3D N = 1000
  int particles = 0;   ///< 0: 1024 (2D) / 1000 (3D)
  double seconds = 10; ///< timed wall time per case
};

/// Prints one table row per case; returns the exit code.
int run_bench(const BenchOptions& options);

}  // namespace jamscale::simapp
