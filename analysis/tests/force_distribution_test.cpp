// The small-force exponent of a cumulative force distribution: θ recovered from seeded samples of
// distributions with a known small-x power law, a gap reported as no power law, too little data
// refused.
#include "jamscale/analysis/force_distribution.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numeric>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

namespace {

/// `packings` packings of `contacts` forces each, x = y/⟨y⟩_packing (the caller's normalization)
/// with y = shift + w and w Weibull of shape 1 + θ: C(w) = 1 − exp(−w^{1+θ}), so P(w) ∼ w^θ at
/// small w (an x^θ e^{−x}-like law whose cumulative bends by ≈ 5 % at C = 0.1). Drawn by
/// inverting the cumulative on the portable uniform of synthetic.hpp.
std::vector<std::vector<double>> weibull_packings(double theta, double shift, std::size_t packings,
                                                  std::size_t contacts, std::uint64_t seed) {
  syn::Gaussian g(seed);
  std::vector<std::vector<double>> out(packings);
  for (auto& p : out) {
    for (std::size_t c = 0; c < contacts; ++c) {
      const double u = 1.0 - g.uniform();  // (0, 1]
      p.push_back(shift + std::pow(-std::log(u), 1.0 / (1.0 + theta)));
    }
    const double mean = std::accumulate(p.begin(), p.end(), 0.0) / double(p.size());
    for (double& x : p) x /= mean;
  }
  return out;
}

// 20 packings of 500 contacts of one class.
constexpr std::size_t kPackings = 20, kContacts = 500;
// The stochastic rule: the true θ within 3σ of the estimate (σ = bootstrap ⊕ window systematic),
// one failure in ~400 seeds; the seeds are fixed, so the test is deterministic.
constexpr double kSigmas = 3.0;
// And σ must be small enough for the check to mean something: 10 000 forces put ~1000 in the
// window, a bootstrap σ of a few hundredths; 0.1 would not tell θe = 0.44 from 0.34.
constexpr double kLargestSigma = 0.1;

void check_recovers(double theta, std::uint64_t seed) {
  const auto data = weibull_packings(theta, 0.0, kPackings, kContacts, seed);
  const an::SmallForceExponent r = an::small_force_exponent(data);
  BOOST_TEST_MESSAGE("theta " << theta << " seed " << seed << ": " << r.theta << " ± " << r.sigma
                              << " (bootstrap " << r.sigma_bootstrap << ", window "
                              << r.sigma_window << "), window [" << r.x_lo << ", " << r.x_hi
                              << "], " << r.in_window << " forces, drift " << r.theta_lower_half
                              << " / " << r.theta_upper_half);
  BOOST_TEST((r.verdict == an::SmallForceVerdict::kPowerLaw), r.reason);
  BOOST_TEST(std::abs(r.theta - theta) <= kSigmas * r.sigma,
             "stochastic (3 sigma): theta " << r.theta << " ± " << r.sigma << ", true " << theta);
  BOOST_TEST(r.sigma <= kLargestSigma);
  BOOST_TEST(r.packings == kPackings);
  BOOST_TEST(r.contacts == kPackings * kContacts);
  BOOST_TEST(r.failed == 0u);
  BOOST_TEST(r.local.size() == an::SmallForceOptions{}.slope_points);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(force_distribution)

BOOST_AUTO_TEST_CASE(theta_0_44_is_recovered_within_its_error) {
  for (std::uint64_t seed : {1, 2, 3}) check_recovers(0.44, seed);
}

BOOST_AUTO_TEST_CASE(theta_0_17_is_recovered_within_its_error) {
  for (std::uint64_t seed : {4, 5, 6}) check_recovers(0.17, seed);
}

BOOST_AUTO_TEST_CASE(exponents_0_44_and_0_17_are_told_apart) {
  // The two classes' exponents of the paper: their difference must exceed 3σ of the errors
  // combined. 40 packings of 500 (20 000 forces per class): at 20, σ ≈ 0.07 each, 3σ combined
  // is 0.3, about the difference itself.
  const auto e = an::small_force_exponent(weibull_packings(0.44, 0.0, 2 * kPackings, kContacts, 7));
  const auto l = an::small_force_exponent(weibull_packings(0.17, 0.0, 2 * kPackings, kContacts, 8));
  BOOST_TEST(e.theta - l.theta > kSigmas * std::hypot(e.sigma, l.sigma));
}

BOOST_AUTO_TEST_CASE(local_slope_inside_the_window_is_the_fitted_exponent) {
  const auto data = weibull_packings(0.44, 0.0, kPackings, kContacts, 9);
  const auto r = an::small_force_exponent(data);
  for (const auto& s : r.local) {
    if (s.x * std::sqrt(2.0) > r.x_hi) continue;  // the bins reaching past x_hi bend down
    BOOST_TEST(
        std::abs(s.theta - 0.44) <= kSigmas * std::hypot(s.sigma, r.sigma_window),
        "stochastic (3 sigma): local theta " << s.theta << " ± " << s.sigma << " at " << s.x);
  }
}

BOOST_AUTO_TEST_CASE(a_small_sample_of_a_weak_exponent_is_still_a_power_law) {
  // 8 packings of 110 forces (a localized class of small packings): the window holds ~70 forces
  // and spans only a factor ≈ 3.5 in x, yet it is a power law, recovered within its error.
  const auto data = weibull_packings(0.17, 0.0, 8, 110, 16);
  const auto r = an::small_force_exponent(data);
  BOOST_TEST((r.verdict == an::SmallForceVerdict::kPowerLaw), r.reason);
  BOOST_TEST(std::abs(r.theta - 0.17) <= kSigmas * r.sigma,
             "stochastic (3 sigma): theta " << r.theta << " ± " << r.sigma);
}

BOOST_AUTO_TEST_CASE(a_gap_at_small_force_is_reported_as_no_power_law) {
  // Forces ≥ 0.3 (before normalization): the cumulative starts at a finite force, no power law.
  const auto data = weibull_packings(0.44, 0.3, kPackings, kContacts, 10);
  const auto r = an::small_force_exponent(data);
  BOOST_TEST_MESSAGE("gap: theta " << r.theta << ", window [" << r.x_lo << ", " << r.x_hi
                                   << "]: " << r.reason);
  BOOST_TEST((r.verdict == an::SmallForceVerdict::kNoPowerLaw));
  BOOST_TEST(!r.reason.empty());
}

BOOST_AUTO_TEST_CASE(a_bend_inside_the_window_is_reported_as_no_power_law) {
  // A broken power law: C = x (θ = 0) up to C = 0.01, then C ∝ x³ (θ = 2) up to C = 1. The window
  // (C from 0.002 to 0.1) spans a factor ≈ 11 in x, wide enough, but its halves disagree by ≈ 2.
  syn::Gaussian g(15);
  std::vector<std::vector<double>> data(kPackings);
  for (auto& p : data) {
    for (std::size_t c = 0; c < kContacts; ++c) {
      const double u = 1.0 - g.uniform();
      p.push_back(u < 0.01 ? u : 0.01 * std::cbrt(u / 0.01));
    }
  }
  const auto r = an::small_force_exponent(data);
  BOOST_TEST_MESSAGE("bend: " << r.theta_lower_half << " / " << r.theta_upper_half << ": "
                              << r.reason);
  BOOST_TEST((r.verdict == an::SmallForceVerdict::kNoPowerLaw));
  BOOST_TEST(r.reason.find("drifts") != std::string::npos, r.reason);
}

BOOST_AUTO_TEST_CASE(too_few_contacts_are_refused_with_a_message) {
  const auto small = weibull_packings(0.44, 0.0, 5, 8, 11);  // 40 forces: under 50 in the window
  const std::string m = syn::message_of([&] { an::small_force_exponent(small); });
  BOOST_TEST(m.find("needed") != std::string::npos, m);
  // A large sample whose window is too thin is refused too (1000 forces: 100 in the window).
  an::SmallForceOptions strict;
  strict.min_in_window = 200;
  const auto thin = weibull_packings(0.44, 0.0, 5, 200, 12);
  const std::string t = syn::message_of([&] { an::small_force_exponent(thin, strict); });
  BOOST_TEST(t.find("in the window") != std::string::npos, t);
}

BOOST_AUTO_TEST_CASE(too_few_packings_and_bad_forces_are_refused) {
  const auto two = weibull_packings(0.44, 0.0, 2, 500, 13);
  BOOST_TEST(syn::message_of([&] { an::small_force_exponent(two); }).find("packings") !=
             std::string::npos);
  auto bad = weibull_packings(0.44, 0.0, 5, 100, 14);
  bad[3][7] = -1.0;
  BOOST_TEST(syn::message_of([&] { an::small_force_exponent(bad); }).find("packing 3") !=
             std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
