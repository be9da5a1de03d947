// The pair loop (pair_loop.hpp): hand-computable two- and three-particle cases, and the sums over
// a neighbour list against a brute-force O(N²) loop written independently, in tilted
// Lees–Edwards boxes, D = 2 and 3, for an elastic and a dissipative law.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/pair_loop.hpp"
#include "jamscale/sim/particles.hpp"
#include "jamscale/sim/rng.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

// Round-off of a few operations on numbers of order one.
constexpr double kRoundOff = 1e-14;

// The oracle: every pair i < j, the image of j nearest to i found by explicit image counts (k
// crossings of the sheared y boundary shift x by k δ and the velocity by k ε̇ L_y), total
// velocities V = u + ε̇ y x̂. Law: f = k δ − γ v_n (γ = 0 for the elastic case).
template <int D>
struct OracleSums {
  sim::VecArray<D> force;
  double virial = 0.0, max_overlap = 0.0;
  std::size_t contacts = 0;
};

template <int D>
OracleSums<D> brute_force_forces(const sim::VecArray<D>& x, const sim::VecArray<D>& u,
                                 const std::vector<double>& diameter,
                                 const sim::LeesEdwardsBox<D>& box, double shear_rate,
                                 double stiffness, double damping) {
  const std::size_t n = x.size();
  OracleSums<D> out;
  out.force.assign(n, sim::Vec<D>::Zero());
  const double ly = box.length(sim::kGradient);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      sim::Vec<D> dr = x[j] - x[i];
      const double k = std::round(dr[sim::kGradient] / ly);
      dr[sim::kGradient] -= k * ly;
      dr[sim::kFlow] -= k * box.offset();
      for (int a = 0; a < D; ++a) {
        if (a != sim::kGradient) dr[a] -= std::round(dr[a] / box.length(a)) * box.length(a);
      }
      const double dist = dr.norm();
      const double contact = 0.5 * (diameter[i] + diameter[j]);
      if (dist >= contact) continue;
      sim::Vec<D> vi = u[i], vj = u[j];
      vi[sim::kFlow] += shear_rate * x[i][sim::kGradient];
      vj[sim::kFlow] += shear_rate * x[j][sim::kGradient] - k * shear_rate * ly;
      const sim::Vec<D> n_ij = dr / dist;
      const double f = stiffness * (contact - dist) - damping * (vj - vi).dot(n_ij);
      out.force[i] -= f * n_ij;
      out.force[j] += f * n_ij;
      out.virial += f * dist;
      out.max_overlap = std::max(out.max_overlap, contact - dist);
      ++out.contacts;
    }
  }
  return out;
}

template <int D>
void check_against_brute_force(double phi, double strain) {
  const std::size_t n = D == 2 ? 200 : 250;
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, 11);
  sim::LeesEdwardsBox<D> box = sim::box_for_packing_fraction<D>(d, phi);
  box.set_strain(strain);
  const sim::Particles<D> p = sim::random_particles<D>(d, box, 1.0, 11);
  sim::VecArray<D> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    sim::CounterRng rng(11, sim::RngStream::kInitialPositions, n + i);
    for (int a = 0; a < D; ++a) u[i][a] = rng.uniform() - 0.5;
  }
  const double shear_rate = 0.7, k = 3.0, gamma = 0.4;
  sim::NeighborList<D> list(1.4, 0.3);
  list.build(p.position, box);
  // Sums of up to ~20 terms of order one per particle, in a different order from the oracle's
  // where the list's order differs: 1e-12 covers the round-off with a factor 10 to spare.
  constexpr double kSumRoundOff = 1e-12;

  const auto elastic = brute_force_forces<D>(p.position, u, d, box, shear_rate, k, 0.0);
  sim::VecArray<D> f(n, sim::Vec<D>::Zero());
  const auto s = sim::accumulate_pair_forces<D>(list.pairs(), p.position, d, box,
                                                sim::HarmonicRepulsion{k}, f);
  BOOST_TEST_REQUIRE(elastic.contacts > n / 2, "D=" << D << ": too few contacts to test");
  std::size_t contacts = 0;
  sim::for_each_overlap<D>(list.pairs(), p.position, d, box,
                           [&](const sim::PairOverlap<D>&) { ++contacts; });
  BOOST_TEST(contacts == elastic.contacts);
  BOOST_TEST(s.virial == elastic.virial, tt::tolerance(kSumRoundOff));
  BOOST_TEST(s.max_overlap == elastic.max_overlap, tt::tolerance(kRoundOff));
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_TEST((f[i] - elastic.force[i]).norm() <= kSumRoundOff, "D=" << D << " i=" << i);
  }

  const auto dissipative = brute_force_forces<D>(p.position, u, d, box, shear_rate, k, gamma);
  sim::VecArray<D> g(n, sim::Vec<D>::Zero());
  const sim::PairVelocities<D> pv{u, shear_rate};
  const auto sd = sim::accumulate_pair_forces<D>(list.pairs(), p.position, d, box,
                                                 sim::LinearSpringDashpot{k, gamma}, pv, g);
  BOOST_TEST(sd.virial == dissipative.virial, tt::tolerance(kSumRoundOff));
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_TEST((g[i] - dissipative.force[i]).norm() <= kSumRoundOff, "D=" << D << " i=" << i);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(pair_loop)

BOOST_AUTO_TEST_CASE(three_disks_in_a_row_by_hand) {
  // Unit disks at x = 0.5, 1.4, 2.2 (y = 5): overlaps 0.1 (0–1) and 0.2 (1–2); 0–2 are 1.7 apart.
  // Harmonic k = 1: F_0 = −0.1 x̂, F_1 = (0.1 − 0.2) x̂ = −0.1 x̂, F_2 = +0.2 x̂;
  // virial Σ f r = 0.1 · 0.9 + 0.2 · 0.8 = 0.25; energy ½(0.01 + 0.04) = 0.025.
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  const sim::VecArray<2> x{sim::Vec<2>(0.5, 5), sim::Vec<2>(1.4, 5), sim::Vec<2>(2.2, 5)};
  const std::vector<double> d{1.0, 1.0, 1.0};
  const std::vector<sim::Pair> pairs{{0, 1}, {0, 2}, {1, 2}};
  sim::VecArray<2> f(3, sim::Vec<2>::Zero());
  const auto s = sim::accumulate_pair_forces<2>(pairs, x, d, box, sim::HarmonicRepulsion{1.0}, f);
  BOOST_TEST(f[0][0] == -0.1, tt::tolerance(kRoundOff));
  BOOST_TEST(f[1][0] == -0.1, tt::tolerance(kRoundOff));
  BOOST_TEST(f[2][0] == 0.2, tt::tolerance(kRoundOff));
  for (int i = 0; i < 3; ++i) BOOST_TEST(f[i][1] == 0.0);
  BOOST_TEST(s.virial == 0.25, tt::tolerance(kRoundOff));
  BOOST_TEST(sim::pair_energy<2>(pairs, x, d, box, sim::HarmonicRepulsion{1.0}) == 0.025,
             tt::tolerance(kRoundOff));
  BOOST_TEST(s.max_overlap == 0.2, tt::tolerance(kRoundOff));
  BOOST_TEST(s.worst_i == 1u);
  BOOST_TEST(s.worst_j == 2u);
}

BOOST_AUTO_TEST_CASE(a_pair_across_the_sheared_boundary_by_hand) {
  // L = 10, strain 0.2: offset δ = 2. Particle 1 at (7.3, 9.6) has its image below the box at
  // (7.3 − 2, 9.6 − 10) = (5.3, −0.4), so from particle 0 at (5, 0.2): r = (0.3, −0.6),
  // |r| = √0.45 = 0.670820, overlap 1 − 0.670820 = 0.329180.
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  box.set_strain(0.2);
  const sim::VecArray<2> x{sim::Vec<2>(5.0, 0.2), sim::Vec<2>(7.3, 9.6)};
  const std::vector<double> d{1.0, 1.0};
  const std::vector<sim::Pair> pairs{{0, 1}};
  // 7.3 − 2 − 5 and 9.6 − 10 − 0.2 in floating point: round-off of numbers of order 10.
  constexpr double kImageRoundOff = 1e-13;
  std::vector<sim::PairOverlap<2>> seen;
  sim::for_each_overlap<2>(pairs, x, d, box, [&](const sim::PairOverlap<2>& c) { seen.push_back(c); });
  BOOST_TEST_REQUIRE(seen.size() == 1u);
  BOOST_TEST(seen[0].branch[0] == 0.3, tt::tolerance(kImageRoundOff));
  BOOST_TEST(seen[0].branch[1] == -0.6, tt::tolerance(kImageRoundOff));
  BOOST_TEST(seen[0].overlap == 1.0 - std::sqrt(0.45), tt::tolerance(kImageRoundOff));
  // At rest relative to the affine flow (u = 0) with ε̇ = 1 the image moves at ε̇ r_y x̂ relative
  // to particle 0: v_n = ε̇ r_y r_x/|r| = −0.18/0.670820 = −0.268328 (approaching).
  const sim::VecArray<2> u(2, sim::Vec<2>::Zero());
  const double vn = sim::normal_velocity<2>(seen[0], sim::PairVelocities<2>{u, 1.0});
  BOOST_TEST(vn == -0.18 / std::sqrt(0.45), tt::tolerance(kImageRoundOff));
}

BOOST_AUTO_TEST_CASE(sums_over_the_neighbour_list_equal_the_brute_force_loop_in_2d) {
  check_against_brute_force<2>(0.8, 0.37);
  check_against_brute_force<2>(0.8, -1.9);  // several box images of shear
}

BOOST_AUTO_TEST_CASE(sums_over_the_neighbour_list_equal_the_brute_force_loop_in_3d) {
  check_against_brute_force<3>(0.6, 0.37);
}

BOOST_AUTO_TEST_SUITE_END()
