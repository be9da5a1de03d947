// Calibration of the blocking plateau rule (blocking.hpp) on AR(1) series of known error of the
// mean: for each (ρ, n), the distribution over seeds of error/analytic, of the chosen level, and
// the fraction flagged converged. The numbers quoted in blocking.hpp and README.md come from this
// program (default: 200 seeds; first argument overrides).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "jamscale/analysis/blocking.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const struct {
    double rho;
    std::size_t n;
  } cases[] = {{0.0, 1000},  {0.0, 65536},  {0.5, 65536},   {0.9, 4096},
               {0.9, 65536}, {0.9, 131072}, {0.99, 131072}, {0.999, 1000}};
  std::printf(
      "rho\tn\tseeds\tratio_mean\tratio_sd\tratio_q005\tratio_q995\tmean_level\tconverged\n");
  for (const auto& c : cases) {
    std::vector<double> ratio;
    double level = 0;
    int converged = 0;
    for (int s = 0; s < seeds; ++s) {
      const auto x =
          c.rho == 0 ? syn::iid_gaussian(c.n, 0, 1, 1000 + s) : syn::ar1(c.n, c.rho, 1000 + s);
      const auto e = an::block_average(x);
      ratio.push_back(e.error / syn::ar1_error_of_mean(c.rho, c.n));
      level += e.level;
      converged += e.converged;
    }
    double mean = 0, m2 = 0;
    for (double r : ratio) mean += r / seeds;
    for (double r : ratio) m2 += (r - mean) * (r - mean) / (seeds - 1);
    std::sort(ratio.begin(), ratio.end());
    const auto q = [&](double p) { return ratio[std::size_t(p * (seeds - 1))]; };
    std::printf("%g\t%zu\t%d\t%.4f\t%.4f\t%.4f\t%.4f\t%.2f\t%d/%d\n", c.rho, c.n, seeds, mean,
                std::sqrt(m2), q(0.005), q(0.995), level / seeds, converged, seeds);
  }
}
