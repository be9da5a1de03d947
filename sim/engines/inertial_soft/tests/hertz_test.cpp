// inertial-soft with Hertzian contacts (Tsuji's dashpot): the dimensionless collision against its
// closed form at e = 1, the restitution that is the same at every impact speed, the contact time
// and largest overlap against the law's scaling, the energy balance's order in dt under shear,
// a bit-identical save/load, and a scene end to end.
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "engines/inertial_soft/descriptor.hpp"
#include "engines/inertial_soft/inertial_soft.hpp"
#include "engines/inertial_soft/tests/head_on_collision.hpp"
#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/scene.hpp"
#include "tests/scene_problems.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

// Two particles (d = 1 and 1.4, ρ = 1) approaching head-on at relative speed `speed` in a large
// box, Hertzian, the step set from this collision's own largest overlap (max_overlap just above
// it): what the engine measures against what the law says.
struct HertzCollision : jamscale::testing::HeadOnCollision {
  double law_contact_time = 0.0, law_max_overlap = 0.0;
};

template <int D>
HertzCollision hertz_collision(double e, double speed, double contact_steps) {
  const double m1 = sim::particle_volume<D>(1.0), m2 = sim::particle_volume<D>(1.4);
  const double m = m1 * m2 / (m1 + m2);
  sim::InertialSoftParams prm;
  prm.hertz = true;
  prm.stiffness = 1e4;
  prm.restitution = e;
  prm.contact_steps = contact_steps;
  const auto law = sim::UniformRestitutionHertzDashpot::from_restitution(prm.stiffness, e);
  HertzCollision out;
  out.law_contact_time = law.contact_time(m, speed);
  out.law_max_overlap = law.max_overlap(m, speed);
  prm.max_overlap = out.law_max_overlap;  // dt = this collision's t_c/contact_steps
  const double tc = out.law_contact_time;
  static_cast<jamscale::testing::HeadOnCollision&>(out) =
      jamscale::testing::head_on_collision<D>(prm, speed, tc / contact_steps, tc, 10.5);
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(inertial_soft_hertz)

BOOST_AUTO_TEST_CASE(the_elastic_hertz_collision_has_its_closed_form) {
  // x'' = −x^{3/2}: energy x'²/2 + (2/5) x^{5/2} = 1/2, so x_max = (5/4)^{2/5} and
  // τ = 2 ∫ dx/x' = (4/5) x_max B(2/5, 1/2) = 3.2181…; e = 1.
  const sim::HertzDashpotCollision c = sim::hertz_dashpot_collision(0.0);
  const double x_max = std::pow(1.25, 0.4);
  const double tau = 0.8 * x_max * std::beta(0.4, 0.5);
  BOOST_TEST_MESSAGE("tau " << c.contact_time << " vs " << tau << ", x_max " << c.max_overlap
                            << " vs " << x_max << ", e " << c.restitution);
  // The three RK4 pieces of 2048 steps on smooth integrands: ~1e-13 (measured below 1e-12).
  BOOST_TEST(c.contact_time == tau, tt::tolerance(1e-12));
  BOOST_TEST(c.max_overlap == x_max, tt::tolerance(1e-9));  // the turning point's O(v³)
  BOOST_TEST(c.restitution == 1.0, tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(the_damping_is_solved_for_the_restitution_and_falls_with_it) {
  double previous = -1.0;
  for (double e : {0.95, 0.7, 0.5, 0.2, 0.05, 0.01}) {
    const auto law = sim::UniformRestitutionHertzDashpot::from_restitution(1e4, e);
    BOOST_TEST_MESSAGE("e = " << e << ": alpha = " << law.unit.damping << ", tau = "
                              << law.unit.contact_time << ", x_max = " << law.unit.max_overlap);
    BOOST_TEST(law.unit.restitution == e, tt::tolerance(1e-12));  // regula falsi to 1e-13
    BOOST_TEST(law.unit.damping > previous);
    previous = law.unit.damping;
  }
  BOOST_CHECK_THROW(sim::UniformRestitutionHertzDashpot::from_restitution(1e4, 0.0),
                    std::invalid_argument);
  // Below the resolved range: refused, not answered with an unresolved collision.
  BOOST_CHECK_THROW(sim::UniformRestitutionHertzDashpot::from_restitution(1e4, 1e-5),
                    std::invalid_argument);
  BOOST_CHECK_THROW(sim::hertz_dashpot_collision(3.0), std::invalid_argument);
  BOOST_TEST(
      sim::UniformRestitutionHertzDashpot::from_restitution(1e4, 1e-4).unit.restitution == 1e-4,
      tt::tolerance(1e-8));
  BOOST_CHECK_THROW(sim::UniformRestitutionHertzDashpot::from_restitution(1e4, 1.5),
                    std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(a_binary_collision_has_the_laws_restitution_contact_time_and_overlap) {
  // At t_c/dt = 102400 (the step converges at order ~1.3 for e < 1: below), 2D and 3D, unequal
  // masses; 1e-6 relative. At 25600 steps |Δe|/e was 3.1e-6 at e = 0.05, |Δt_c|/t_c 4.5e-7,
  // |Δδ_max|/δ_max 1.7e-6 (the peak is sampled at the steps: 5e-6 allowed).
  for (double e : {1.0, 0.5, 0.05}) {
    for (int dim : {2, 3}) {
      const HertzCollision c =
          dim == 2 ? hertz_collision<2>(e, 1.0, 102400) : hertz_collision<3>(e, 1.0, 102400);
      BOOST_TEST(c.restitution == e, tt::tolerance(1e-6));
      BOOST_TEST(c.contact_time == c.law_contact_time, tt::tolerance(1e-6));
      BOOST_TEST(c.max_overlap == c.law_max_overlap, tt::tolerance(5e-6));
      BOOST_TEST_MESSAGE(dim << "D e = " << e << ": e " << c.restitution / e - 1 << ", t_c "
                             << c.contact_time / c.law_contact_time - 1 << ", overlap "
                             << c.max_overlap / c.law_max_overlap - 1 << " (relative)");
    }
  }
}

BOOST_AUTO_TEST_CASE(the_restitution_is_the_same_at_every_impact_speed) {
  // Tsuji's dashpot: an impact 8× faster has the same e and lasts 8^{−1/5} as long, with an
  // overlap 8^{4/5} as large. With dt ∝ t_c the engine's trajectory is the same in scaled units,
  // so the equalities hold to round-off (measured ≤ 1e-12), not to the step's error. The linear
  // dashpot with a δ^{1/2} factor (LAMMPS gran/hertz) would give e falling with the speed.
  for (double e : {0.9, 0.5, 0.05}) {
    const HertzCollision slow = hertz_collision<2>(e, 1.0, 200),
                         fast = hertz_collision<2>(e, 8.0, 200);
    BOOST_TEST(fast.restitution == slow.restitution, tt::tolerance(1e-10));
    BOOST_TEST(fast.contact_time / slow.contact_time == std::pow(8.0, -0.2), tt::tolerance(1e-10));
    BOOST_TEST(fast.max_overlap / slow.max_overlap == std::pow(8.0, 0.8), tt::tolerance(1e-10));
  }
}

BOOST_AUTO_TEST_CASE(the_restitution_converges_at_the_order_of_the_dashpots_onset) {
  // δ^{1/4} has an infinite slope at contact: the force of the first and last step of a contact
  // is resolved to O(dt^{5/4}), so e converges at order 5/4 asymptotically (the ratios per
  // halving measured 2.97, 2.77, 2.63, 2.53 at e = 0.5 from 50 to 800 steps); e = 1 (no dashpot)
  // at the scheme's own higher order (error 7.6e-9 at 200 steps).
  const double coarse = hertz_collision<2>(0.5, 1.0, 200).restitution - 0.5;
  const double fine = hertz_collision<2>(0.5, 1.0, 800).restitution - 0.5;
  const double order = std::log(coarse / fine) / std::log(4.0);
  BOOST_TEST_MESSAGE("order of e's error, 200 -> 800 steps: " << order);
  BOOST_TEST(order >= 1.25 - 0.05);  // above the asymptotic 5/4 (pre-asymptotic: larger)
  BOOST_TEST(order <= 1.75);         // and not the scheme's 2 (with noise ~0.05): the onset is seen
  BOOST_TEST(std::abs(hertz_collision<2>(1.0, 1.0, 200).restitution - 1.0) < 1e-8);
}

BOOST_AUTO_TEST_CASE(one_collision_dissipates_what_its_restitution_takes_per_contact_created) {
  // A head-on collision of d = 1 and 1.4 at unit speed within one interval, linear and Hertz,
  // e = 0.5: one contact created, energy_dissipated_per_collision = (1 − e'²) m_ij/2 with e' the
  // measured restitution; the two differ by the interval's energy-balance residual (O(dt²):
  // 1e-5 of the kinetic energy at t_c/dt = 400).
  for (bool hertz : {false, true}) {
    sim::Particles<2> p;
    p.resize(2);
    p.diameter = {1.0, 1.4};
    for (int i = 0; i < 2; ++i) p.mass[i] = sim::particle_volume<2>(p.diameter[i]);
    const double m = p.mass[0] * p.mass[1] / (p.mass[0] + p.mass[1]);
    sim::InertialSoftParams prm;
    prm.hertz = hertz;
    prm.restitution = 0.5;
    prm.contact_steps = 400;
    prm.max_overlap = 0.05;
    p.position = {sim::Vec<2>(9.0, 10.0), sim::Vec<2>(10.3, 10.0)};
    p.velocity = {sim::Vec<2>(0.5, 0.0), sim::Vec<2>(-0.5, 0.0)};
    sim::InertialSoft<2> engine(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(20.0, 20.0)), prm);
    engine.advance_time(1.0);  // 0.1 of approach, the contact (< 0.1 here), then apart
    const auto& v = engine.particles().velocity;
    const double e = v[1][0] - v[0][0];
    BOOST_TEST_REQUIRE(e > 0.4);  // the collision happened and ended
    const auto o = engine.snapshot(0).engine_observables;
    BOOST_TEST(o.at("collisions_per_strain") != o.at("collisions_per_strain"));  // no shear: NaN
    BOOST_TEST(o.at("energy_dissipated_per_collision") == 0.5 * m * (1.0 - e * e),
               tt::tolerance(1e-5));
  }
}

namespace {

// A sheared dense flow with Hertzian contacts: N = 64, φ = 0.8 (2D) or 0.55 (3D), k = 1e3,
// e = 0.5, ε̇ = 0.1 (δ_max ≈ 0.04: max_overlap = 0.05 sets the step), or at p = 1, 𝓘 = 0.1.
std::string hertz_scene(long contact_steps, int dimension, bool pressure) {
  const std::string phi = dimension == 2 ? "0.8" : "0.55";
  return "[system]\ndimension = " + std::to_string(dimension) +
         "\nparticles = 64\nseed = 3\n[model]\nengine = \"inertial-soft\"\nstiffness = 1e3\n"
         "restitution = 0.5\ncontact_law = \"hertz\"\n[drive]\n" +
         (pressure ? "control = \"pressure\"\npressure = 1.0\npacking_fraction = " + phi +
                         "\ninertial_number = 0.1\n"
                   : "control = \"volume\"\npacking_fraction = " + phi + "\nshear_rate = 0.1\n") +
         "strain = 1.0\n[numerics]\nmax_overlap = 0.05\ncontact_steps = " +
         std::to_string(contact_steps) + "\n";
}

template <int D>
void check_hertz_energy_balance(bool pressure) {
  std::vector<double> log_steps, log_mean;
  for (long steps : {50, 100, 200, 400}) {
    auto engine =
        sim::make_engine<D>(sim::parse_scene(hertz_scene(steps, D, pressure), "hertz.toml"));
    double mean = 0.0, max = 0.0;
    constexpr int kSamples = 20;
    for (int k = 1; k <= kSamples; ++k) {
      engine->advance_to_strain(0.01 * k);
      const auto snap = engine->snapshot(0);
      const double x = std::abs(snap.engine_observables.at("energy_balance_residual"));
      mean += x / kSamples;
      max = std::max(max, x);
      // Every contact of the interval is resolved by at least contact_steps steps.
      BOOST_TEST(snap.engine_observables.at("contact_time_resolution") >= double(steps));
    }
    BOOST_TEST_MESSAGE(D << "D hertz" << (pressure ? " (pressure)" : "") << ", t_c/dt = " << steps
                         << ": mean residual " << mean << ", max " << max);
    // The engine's stated tolerance per sample, (π dt/t_c)², as for the linear law (measured
    // max 2.7e-4 at 50 steps in 2D against 3.9e-3).
    BOOST_TEST(max < std::pow(std::numbers::pi / double(steps), 2));
    log_steps.push_back(std::log(double(steps)));
    log_mean.push_back(std::log(mean));
  }
  // The least-squares order; measured 1.99 in 2D at constant volume (ratios 3.95, 4.09, 3.98):
  // the contacts' onsets, O(dt^{5/4}) each, do not show in a dense flow's balance at these steps.
  double mx = 0.0, my = 0.0, sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < 4; ++k) mx += log_steps[k] / 4, my += log_mean[k] / 4;
  for (std::size_t k = 0; k < 4; ++k) {
    sxy += (log_steps[k] - mx) * (log_mean[k] - my);
    sxx += (log_steps[k] - mx) * (log_steps[k] - mx);
  }
  const double order = -sxy / sxx;
  BOOST_TEST_MESSAGE(D << "D hertz order " << order);
  BOOST_TEST(order == 2.0, tt::tolerance(0.125));  // chaos: the means fluctuate, as linear
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_sheared_hertzian_flow_balances_energy_at_second_order) {
  check_hertz_energy_balance<2>(false);
  check_hertz_energy_balance<3>(false);
  check_hertz_energy_balance<2>(true);  // the barostat with the tangent stiffness
}

BOOST_AUTO_TEST_CASE(a_hertzian_state_saved_and_loaded_continues_with_identical_numbers) {
  for (bool pressure : {false, true}) {
    const sim::Scene s = sim::parse_scene(hertz_scene(50, 2, pressure), "resume.toml");
    auto a = sim::make_engine<2>(s);
    a->advance_to_strain(0.02);
    std::stringstream state;
    a->save_state(state);
    a->advance_to_strain(0.04);
    auto b = sim::make_engine<2>(s);
    b->load_state(state);
    b->advance_to_strain(0.04);
    const auto sa = a->snapshot(sim::kPositions | sim::kVelocities);
    const auto sb = b->snapshot(sim::kPositions | sim::kVelocities);
    bool same = sa.engine_observables == sb.engine_observables;
    for (std::size_t i = 0; i < sa.position.size(); ++i) {
      same = same && sa.position[i] == sb.position[i] && sa.velocity[i] == sb.velocity[i];
    }
    BOOST_TEST(same, "pressure " << pressure << ": the resumed engine differs");
  }
}

BOOST_AUTO_TEST_CASE(a_hertzian_scene_names_its_law_and_its_stiffness_level) {
  const sim::Scene s = sim::parse_scene(hertz_scene(50, 2, false), "hertz.toml");
  auto engine = sim::make_engine<2>(s);
  const auto parts = engine->components();
  BOOST_TEST((std::find(parts.begin(), parts.end(), "hertz-spring-dashpot") != parts.end()));
  BOOST_TEST((std::find(parts.begin(), parts.end(), "linear-spring-dashpot") == parts.end()));
  const auto law = sim::UniformRestitutionHertzDashpot::from_restitution(1e3, 0.5);
  BOOST_TEST(engine->counters().at("hertz_damping") == law.unit.damping);
  // κ = ⟨d⟩/δ of a typical contact, δ = (p ⟨d⟩^{d−1}/k)^{2/3}: by hand at p = 0.5.
  nlohmann::json obs, out;
  obs["pressure"]["mean"] = 0.5;
  sim::inertial_soft_descriptor().dimensionless(s, obs, out);
  const double d = 1.2;  // the 50:50 mixture of 1 and 1.4
  const double delta = std::pow(0.5 * d / 1e3, 2.0 / 3.0);
  BOOST_TEST(out["stiffness_level"].get<double>() == d / delta, tt::tolerance(1e-12));
  // At e = 0.01 the Hertzian t_c(max_overlap) is 14.7 stable steps of the law linearized there
  // (the linear law's: 10.0), so the fewest accepted steps, 20, would be above half the stable
  // step: refused by that rule (not by the floor of 20), naming the steps that are accepted (30).
  std::string coarse = hertz_scene(20, 2, false);
  coarse.replace(coarse.find("restitution = 0.5"), 17, "restitution = 0.01");
  BOOST_TEST(jamscale::testing::mentions(
      jamscale::testing::scene_problems(coarse),
      "[numerics] contact_steps = 20 gives a step above half the stable step: accepted [30,"));
  std::string fine = coarse;
  fine.replace(fine.find("contact_steps = 20"), 18, "contact_steps = 30");
  BOOST_TEST(jamscale::testing::scene_problems(fine).empty());
}

BOOST_AUTO_TEST_SUITE_END()
