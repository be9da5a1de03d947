// Times the self-stress space by SuiteSparseQR on 2D random networks (all pairs within a
// cutoff r_c of random points at unit density, z ≈ π r_c² before rattler removal; rattlers
// removed):
//   force_network_bench [--cutoff r_c] [N ...]   (default r_c = 1.26, N = 256 1024 4096)
// or, with --packing, on bidisperse soft packings bisected to 1e-4 in φ above jamming by FIRE
// (networks.hpp; their preparation is not timed).
// prints N, N′, N_c, rank, dim ker Sᵀ, residual and the wall time of the network, of S and of
// the null space (the best of three repetitions).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "force_network/force_network.hpp"
#include "force_network/tests/networks.hpp"

int main(int argc, char** argv) {
  namespace sim = jamscale::sim;
  std::vector<std::size_t> sizes;
  double cutoff = 1.26;
  bool packing = false;
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]) == "--packing") {
      packing = true;
      continue;
    }
    if (std::string(argv[k]) == "--cutoff" && k + 1 < argc) {
      cutoff = std::atof(argv[++k]);
      continue;
    }
    sizes.push_back(std::size_t(std::atol(argv[k])));
  }
  if (sizes.empty()) sizes = {256, 1024, 4096};
  std::printf("%8s %8s %8s %8s %6s %10s %10s %10s\n", "N", "N'", "N_c", "rank", "dim", "residual",
              "build_s", "spqr_s");
  for (std::size_t n : sizes) {
    const auto c = packing ? network_fixtures::packing_near_jamming<2>(n, 1, 1e-4, 1e-13)
                           : network_fixtures::random_network<2>(n, cutoff, 0.0, 1);
    double best_build = 1e300, best_spqr = 1e300;
    sim::SelfStressSpace space;
    sim::ContactNetwork<2> net;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      net = sim::contact_network<2>(c.box, c.position, c.contacts);
      const auto s = sim::equilibrium_matrix<2>(net);
      const auto t1 = std::chrono::steady_clock::now();
      space = sim::self_stress_spqr(s, 2);
      const auto t2 = std::chrono::steady_clock::now();
      best_build = std::min(best_build, std::chrono::duration<double>(t1 - t0).count());
      best_spqr = std::min(best_spqr, std::chrono::duration<double>(t2 - t1).count());
    }
    std::printf("%8zu %8zu %8zu %8ld %6ld %10.2e %10.2e %10.2e\n", n, net.particles, net.contacts(),
                long(space.rank), long(space.dimension()), space.residual, best_build, best_spqr);
  }
  return 0;
}
