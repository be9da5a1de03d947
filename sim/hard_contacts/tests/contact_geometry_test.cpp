// Contact geometry and the matrix S: the matrix-free S W Sᵀ, W Sᵀ f and S V against S formed
// densely, for uniform and non-uniform weights, in 2D and 3D; the contact scan against a
// brute-force scan over all pairs.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "hard_contacts/contact_geometry.hpp"
#include "hard_contacts/tests/dense_reference.hpp"
#include "jamscale/sim/particles.hpp"

namespace sim = jamscale::sim;
namespace ref = hard_reference;

namespace {

// Round-off of a few sums of products of unit vectors and weights ≤ 5: 1e-13 relative.
constexpr double kRoundOff = 1e-13;

template <int D>
void check_against_dense(const sim::RelativeWeights& w, std::size_t n, std::mt19937_64& rng) {
  const double drag = 2.5;
  const auto contacts = ref::random_contacts<D>(n, 2 * n, rng);
  const Eigen::MatrixXd s = ref::contact_matrix<D>(contacts, n);
  const Eigen::MatrixXd a = ref::contact_operator<D>(contacts, n, drag, w);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(Eigen::Index(contacts.size()));
  sim::VecArray<D> work(n);
  Eigen::VectorXd out;
  sim::apply_contact_operator<D>(contacts, drag, w, work, x, out);
  BOOST_TEST((out - a * x).norm() <= kRoundOff * (a * x).norm());
  // W Sᵀ f, particle by particle.
  sim::VecArray<D> u;
  sim::particle_response<D>(contacts, drag, w, x, n, u);
  const Eigen::VectorXd wsf = ref::mobility<D>(w, n, drag) * s.transpose() * x;
  for (std::size_t q = 0; q < n; ++q) {
    BOOST_TEST((u[q] - wsf.segment<D>(Eigen::Index(D * q))).norm() <= kRoundOff * wsf.norm(), "particle " << q);
  }
  // (S V)_c contact by contact.
  sim::VecArray<D> v(n);
  Eigen::VectorXd vf(Eigen::Index(D * n));
  for (std::size_t q = 0; q < n; ++q) {
    v[q] = ref::random_unit<D>(rng);
    vf.segment<D>(Eigen::Index(D * q)) = v[q];
  }
  const Eigen::VectorXd sv = s * vf;
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    BOOST_TEST(std::abs(sim::contact_rate<D>(contacts[c].normal, v, contacts[c].i, contacts[c].j) -
                        sv[Eigen::Index(c)]) <= kRoundOff * 4);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contact_geometry)

BOOST_AUTO_TEST_CASE(the_contact_operator_equals_s_w_s_transpose_formed_densely) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    check_against_dense<2>({}, 12, rng);
    check_against_dense<3>({}, 12, rng);
    check_against_dense<2>(ref::random_weights(12, rng), 12, rng);
    check_against_dense<3>(ref::random_weights(12, rng), 12, rng);
  }
}

BOOST_AUTO_TEST_CASE(two_touching_disks_push_apart_in_inverse_proportion_to_their_mass) {
  // One contact along x between disks 0 and 1 carrying f = 1: U_1 = w_1 n f, U_0 = −w_0 n f, and
  // S W Sᵀ = w_0 + w_1 (with w = ω/ξ: masses 1 and 3 give ω = 1 and 1/3).
  const std::vector<sim::SolverContact<2>> c{{0, 1, sim::Vec<2>(1, 0)}};
  const sim::RelativeWeights w{1.0, 1.0 / 3.0};
  const double drag = 1.0;
  sim::VecArray<2> u, work(2);
  Eigen::VectorXd f(1), out;
  f << 1.0;
  sim::particle_response<2>(c, drag, w, f, 2, u);
  BOOST_TEST(u[1][0] == 1.0 / 3.0);
  BOOST_TEST(u[0][0] == -1.0);
  sim::apply_contact_operator<2>(c, drag, w, work, f, out);
  BOOST_TEST(out[0] == 4.0 / 3.0, boost::test_tools::tolerance(kRoundOff));
}

template <int D>
void scan_matches_brute_force(std::uint64_t seed) {
  // Random positions (overlaps allowed): the touching pairs (gap < contact_gap), their gaps and
  // branch vectors, and the pairs within the window, as a scan over every pair finds them. A
  // wide contact gap makes the touching list long.
  const auto d = sim::make_diameters(200, sim::Dispersity::kBidisperse, 1.4, seed);
  auto box = sim::box_for_packing_fraction<D>(d, 0.5);
  box.set_strain(0.3);  // across the sheared boundary too
  const auto p = sim::random_particles<D>(d, box, 1.0, seed);
  const double contact_gap = 0.02, window = 0.05;
  sim::NeighborList<D> list(1.4, 0.3);
  list.build(p.position, box);
  sim::ContactGeometry<D> g;
  std::vector<sim::Pair> near;
  sim::scan_contacts<D>(list.pairs(), p.position, d, box, window, contact_gap, g, near);
  std::vector<sim::Pair> touching, within;
  std::vector<double> gap;
  double min_gap = std::numeric_limits<double>::infinity();
  for (const sim::Pair& q : sim::brute_force_pairs<D>(p.position, box, 1.4 + window)) {
    const sim::Vec<D> r = box.minimum_image(p.position[q.j] - p.position[q.i]);
    const double h = r.norm() - 0.5 * (d[q.i] + d[q.j]);
    if (h >= window) continue;
    min_gap = std::min(min_gap, h);
    within.push_back(q);
    if (h < contact_gap) {
      touching.push_back(q);
      gap.push_back(h);
    }
  }
  std::sort(within.begin(), within.end());
  BOOST_REQUIRE(touching.size() > 10u);
  BOOST_TEST((g.touching == touching));
  BOOST_TEST((near == within));
  BOOST_TEST(g.min_gap == min_gap);
  for (std::size_t t = 0; t < touching.size() && t < g.gap.size(); ++t) {
    BOOST_TEST(g.gap[t] == gap[t]);
    const auto& q = touching[t];
    BOOST_TEST((g.r[t] - box.minimum_image(p.position[q.j] - p.position[q.i])).norm() == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(the_contact_scan_finds_what_a_scan_over_every_pair_finds) {
  scan_matches_brute_force<2>(5);
  scan_matches_brute_force<3>(6);
}

BOOST_AUTO_TEST_SUITE_END()
