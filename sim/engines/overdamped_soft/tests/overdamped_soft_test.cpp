// overdamped-soft: hand-computable cases and invariants.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <sstream>

#include "engines/overdamped_soft/defaults.hpp"
#include "engines/overdamped_soft/overdamped_soft.hpp"
#include "jamscale/sim/barostat.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

template <int D>
sim::Particles<D> two_particles(const sim::Vec<D>& a, const sim::Vec<D>& b) {
  sim::Particles<D> p;
  p.resize(2);
  p.position[0] = a;
  p.position[1] = b;
  return p;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(overdamped_soft)

BOOST_AUTO_TEST_CASE(two_overlapping_disks_relax_exponentially) {
  // Two unit disks at the same height, overlap δ0 = 0.1 along x. Both move with the same affine
  // velocity; their separation obeys dr/dt = 2k(1 − r)/ξ, so δ(t) = δ0 exp(−2kt/ξ).
  const double k = 1.0, xi = 1.0, rate = 1e-3;
  sim::OverdampedSoftParams prm;
  prm.drag = xi;
  prm.stiffness = k;
  prm.shear_rate = rate;
  prm.tolerance = 1e-10;
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  sim::OverdampedSoft<2> e(two_particles<2>(sim::Vec<2>(4.55, 5), sim::Vec<2>(5.45, 5)), box, prm);
  e.advance_to_strain(rate * 1.0);  // t = 1
  const auto s = e.snapshot(sim::kPositions | sim::kContacts);
  const double r = s.box.minimum_image(s.position[1] - s.position[0]).norm();
  // Heun at local tolerance 1e-10 over ~1e3 steps: global error well below 1e-6.
  BOOST_TEST(1.0 - r == 0.1 * std::exp(-2.0 * k / xi), tt::tolerance(1e-5));
  BOOST_TEST(s.time == 1.0, tt::tolerance(1e-12));
  BOOST_TEST(s.strain == rate * 1.0);
}

BOOST_AUTO_TEST_CASE(an_isolated_particle_moves_with_the_affine_flow) {
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 0.5;
  sim::Particles<3> p;
  p.resize(1);
  p.position[0] = sim::Vec<3>(1, 4, 2);
  sim::OverdampedSoft<3> e(p, sim::LeesEdwardsBox<3>(sim::Vec<3>(10, 10, 10)), prm);
  e.advance_to_strain(0.2);  // t = 0.4: x advances by ε̇ y t = 0.5·4·0.4 = 0.8
  const auto s = e.snapshot(sim::kPositions | sim::kVelocities);
  BOOST_TEST(s.position[0][0] == 1.8, tt::tolerance(1e-12));
  BOOST_TEST(s.nonaffine_velocity[0].norm() < 1e-15);
}

BOOST_AUTO_TEST_CASE(stiff_contacts_stay_stable) {
  // k/ξ = 1e6: the step adapts down instead of blowing up; the overlap decays.
  sim::OverdampedSoftParams prm;
  prm.stiffness = 1e6;
  prm.shear_rate = 1e-3;
  prm.tolerance = 1e-8;
  sim::OverdampedSoft<2> e(two_particles<2>(sim::Vec<2>(4.5, 5), sim::Vec<2>(5.45, 5)),
                           sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10)), prm);
  e.advance_to_strain(1e-6);  // t = 1e-3 = 1000 relaxation times ξ/k
  BOOST_TEST(e.snapshot(0).max_overlap < 1e-8);
  BOOST_TEST(e.counters().at("steps") > 10);
}

BOOST_AUTO_TEST_CASE(a_too_large_overlap_stops_the_engine_with_the_pair_named) {
  // A target pressure of 10 k (p/k = 10) squeezes the box until the overlap exceeds the limit.
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 1e-2;
  prm.max_overlap = 0.3;
  prm.pressure_control = true;
  prm.target_pressure = 10.0;
  const auto d = sim::make_diameters(64, sim::Dispersity::kMonodisperse, 1.0, 4);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.3);
  sim::OverdampedSoft<2> e(sim::random_particles<2>(d, box, 1.0, 4), box, prm);
  try {
    e.advance_to_strain(10.0);
    BOOST_FAIL("no error although p/k = 10");
  } catch (const sim::EngineError& err) {
    BOOST_TEST((err.kind() == sim::EngineError::Kind::kOverlap));
    BOOST_TEST(std::string(err.what()).find("particles ") != std::string::npos, err.what());
  }
}

BOOST_AUTO_TEST_CASE(random_initial_overlaps_relax_before_the_limit_is_armed) {
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 2);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.8);
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 1e-2;
  sim::OverdampedSoft<2> e(sim::random_particles<2>(d, box, 1.0, 2), box, prm);
  // Strain 0.05 = five contact relaxation times ξ/k: the random overlaps (up to ~1 d_s) have
  // relaxed below the default limit of 0.3 d_s by then.
  e.advance_to_strain(0.05);
  const auto c = e.counters();
  BOOST_TEST(c.at("initial_max_overlap") > prm.max_overlap);
  BOOST_TEST(c.at("overlap_limit_armed_at_strain") >= 0.0);
  BOOST_TEST(e.snapshot(0).max_overlap < prm.max_overlap);
}

BOOST_AUTO_TEST_CASE(state_round_trips_bit_identically) {
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 2);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.85);
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 1e-2;
  sim::OverdampedSoft<2> a(sim::random_particles<2>(d, box, 1.0, 2), box, prm);
  a.advance_to_strain(0.01);
  std::stringstream state;
  a.save_state(state);
  sim::OverdampedSoft<2> b(sim::random_particles<2>(d, box, 1.0, 99), box, prm);
  b.load_state(state);
  a.advance_to_strain(0.02);
  b.advance_to_strain(0.02);
  const auto sa = a.snapshot(sim::kPositions), sb = b.snapshot(sim::kPositions);
  for (std::size_t i = 0; i < sa.position.size(); ++i) {
    BOOST_TEST((sa.position[i].array() == sb.position[i].array()).all(), "particle " << i);
  }
}

BOOST_AUTO_TEST_CASE(parameters_built_in_code_default_to_the_scene_keys_defaults) {
  // An engine built in code must run like a scene that omits the keys (max_overlap once was 0.5
  // here and 0.3 in the scenes).
  namespace defaults = sim::overdamped_soft_defaults;
  const sim::OverdampedSoftParams prm;
  BOOST_TEST(prm.max_overlap == defaults::kMaxOverlap);
  BOOST_TEST(prm.drag == defaults::kDrag);
  BOOST_TEST(prm.stiffness == defaults::kStiffness);
  BOOST_TEST(prm.tolerance == defaults::kTolerance);
  BOOST_TEST(prm.skin == defaults::kSkin);
  BOOST_TEST(prm.pressure_relaxation_strain == defaults::kPressureRelaxationStrain);
}

BOOST_AUTO_TEST_CASE(the_box_dilates_at_the_barostat_rate_of_the_contact_pressure) {
  // Pressure control: d ln Ω/dt is the shared barostat's rate for p = Σ f r/(d Ω) of the state.
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 2);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.85);
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 1e-2;
  prm.pressure_control = true;
  prm.target_pressure = 1e-2;
  sim::OverdampedSoft<2> e(sim::random_particles<2>(d, box, 1.0, 2), box, prm);
  e.advance_to_strain(0.01);
  const auto s = e.snapshot(sim::kContacts);
  double virial = 0.0;
  for (const auto& c : s.contacts) virial += c.force * c.branch.norm();
  const double pressure = virial / (2 * s.box.volume());
  const sim::Barostat barostat{prm.target_pressure, prm.pressure_relaxation_strain, prm.shear_rate};
  // The same sum in the same order up to |r| recomputed from the branch vector: round-off.
  constexpr double kRoundOff = 1e-12;
  BOOST_TEST_REQUIRE(s.contacts.size() > 10u);
  BOOST_TEST(s.volume_rate == barostat.volume_rate(pressure), tt::tolerance(kRoundOff));
  BOOST_TEST(s.volume_rate != 0.0);
}

BOOST_AUTO_TEST_SUITE_END()
