#pragma once
// Seeded synthetic data for the analysis tests. std::mt19937_64 is specified bit for bit by the
// standard and the Gaussian is our own Box–Muller (std::normal_distribution is not specified), so
// every stochastic test sees the same numbers on every platform.

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analysis::testing {

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  /// One N(0, 1) number.
  double operator()() {
    if (spare_) {
      spare_ = false;
      return second_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    second_ = r * std::sin(2.0 * std::numbers::pi * u2);
    spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// Uniform on [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
  bool spare_ = false;
  double second_ = 0;
};

/// n iid N(mean, sigma²) samples.
inline std::vector<double> iid_gaussian(std::size_t n, double mean, double sigma,
                                        std::uint64_t seed) {
  Gaussian g(seed);
  std::vector<double> x(n);
  for (auto& v : x) v = mean + sigma * g();
  return x;
}

/// AR(1): x_{t+1} = ρ x_t + √(1 − ρ²) ε_t, started in the stationary state, so var x = 1,
/// ρ(k) = ρ^k, τ_int = (1 + ρ)/(2(1 − ρ)), and the error of the mean is √((1 + ρ)/((1 − ρ) n)).
inline std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed) {
  Gaussian g(seed);
  std::vector<double> x(n);
  x[0] = g();
  const double kick = std::sqrt(1.0 - rho * rho);
  for (std::size_t t = 1; t < n; ++t) x[t] = rho * x[t - 1] + kick * g();
  return x;
}

/// The analytic 1σ error of the mean of n samples of the unit-variance AR(1) above.
inline double ar1_error_of_mean(double rho, std::size_t n) {
  return std::sqrt((1.0 + rho) / ((1.0 - rho) * static_cast<double>(n)));
}

/// The points of a fit: x, y and the 1σ errors of y.
struct Series {
  std::vector<double> x, y, sigma;
  FitData data() const { return {x, y, sigma}; }
};

/// y = A (x_c − x)^b on x uniform in [x0, x1] below x_c (a viscosity divergence when b < 0),
/// 1σ relative error `rel`, Gaussian noise of that size when seed ≠ 0.
inline Series divergence(double a, double b, double x_c, double x0, double x1, int points,
                         double rel, std::uint64_t seed) {
  Series s;
  Gaussian g(seed);
  for (int i = 0; i < points; ++i) {
    const double x = x0 + (x1 - x0) * i / (points - 1);
    const double y = a * std::pow(x_c - x, b);
    s.x.push_back(x);
    s.y.push_back(seed ? y * (1 + rel * g()) : y);
    s.sigma.push_back(rel * y);
  }
  return s;
}

/// The message of the AnalysisError that `f` throws, or "(no exception)".
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const AnalysisError& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace jamscale::analysis::testing
