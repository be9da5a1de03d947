// The event predictor against a brute-force scan over all pairs: the first landing within a step
// of the accuracy rule, found over the pairs near contact only (as the engine does where the
// pattern window holds the landing reach), is the one a scan over every pair finds.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "hard_contacts/event_predictor.hpp"
#include "jamscale/sim/particles.hpp"

namespace sim = jamscale::sim;

namespace {

struct Brute {
  double dt;
  bool closing;
  sim::Pair pair;
};

// Every pair of the box, minimum image, the landing rule written out again.
template <int D>
Brute brute_force(const sim::VecArray<D>& x, const std::vector<double>& d, const sim::LeesEdwardsBox<D>& box,
                  const sim::VecArray<D>& u, double rate, double dil, double contact_gap, double bound) {
  Brute b{bound, false, {}};
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < x.size(); ++j) {
      const sim::Vec<D> r = box.minimum_image(x[j] - x[i]);
      const double h = r.norm() - 0.5 * (d[i] + d[j]);
      if (h < contact_gap) continue;
      const sim::Vec<D> n = r.normalized();
      const double hdot = n.dot(u[j] - u[i]) + rate * n[sim::kFlow] * r[sim::kGradient] + dil * r.norm();
      if (hdot >= 0.0) continue;
      const double t = (h - 0.5 * contact_gap) / -hdot;
      if (t < b.dt) b = {t, true, {i, j}};
    }
  }
  return b;
}

template <int D>
bool check(std::uint64_t seed, double dilation_rate) {
  std::mt19937_64 rng(seed);
  const auto d = sim::make_diameters(300, sim::Dispersity::kBidisperse, 1.4, seed);
  auto box = sim::box_for_packing_fraction<D>(d, 0.5);
  box.set_strain(0.2);
  const auto p = sim::random_particles<D>(d, box, 1.0, seed);
  const double rate = 1.0, contact_gap = 1e-6, step = 3e-3, skin = 0.3, cutoff = 1.4, d_small = 1.0;
  std::normal_distribution<double> g;
  sim::VecArray<D> u(d.size());
  double umax = 0.0;
  for (auto& v : u) {
    for (int a = 0; a < D; ++a) v[a] = 0.5 * g(rng);
    umax = std::max(umax, v.norm());
  }
  // The accuracy rule's step, and the pairs within the reach of contact (plus half the gap).
  const double dt = step * d_small / (umax + rate * cutoff + std::abs(dilation_rate) * cutoff);
  const double reach = sim::landing_reach(step, d_small, cutoff, skin) + 0.5 * contact_gap;
  std::vector<sim::Pair> near;
  for (const auto& q : sim::brute_force_pairs<D>(p.position, box, cutoff + skin)) {
    const double h = box.minimum_image(p.position[q.j] - p.position[q.i]).norm() - 0.5 * (d[q.i] + d[q.j]);
    if (h < reach) near.push_back(q);
  }
  const double dil = dilation_rate / D;
  const sim::Landing got = sim::first_closing<D>(near, p.position, d, box, u, rate, dil, contact_gap, dt);
  const Brute want = brute_force<D>(p.position, d, box, u, rate, dil, contact_gap, dt);
  BOOST_TEST(got.closing == want.closing);
  BOOST_TEST(got.dt == want.dt);
  if (want.closing) BOOST_TEST((got.pair == want.pair));
  // Over every pair, without a bound: the same first closing as the scan.
  const auto all = sim::brute_force_pairs<D>(p.position, box, cutoff + skin);
  const double inf = std::numeric_limits<double>::infinity();
  const sim::Landing first = sim::first_closing<D>(all, p.position, d, box, u, rate, dil, contact_gap, inf);
  const Brute first_want = brute_force<D>(p.position, d, box, u, rate, dil, contact_gap, inf);
  BOOST_REQUIRE(first_want.closing);
  BOOST_TEST((first.pair == first_want.pair));
  BOOST_TEST(first.dt == first_want.dt);
  return want.closing;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(event_predictor)

BOOST_AUTO_TEST_CASE(the_first_landing_is_the_one_a_scan_over_every_pair_finds) {
  int closings = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    closings += check<2>(seed, 0.0);
    closings += check<2>(seed, seed % 2 ? 0.3 : -0.3);
    closings += check<3>(seed, 0.0);
  }
  BOOST_TEST_MESSAGE(closings << " of 18 states land a pair within the step");
  BOOST_TEST(closings >= 3);  // the comparison covers landings, not only steps without one
}

BOOST_AUTO_TEST_CASE(a_pair_closing_head_on_lands_at_half_the_contact_gap) {
  // Two unit disks at gap 0.01 closing at ḣ = −2 (U = ±1 along the line, no shear): t = (0.01 −
  // 5e-7)/2.
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  const sim::VecArray<2> x{sim::Vec<2>(4, 5), sim::Vec<2>(5.01, 5)};
  const sim::VecArray<2> u{sim::Vec<2>(1, 0), sim::Vec<2>(-1, 0)};
  const sim::Landing l = sim::first_closing<2>({{0, 1}}, x, {1.0, 1.0}, box, u, 0.0, 0.0, 1e-6, 1.0);
  BOOST_TEST(l.closing);
  BOOST_TEST(l.dt == (0.01 - 5e-7) / 2, boost::test_tools::tolerance(1e-12));
  // The bound wins when it is shorter.
  BOOST_TEST(!sim::first_closing<2>({{0, 1}}, x, {1.0, 1.0}, box, u, 0.0, 0.0, 1e-6, 1e-3).closing);
}

BOOST_AUTO_TEST_SUITE_END()
