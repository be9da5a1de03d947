// Calibration of ratio_of_means (estimators.hpp) on pairs of series whose delta-method error is
// known: a = μa + x1, b = μb + c x1 + s x2 with x1, x2 independent unit-variance iid or AR(1)
// series (the pairs of estimators_test.cpp). For each case, the distribution over seed pairs of
// error/analytic and of the naive (block 1) jackknife's, and the fraction flagged converged. The
// bands of estimators_test come from this program (default: 200 seed pairs; first argument
// overrides).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "jamscale/analysis/estimators.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const struct {
    double rho;
    std::size_t n;
    double mu_a, mu_b, c, s;
  } cases[] = {{0.0, 65536, 2, 4, 0.5, 1},
               {0.9, 131072, 3, 5, 0.6, 0.8},
               {0.9, 8192, 3, 5, 0.6, 0.8},
               {0.99, 131072, 3, 5, 0.6, 0.8}};
  std::printf(
      "rho\tn\tseeds\tratio_mean\tratio_sd\tratio_q005\tratio_q995\tnaive_mean\tconverged\n");
  for (const auto& k : cases) {
    const double factor = 1 / (k.mu_b * k.mu_b) - 2 * k.c * k.mu_a / std::pow(k.mu_b, 3) +
                          (k.c * k.c + k.s * k.s) * k.mu_a * k.mu_a / std::pow(k.mu_b, 4);
    const double analytic = syn::ar1_error_of_mean(k.rho, k.n) * std::sqrt(factor);
    std::vector<double> ratio;
    double naive = 0;
    int converged = 0;
    for (int seed = 0; seed < seeds; ++seed) {
      const auto gen = [&](std::uint64_t sd) {
        return k.rho == 0 ? syn::iid_gaussian(k.n, 0, 1, sd) : syn::ar1(k.n, k.rho, sd);
      };
      const auto x1 = gen(2000 + 2 * seed), x2 = gen(2001 + 2 * seed);
      std::vector<double> a(k.n), b(k.n);
      for (std::size_t i = 0; i < k.n; ++i) {
        a[i] = k.mu_a + x1[i];
        b[i] = k.mu_b + k.c * x1[i] + k.s * x2[i];
      }
      const auto r = an::ratio_of_means(a, b);
      ratio.push_back(r.error / analytic);
      naive += an::ratio_jackknife_error(a, b, 1) / analytic / seeds;
      converged += r.converged;
    }
    double mean = 0, m2 = 0;
    for (double r : ratio) mean += r / seeds;
    for (double r : ratio) m2 += (r - mean) * (r - mean) / (seeds - 1);
    std::sort(ratio.begin(), ratio.end());
    const auto q = [&](double p) { return ratio[std::size_t(p * (seeds - 1))]; };
    std::printf("%g\t%zu\t%d\t%.4f\t%.4f\t%.4f\t%.4f\t%.4f\t%d/%d\n", k.rho, k.n, seeds, mean,
                std::sqrt(m2), q(0.005), q(0.995), naive, converged, seeds);
  }
}
