#include "jamscale/analysis/bootstrap.hpp"

#include <cmath>
#include <numeric>
#include <string>

#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis {
namespace {

// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state, a Weyl sequence and a bijective mixer.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform on {0, …, n−1} without modulo bias: reject draws from the incomplete last range.
  std::size_t below(std::size_t n) {
    const std::uint64_t bound = static_cast<std::uint64_t>(n);
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % bound;
    std::uint64_t r;
    do r = next();
    while (r >= limit);
    return static_cast<std::size_t>(r % bound);
  }

 private:
  std::uint64_t state_;
};

// Running mean and variance (Welford), one per component of the statistic.
struct Moments {
  std::vector<double> mean, m2;
  std::size_t count = 0;
  explicit Moments(std::size_t k) : mean(k, 0.0), m2(k, 0.0) {}
  void add(const std::vector<double>& v) {
    ++count;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double d = v[i] - mean[i];
      mean[i] += d / static_cast<double>(count);
      m2[i] += d * (v[i] - mean[i]);
    }
  }
  std::vector<double> std() const {
    std::vector<double> s(m2.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::sqrt(m2[i] / double(count - 1));
    return s;
  }
};

std::vector<double> evaluate_original(std::size_t units, const BootstrapStatistic& statistic) {
  std::vector<std::size_t> identity(units);
  std::iota(identity.begin(), identity.end(), std::size_t{0});
  std::vector<double> estimate;
  try {
    estimate = statistic(identity);
  } catch (const AnalysisError& e) {
    throw AnalysisError(std::string("bootstrap: the statistic fails on the original sample: ") +
                        e.what());
  }
  if (estimate.empty()) throw AnalysisError("bootstrap: the statistic returned no value");
  return estimate;
}

}  // namespace

BootstrapResult bootstrap(std::size_t units, const BootstrapStatistic& statistic,
                          const BootstrapOptions& options) {
  if (units < 2) {
    throw AnalysisError("bootstrap: " + std::to_string(units) + " units, needs at least 2");
  }
  if (options.resamples < 2) {
    throw AnalysisError("bootstrap: " + std::to_string(options.resamples) +
                        " resamples, needs at least 2");
  }
  BootstrapResult r;
  r.estimate = evaluate_original(units, statistic);
  r.resamples = options.resamples;
  Moments moments(r.estimate.size());
  SplitMix64 rng(options.seed);
  std::vector<std::size_t> indices(units);
  for (std::size_t b = 0; b < options.resamples; ++b) {
    for (auto& i : indices) i = rng.below(units);
    std::vector<double> value;
    try {
      value = statistic(indices);
    } catch (const AnalysisError&) {
      ++r.failed;
      continue;
    }
    if (value.size() != r.estimate.size()) {
      throw AnalysisError("bootstrap: the statistic returned " + std::to_string(value.size()) +
                          " values on resample " + std::to_string(b) + ", " +
                          std::to_string(r.estimate.size()) + " on the original sample");
    }
    moments.add(value);
  }
  if (moments.count < 2) {
    throw AnalysisError("bootstrap: only " + std::to_string(moments.count) + " of " +
                        std::to_string(options.resamples) +
                        " resamples gave a value (the others were degenerate)");
  }
  r.mean = moments.mean;
  r.std = moments.std();
  return r;
}

std::vector<double> resample(std::span<const double> values, std::span<const std::size_t> indices) {
  std::vector<double> out(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) out[i] = values[indices[i]];
  return out;
}

}  // namespace jamscale::analysis
