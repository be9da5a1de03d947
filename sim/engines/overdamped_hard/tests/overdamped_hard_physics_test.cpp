// overdamped-hard, the physics label: the many-body checks that take seconds (the dilute limit
// against the two-body solution) and the factor policy on 3D flows.
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "engines/overdamped_hard/overdamped_hard.hpp"
#include "engines/overdamped_hard/tests/hard_engine_fixtures.hpp"
#include "hard_contacts/contact_solver.hpp"
#include "jamscale/sim/particles.hpp"
#include "minimize/remove_overlaps.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;
using hard_test::params;

BOOST_AUTO_TEST_SUITE(overdamped_hard_physics)

BOOST_AUTO_TEST_CASE(a_dilute_suspension_has_the_stress_of_independent_pair_encounters) {
  // Many bodies in the dilute limit, from the two-body solution above. A partner at the contact
  // angle θ arrives with the flux n ε̇ d² |sin θ cos θ| dθ (compressive quadrants only) and slides at
  // dθ/dγ = −sin²θ until θ = 90°: the steady density of contacts on the circle is uniform,
  // n d²/2 per radian, over the two compressive quadrants. With f = ξ ε̇ d |sin θ cos θ|/2 and
  // S_k = Σ_{i≠j} d_ij^k / Ω² (d_ij = (d_i + d_j)/2, so any mixture):
  //   p = ξ ε̇ S₄/16,  −σ_xy = (π/64) ξ ε̇ S₄,  μ = π/4,
  //   contacts closed per unit strain = Ω S₂/2,  contacts present = (π/4) Ω S₂.
  // Corrections: three-body encounters, O(φ); and, in a periodic box, a pair that has met leaves
  // at |Δy| = d_ij and meets again only if third bodies have moved it, so N φ ≫ 1 is needed
  // (measured at φ = 0.02: stress/prediction 0.83 at N = 256, 0.91–0.97 at N = 1024 for two seeds,
  // 1.01 at N = 4096). Here N = 2048, φ = 0.03 (N φ = 61), 30 strains after 2. Runner runs of
  // this state (step_displacement 1e-3), seeds 1 and 2: σ/pred 0.99 and 0.95, p/pred 1.01 and 0.97 (±0.03 each, blocks of
  // 2 strains), μ 0.772 and 0.771 (±0.005; π/4 − μ = 0.013 is the O(φ) shift, it grows to 0.06 at
  // φ = 0.2), closings/pred 1.04 and 0.98 (±0.03); this test measures p 1.006, σ 0.990, μ 0.772,
  // closings 1.000, contacts 0.989 of the pair values (at the default step, 3e-3). The
  // tolerances are those spreads plus 3σ: 10 % on the magnitudes, 3 % on μ. A wrong force law
  // (f independent of θ gives μ = 2/π), a wrong drag factor or a missed Lees–Edwards image fails
  // them.
  const std::size_t n = 2048;
  const double phi = 0.03, rate = 1.0, xi = 2.0;
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, 1);
  auto box = sim::box_for_packing_fraction<2>(d, phi);
  auto p = sim::random_particles<2>(d, box, 1.0, 1);
  BOOST_REQUIRE(sim::remove_overlaps<2>(p, box, 1e-9) <= 1e-9);
  sim::OverdampedHard<2> e(p, box, params(rate));
  const double omega = box.volume();
  double s2 = 0.0, s4 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double dij2 = 0.25 * (d[i] + d[j]) * (d[i] + d[j]);
      s2 += dij2;
      s4 += dij2 * dij2;
    }
  }
  s2 /= omega * omega;
  s4 /= omega * omega;

  const double transient = 2.0, strain = 30.0, every = 0.02;
  e.advance_to_strain(transient);
  const double closed0 = e.counters().at("contacts_closed");
  double sum_p = 0.0, sum_s = 0.0, sum_c = 0.0;
  const int samples = int(std::lround(strain / every));
  for (int k = 1; k <= samples; ++k) {
    e.advance_to_strain(transient + k * every);
    const auto& s = e.solve_now();
    sum_p += s.pressure;
    sum_s += s.shear_stress;
    sum_c += double(s.active.size());
  }
  const double pressure = sum_p / samples, shear = sum_s / samples, contacts = sum_c / samples;
  const double closings = (e.counters().at("contacts_closed") - closed0) / strain;
  const double p_pair = xi * rate * s4 / 16, shear_pair = std::numbers::pi / 64 * xi * rate * s4;
  const double closings_pair = omega * s2 / 2, contacts_pair = std::numbers::pi / 4 * omega * s2;
  BOOST_TEST_MESSAGE("dilute φ = 0.03: p/pair " << pressure / p_pair << ", σ/pair " << shear / shear_pair
                     << ", μ " << shear / pressure << ", closings/pair " << closings / closings_pair
                     << ", contacts/pair " << contacts / contacts_pair);
  BOOST_TEST(pressure / p_pair == 1.0, tt::tolerance(0.10));
  BOOST_TEST(shear / shear_pair == 1.0, tt::tolerance(0.10));
  BOOST_TEST(shear / pressure == std::numbers::pi / 4, tt::tolerance(0.03));
  BOOST_TEST(closings / closings_pair == 1.0, tt::tolerance(0.10));
  BOOST_TEST(contacts / contacts_pair == 1.0, tt::tolerance(0.10));
}


BOOST_AUTO_TEST_CASE(numerics_factor_auto_reuses_the_factor_where_a_factorization_is_dense) {
  // "auto" preconditions CG with the previous factor where a factorization costs more than 80
  // flops per entry of L (kReuseFlopsPerEntry), and refactors every solve below: its run repeats
  // the "reuse" run of a dense 3D flow (N = 250, φ = 0.62: 103 flops per entry, measured) and the
  // "fresh" run of a sparse one (φ = 0.55: 69) and of 2D, counter for counter.
  using F = sim::OverdampedHardParams::Factor;
  // Counters of a flow from a random state at φ, sheared to `strain` under `policy`.
  auto run = []<int D>(std::size_t n, double phi, std::uint64_t seed, double strain, F policy) {
    const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
    auto box = sim::box_for_packing_fraction<D>(d, phi);
    auto p = sim::random_particles<D>(d, box, 1.0, seed);
    BOOST_REQUIRE(sim::remove_overlaps<D>(p, box, 1e-9) <= 1e-9);
    auto prm = params(1.0);
    prm.factor = policy;
    sim::OverdampedHard<D> e(p, box, prm);
    e.advance_to_strain(strain);
    return e.counters();
  };
  auto run3d = [&](double phi, F policy) { return run.template operator()<3>(250, phi, 11, 0.002, policy); };
  auto run2d = [&](F policy) { return run.template operator()<2>(64, 0.80, 7, 0.02, policy); };
  auto same = [](const std::map<std::string, double>& a, const std::map<std::string, double>& b) {
    for (const char* k : {"steps", "factorizations", "stale_factor_solves", "solves"}) {
      BOOST_TEST_CONTEXT(k) { BOOST_TEST(a.at(k) == b.at(k)); }
    }
  };
  const auto dense = run3d(0.62, F::kAuto);
  BOOST_REQUIRE(dense.at("factor_flops_per_entry") > 80.0);
  const auto dense_fresh = run3d(0.62, F::kFresh);
  same(dense, run3d(0.62, F::kReuse));
  BOOST_TEST(dense.at("factorizations") < 0.5 * dense_fresh.at("factorizations"));
  const auto sparse = run3d(0.55, F::kAuto);
  BOOST_REQUIRE(sparse.at("factor_flops_per_entry") < 80.0);
  same(sparse, run3d(0.55, F::kFresh));
  const auto flat = run2d(F::kAuto);
  BOOST_REQUIRE(flat.at("factor_flops_per_entry") < 80.0);
  same(flat, run2d(F::kFresh));
}


BOOST_AUTO_TEST_CASE(a_dense_3d_factor_gives_the_dense_references_forces) {
  // A 3D state (N = 600, φ = 0.62, relaxed from random positions) whose factor is dense (over 150
  // flops per entry of L, like the 3D N = 1000 flows: cholmod_factorize's numeric factorization
  // and the stale-factor reuse of numerics.factor = "auto"). The engine's contact forces (CHOLMOD)
  // against the dense reference's solve of the same active set, S Sᵀ/ξ f = −g with the affine
  // closing rates g_c = ε̇ n_x r_y: equal to round-off amplified by the conditioning (1e-9 of the
  // largest force allowed, as for the 2D comparison in overdamped_hard_test).
  const std::size_t n = 600;
  const double rate = 1.0;
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, 5);
  auto box = sim::box_for_packing_fraction<3>(d, 0.62);
  auto p = sim::random_particles<3>(d, box, 1.0, 5);
  BOOST_REQUIRE(sim::remove_overlaps<3>(p, box, 1e-9) <= 1e-9);
  const auto prm = params(rate, "cholmod");
  sim::OverdampedHard<3> engine(p, box, prm);
  const auto& a = engine.solve_now();
  BOOST_REQUIRE(engine.counters().at("factor_flops_per_entry") > 150.0);
  BOOST_REQUIRE(a.active.size() > 500u);  // a real network
  std::vector<sim::SolverContact<3>> contacts;
  Eigen::VectorXd b(Eigen::Index(a.active.size()));
  for (std::size_t k = 0; k < a.active.size(); ++k) {
    const sim::Vec<3> nk = a.branch[k].normalized();
    contacts.push_back({a.active[k].i, a.active[k].j, nk});
    b[Eigen::Index(k)] = -rate * nk[0] * a.branch[k][1];
  }
  auto dense = sim::make_contact_solver<3>("dense");
  BOOST_REQUIRE(dense->factor(contacts, n, prm.drag));
  Eigen::VectorXd f;
  dense->solve(b, f);
  double fmax = 0.0, worst = 0.0;
  for (double x : a.force) fmax = std::max(fmax, x);
  for (std::size_t k = 0; k < a.force.size(); ++k) worst = std::max(worst, std::abs(a.force[k] - f[Eigen::Index(k)]));
  BOOST_TEST(worst <= 1e-9 * fmax, "largest difference " << worst << " of forces up to " << fmax);
}

BOOST_AUTO_TEST_SUITE_END()
