// inertial-soft: the binary collision against its analytic restitution and contact time, energy
// conservation and the energy balance at second order, the dissipation split, the refusals and
// a bit-identical save/load.
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "engines/inertial_soft/defaults.hpp"
#include "engines/inertial_soft/descriptor.hpp"
#include "engines/inertial_soft/inertial_soft.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/observables.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/sim/snapshot_io.hpp"
#include "runner.hpp"
#include "engines/inertial_soft/tests/head_on_collision.hpp"
#include "tests/scene_problems.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

using jamscale::testing::mentions;
using jamscale::testing::scene_problems;

constexpr double kPi = std::numbers::pi;

// Two particles of diameters 1 and 1.4 (ρ = 1: unequal masses, so the dashpot is the pair's own)
// on the x axis of a large box, approaching head-on at relative speed 1, no shear.
struct Collision : jamscale::testing::HeadOnCollision {
  double analytic_e = 0.0, analytic_tc = 0.0;
};

template <int D>
Collision binary_collision(double e, double contact_steps, double phase = 0.5) {
  sim::InertialSoftParams prm;
  prm.stiffness = 1e4;
  prm.restitution = e;
  prm.contact_steps = contact_steps;
  const double m1 = sim::particle_volume<D>(1.0), m2 = sim::particle_volume<D>(1.4);
  const double m = m1 * m2 / (m1 + m2);
  const auto law = sim::UniformRestitutionSpringDashpot::from_restitution(prm.stiffness, e);
  const double tc = law.contact_time(m), dt = tc / contact_steps;
  // The contact starts half-way between two steps (gap = 10.5 dt at unit speed), so, since
  // t_c = contact_steps · dt, it ends half-way too: there the first-order error of the dashpot's
  // jump (from 0 to η v at the first touch, and back at the last) cancels between the half-kicks
  // on either side, and what is left is the scheme's O(dt²).
  Collision out;
  static_cast<jamscale::testing::HeadOnCollision&>(out) =
      jamscale::testing::head_on_collision<D>(prm, 1.0, dt, tc, 10.0 + phase);
  out.analytic_e = e;
  out.analytic_tc = tc;
  return out;
}

// A scene text run as `jamscale-sim run` runs it, in a fresh temporary directory that is removed
// afterwards: its summary.json.
nlohmann::json run_summary(const std::string& text, const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() /
                       ("jamscale-inertial-soft-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  jamscale::simapp::RunOptions quiet;
  quiet.quiet = true;
  const int status = jamscale::simapp::run_scene(sim::parse_scene(text, tag + ".toml"), tmp, quiet);
  nlohmann::json summary;
  if (status == 0) {
    std::ifstream in(tmp / "summary.json");
    summary = nlohmann::json::parse(in);
  }
  fs::remove_all(tmp);
  BOOST_REQUIRE_MESSAGE(status == 0, "the run of '" << tag << "' exited with " << status);
  return summary;
}

// A sheared dense flow: N = 64 at φ = 0.8 (2D) or 0.55 (3D), k = 1e3, ε̇ = 0.1 (𝓘 ~ 0.1).
std::string sheared_scene(const std::string& model, long contact_steps, int dimension = 2) {
  return "[system]\ndimension = " + std::to_string(dimension) +
         "\nparticles = 64\nseed = 3\n[model]\nengine = \"inertial-soft\"\nstiffness = 1e3\n" +
         model +
         "[drive]\ncontrol = \"volume\"\npacking_fraction = " + (dimension == 2 ? "0.8" : "0.55") +
         "\nshear_rate = 0.1\nstrain = 1.0\n[numerics]\ncontact_steps = " +
         std::to_string(contact_steps) + "\n";
}

// The same flow at constant pressure: p = 1 (κ = 1e3), driven at the inertial number 𝓘 (ε̇ =
// 𝓘 √(p/ρ)/⟨d⟩), from a random start at φ = 0.8; `extra` goes into [numerics].
std::string pressure_scene(const std::string& model, long contact_steps, int dimension = 2,
                           double inertial = 0.1, const std::string& extra = "") {
  std::string s = sheared_scene(model, contact_steps, dimension);
  const std::string volume = std::string("control = \"volume\"\npacking_fraction = ") +
                             (dimension == 2 ? "0.8" : "0.55") + "\nshear_rate = 0.1";
  std::ostringstream drive;
  drive << "control = \"pressure\"\npressure = 1.0\npacking_fraction = "
        << (dimension == 2 ? "0.8" : "0.55") << "\ninertial_number = " << inertial;
  s.replace(s.find(volume), volume.size(), drive.str());
  return s + extra;
}

// Mean and max of |energy_balance_residual| over `samples` intervals of 0.01 strain.
struct Residuals {
  double mean = 0.0, max = 0.0;
};
template <int D>
Residuals sheared_residuals(const std::string& model, long contact_steps, int samples,
                            bool pressure = false) {
  const sim::Scene s = sim::parse_scene(
      pressure ? pressure_scene(model, contact_steps, D) : sheared_scene(model, contact_steps, D),
      "sheared.toml");
  auto engine = sim::make_engine<D>(s);
  Residuals r;
  for (int k = 1; k <= samples; ++k) {
    engine->advance_to_strain(0.01 * k);
    const double x = std::abs(engine->snapshot(0).engine_observables.at("energy_balance_residual"));
    r.mean += x / samples;
    r.max = std::max(r.max, x);
  }
  return r;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(inertial_soft)

BOOST_AUTO_TEST_CASE(a_binary_collision_has_the_analytic_restitution_and_contact_time) {
  // 8000 steps per contact: the errors are O(dt²) (4× smaller when dt halves, measured from 4000
  // to 16000), 3.4e-7 at most (e = 0.05), below the 1e-6 the issue asks for (the measured errors
  // are printed with --log_level=message).
  constexpr double kSteps = 8000;
  constexpr double kTolerance = 1e-6;  // the requirement on e and t_c, relative
  for (double e : {0.9, 0.5, 0.05}) {
    for (int dim : {2, 3}) {
      const Collision c =
          dim == 2 ? binary_collision<2>(e, kSteps) : binary_collision<3>(e, kSteps);
      BOOST_TEST_MESSAGE(dim << "D e = " << e << ": restitution error "
                             << (c.restitution - c.analytic_e) / c.analytic_e
                             << ", contact-time error "
                             << (c.contact_time - c.analytic_tc) / c.analytic_tc);
      BOOST_TEST(c.restitution == c.analytic_e, tt::tolerance(kTolerance));
      BOOST_TEST(c.contact_time == c.analytic_tc, tt::tolerance(kTolerance));
    }
  }
}

BOOST_AUTO_TEST_CASE(restitution_one_conserves_energy_to_second_order_in_the_step) {
  // e = 1, no drag, no shear: plain velocity Verlet, whose energy error during a contact is
  // O((ω0 dt)²): halving dt divides the largest error by 4.
  for (int dim : {2, 3}) {
    const auto coarse = dim == 2 ? binary_collision<2>(1.0, 50) : binary_collision<3>(1.0, 50);
    const auto fine = dim == 2 ? binary_collision<2>(1.0, 100) : binary_collision<3>(1.0, 100);
    const double ratio = coarse.max_energy_error / fine.max_energy_error;
    BOOST_TEST_MESSAGE(dim << "D e = 1: max energy error " << coarse.max_energy_error
                           << " (t_c/dt = 50), " << fine.max_energy_error << " (100), ratio "
                           << ratio);
    // 4 ± 0.2: the next order, (ω0 dt)⁴, moves the ratio by a few percent at 50 steps.
    BOOST_TEST(ratio == 4.0, tt::tolerance(0.05));
    BOOST_TEST(coarse.restitution == 1.0, tt::tolerance(1e-3));  // O((π/50)²) ~ 4e-3 at most
  }
}

BOOST_AUTO_TEST_CASE(the_stable_step_of_the_undamped_spring_is_two_over_omega) {
  // Velocity Verlet on a harmonic oscillator is stable for ω0 dt < 2; a dashpot lowers it.
  const double k = 4.0, m = 1.0;
  BOOST_TEST(sim::inertial_soft_stable_step(k, 0.0, m) == 1.0, tt::tolerance(1e-6));  // bisection
  BOOST_TEST(sim::inertial_soft_stable_step(k, 0.9, m) < 1.0);
  // Every accepted e leaves the fewest accepted steps within half the stable step (defaults.hpp).
  const double z = sim::LinearSpringDashpot::damping_ratio_for_restitution(
      sim::inertial_soft_defaults::kMinRestitution);
  const auto law = sim::UniformRestitutionSpringDashpot{k, z};
  BOOST_TEST(law.contact_time(m) / double(sim::inertial_soft_defaults::kMinContactSteps) <=
             0.5 * sim::inertial_soft_stable_step(k, z, m));
}

namespace {

// The energy-balance residual per sample of the sheared flow at t_c/dt = 50 … 400: below the
// stated (π dt/t_c)², and of second order in dt.
template <int D>
void check_sheared_energy_balance(bool pressure = false) {
  const std::string model = "restitution = 0.5\n";
  std::vector<double> log_steps, log_mean;
  const char* control = pressure ? " (pressure)" : "";
  // 20 samples at constant volume; 10 under pressure (the barostat's work makes the mean of
  // fewer samples as steady; half the test's time).
  const int samples = pressure ? 10 : 20;
  for (long steps : {50, 100, 200, 400}) {
    const Residuals r = sheared_residuals<D>(model, steps, samples, pressure);
    BOOST_TEST_MESSAGE(D << "D" << control << " energy balance residual, t_c/dt = " << steps
                         << ": mean " << r.mean << ", max " << r.max);
    // The stated tolerance per sample, (π dt/t_c)²: the scale of the scheme's O((ω0 dt)²) error.
    const double tolerance = std::pow(kPi / double(steps), 2);
    BOOST_TEST(r.max < tolerance,
               D << "D, t_c/dt = " << steps << ": " << r.max << " >= " << tolerance);
    log_steps.push_back(std::log(double(steps)));
    log_mean.push_back(std::log(r.mean));
  }
  // The order: the least-squares slope of ln(mean residual) against ln(t_c/dt), −2 for an
  // error ∝ dt². The trajectories at different dt part after a few collisions (chaos), so each
  // mean fluctuates (ratios per halving of dt measured 3.3, 4.1, 3.8 in 2D; 4.0, 4.6, 3.5 in
  // 3D): order 2 ± 0.25.
  const double mx = (log_steps[0] + log_steps[1] + log_steps[2] + log_steps[3]) / 4;
  const double my = (log_mean[0] + log_mean[1] + log_mean[2] + log_mean[3]) / 4;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    sxy += (log_steps[k] - mx) * (log_mean[k] - my);
    sxx += (log_steps[k] - mx) * (log_steps[k] - mx);
  }
  const double order = -sxy / sxx;
  BOOST_TEST_MESSAGE(D << "D" << control
                       << " order of the energy-balance residual in dt: " << order);
  BOOST_TEST(order == 2.0, tt::tolerance(0.125));
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_sheared_dense_flow_balances_energy_per_sample_at_second_order) {
  // Residual of W_shear = ΔE_kin + ΔE_el + D_dashpot + D_drag over each 0.01 of strain (20
  // samples); N = 64, φ = 0.8 (2D) and 0.55 (3D), e = 0.5.
  check_sheared_energy_balance<2>();
  check_sheared_energy_balance<3>();
}

BOOST_AUTO_TEST_CASE(
    under_pressure_control_the_energy_balance_with_the_barostat_work_is_second_order) {
  // The same at constant pressure (p = 1, 𝓘 = 0.1, from φ = 0.8 and 0.55), over 10 samples: the
  // box dilates (W_baro = ∫ ė Ω p dt enters the balance) while the pressure relaxes to its target.
  check_sheared_energy_balance<2>(true);
  check_sheared_energy_balance<3>(true);
}

BOOST_AUTO_TEST_CASE(with_restitution_one_all_dissipation_is_drag_and_without_drag_all_is_dashpot) {
  for (const std::string& model :
       {std::string("restitution = 1.0\ndrag = 1.0\n"), std::string("restitution = 0.5\n")}) {
    const sim::Scene s = sim::parse_scene(sheared_scene(model, 50), "split.toml");
    auto engine = sim::make_engine<2>(s);
    engine->advance_to_strain(0.05);
    const auto o = engine->snapshot(0).engine_observables;
    BOOST_TEST_MESSAGE(model << ": dashpot " << o.at("power_dissipated_contacts") << ", drag "
                             << o.at("power_dissipated_drag") << ", residual "
                             << o.at("energy_balance_residual"));
    if (s.number("model", "drag") > 0.0) {
      BOOST_TEST(o.at("power_dissipated_contacts") == 0.0);  // no dashpot at e = 1: exactly 0
      BOOST_TEST(o.at("power_dissipated_drag") > 0.0);
    } else {
      BOOST_TEST(o.at("power_dissipated_drag") == 0.0);  // no drag: exactly 0
      BOOST_TEST(o.at("power_dissipated_contacts") > 0.0);
    }
    BOOST_TEST(std::abs(o.at("energy_balance_residual")) < 1e-3);  // as in the sheared case above
  }
}

BOOST_AUTO_TEST_CASE(what_is_not_built_and_too_coarse_a_step_are_refused_with_the_accepted_values) {
  const std::string good = sheared_scene("", 50);
  BOOST_TEST(scene_problems(good).empty());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return scene_problems(s);
  };
  const auto coarse = with("contact_steps = 50", "contact_steps = 10");
  BOOST_TEST(mentions(coarse, "[numerics] contact_steps = 10 is below the minimum 20"));
  BOOST_TEST(mentions(coarse, "the stable step is "));
  BOOST_TEST(mentions(with("stiffness = 1e3\n", "stiffness = 1e3\nrestitution = 0.005\n"),
                      "[model] restitution = 0.005 is out of range: accepted [0.01, 1]"));
  BOOST_TEST(with("stiffness = 1e3\n", "stiffness = 1e3\ncontact_law = \"hertz\"\n").empty());
  BOOST_TEST(mentions(with("stiffness = 1e3\n",
                           "stiffness = 1e3\ncontact_law = \"hertz\"\nfriction = 0.5\n"),
                      "with contact_law = \"hertz\" is not built"));
  BOOST_TEST(mentions(with("shear_rate = 0.1", "inertial_number = 0.1"),
                      "[drive] inertial_number needs control = \"pressure\""));
  BOOST_TEST(with("control = \"volume\"\npacking_fraction = 0.8\nshear_rate = 0.1",
                  "control = \"pressure\"\npressure = 1e-2\ninertial_number = 1e-2")
                 .empty());
  BOOST_TEST(mentions(with("control = \"volume\"\npacking_fraction = 0.8\nshear_rate = 0.1",
                           "control = \"pressure\"\npressure = 1e-2\nviscous_number = 1e-2"),
                      "[drive] viscous_number needs [model] drag > 0"));
}

BOOST_AUTO_TEST_CASE(a_saved_and_loaded_state_continues_with_identical_numbers) {
  // At constant volume and at constant pressure (the box, its dilation rate and the barostat's
  // work are state too), and with friction (runs 4-7: ω and the tangential springs are state;
  // 6, 7 under pressure, where settle_dilation() runs before the friction).
  for (int run = 0; run < 8; ++run) {
    const int dim = 2 + run % 2;
    const bool friction = run >= 4;
    const bool pressure = (run / 2) % 2 == 1;
    const std::string model =
        friction ? "restitution = 0.5\nfriction = 0.5\n" : "restitution = 0.5\ndrag = 0.1\n";
    const sim::Scene s = sim::parse_scene(
        pressure ? pressure_scene(model, 50, dim) : sheared_scene(model, 50, dim), "resume.toml");
    auto check = [&]<int D>() {
      auto a = sim::make_engine<D>(s);
      a->advance_to_strain(0.02);
      std::stringstream state;
      a->save_state(state);
      a->advance_to_strain(0.04);
      auto b = sim::make_engine<D>(s);
      b->load_state(state);
      b->advance_to_strain(0.04);
      const auto sa = a->snapshot(sim::kPositions | sim::kVelocities);
      const auto sb = b->snapshot(sim::kPositions | sim::kVelocities);
      bool same = sa.engine_observables == sb.engine_observables &&
                  sa.contacts.size() == sb.contacts.size() &&
                  sa.tangential_forces == sb.tangential_forces &&
                  dynamic_cast<const sim::InertialSoft<D>&>(*a).spins() ==
                      dynamic_cast<const sim::InertialSoft<D>&>(*b).spins();
      BOOST_TEST(sa.tangential_forces.empty() == !friction);
      for (std::size_t i = 0; i < sa.position.size(); ++i) {
        same = same && sa.position[i] == sb.position[i] && sa.velocity[i] == sb.velocity[i];
      }
      same = same && sa.box.lengths() == sb.box.lengths() && sa.volume_rate == sb.volume_rate;
      BOOST_TEST(same, D << "D (run " << run << "): the resumed engine differs");
      BOOST_TEST(a->counters().at("steps") == b->counters().at("steps"));
    };
    if (dim == 2)
      check.template operator()<2>();
    else
      check.template operator()<3>();
  }
}

BOOST_AUTO_TEST_CASE(the_kinetic_stress_temperature_and_inertial_number_of_two_free_particles) {
  // Two disks (d = 1, 1.4; ρ = 1) far apart in a 10 × 10 box sheared at ε̇ = 0.1, with velocities
  // u relative to the affine flow ε̇ y x̂ of (0.2, 0) and (0.1, −0.3): no contact, so the stress
  // is the kinetic one, σ = Σ m u uᵀ/Ω.
  const double rate = 0.1, m0 = kPi / 4, m1 = kPi / 4 * 1.96;
  sim::Particles<2> p;
  p.resize(2);
  p.diameter = {1.0, 1.4};
  p.mass = {m0, m1};
  p.position[0] = sim::Vec<2>(2, 3);
  p.position[1] = sim::Vec<2>(6, 7);
  p.velocity[0] = sim::Vec<2>(0.2 + rate * 3, 0);
  p.velocity[1] = sim::Vec<2>(0.1 + rate * 7, -0.3);
  sim::InertialSoftParams prm;
  prm.shear_rate = rate;
  const sim::InertialSoft<2> engine(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10)), prm);
  const auto o =
      sim::instantaneous_observables<2>(engine.snapshot(sim::kVelocities | sim::kMasses));
  const double sum_uu = m0 * 0.04 + m1 * (0.01 + 0.09);  // Σ m |u|²
  const double p_kin = sum_uu / (2 * 100.0);             // tr σ/d
  constexpr double kRoundOff = 1e-12;                    // a few operations on numbers of order one
  BOOST_TEST(o.at("pressure") == p_kin, tt::tolerance(kRoundOff));
  BOOST_TEST(o.at("shear_stress") == m1 * 0.03 / 100.0,
             tt::tolerance(kRoundOff));  // −Σ m u_x u_y/Ω
  BOOST_TEST(o.at("temperature") == sum_uu / (2 * 2), tt::tolerance(kRoundOff));  // Σ m u²/(d N)
  BOOST_TEST(o.at("kinetic_energy") == sum_uu / (2 * 2), tt::tolerance(kRoundOff));  // Σ m u²/(2N)
  BOOST_TEST(o.at("inertial_number") == rate * 1.2 * std::sqrt(1.0 / p_kin),
             tt::tolerance(kRoundOff));
  BOOST_TEST(o.at("coordination") == 0.0);
}

BOOST_AUTO_TEST_CASE(under_pressure_two_free_particles_dilate_with_the_box_by_hand) {
  // Two disks far apart in a 10 × 10 box sheared at ε̇ = 0.1, moving along x relative to the
  // affine flow (u = (0.2, 0) and (−0.3, 0), so the shear drift leaves u alone): p is kinetic,
  // p̂ = Σ m u²/(2 Ω), and the barostat's a = ė/2 solves a = G (p̂/p_t − 1)/(1 + G dt C/p_t) with
  // G = ε̇/(2 Δγ_p) and C = 2 Σ m u²/(2 Ω) + 2 p̂ (no contacts: B = 0). One step dilates every
  // length by e^{a dt} and scales u by e^{−a dt} (the two half-dilations around the drift).
  const double rate = 0.1, m0 = kPi / 4, m1 = kPi / 4 * 1.96, pt = 5e-4, relax = 0.05;
  sim::Particles<2> p;
  p.resize(2);
  p.diameter = {1.0, 1.4};
  p.mass = {m0, m1};
  p.position[0] = sim::Vec<2>(2, 3);
  p.position[1] = sim::Vec<2>(6, 7);
  p.velocity[0] = sim::Vec<2>(0.2 + rate * 3, 0);
  p.velocity[1] = sim::Vec<2>(-0.3 + rate * 7, 0);
  sim::InertialSoftParams prm;
  prm.shear_rate = rate;
  prm.pressure_control = true;
  prm.target_pressure = pt;
  prm.pressure_relaxation_strain = relax;
  sim::InertialSoft<2> engine(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10)), prm);
  const double sum_uu = m0 * 0.04 + m1 * 0.09, omega = 100.0;
  const double p_hat = sum_uu / (2 * omega);
  const double g = rate / (2 * relax), dt = engine.step();
  const double c = 2 * sum_uu / (2 * omega) + 2 * p_hat;
  const double a = g * (p_hat / pt - 1) / (1 + g * dt * c / pt);
  constexpr double kRoundOff = 1e-12;
  BOOST_TEST(engine.pressure() == p_hat, tt::tolerance(kRoundOff));
  BOOST_TEST(engine.volume_rate() == 2 * a, tt::tolerance(kRoundOff));
  BOOST_TEST(a > 0.0);  // p̂ = 6.9e-4 above the target: the box grows
  engine.advance_time(dt);
  const double lambda = std::exp(a * dt);
  BOOST_TEST(engine.box().length(0) == 10 * lambda, tt::tolerance(kRoundOff));
  BOOST_TEST(engine.box().length(1) == 10 * lambda, tt::tolerance(kRoundOff));
  const auto s = engine.snapshot(sim::kVelocities);
  BOOST_TEST(s.nonaffine_velocity[0][0] == 0.2 / lambda, tt::tolerance(kRoundOff));
  BOOST_TEST(s.nonaffine_velocity[1][0] == -0.3 / lambda, tt::tolerance(kRoundOff));
  BOOST_TEST(s.nonaffine_velocity[1][1] == 0.0);
  // E_kin fell by Σ m u² (1 − e^{−2x})/2, x = a dt; the barostat's work is the trapezoid of
  // a d Ω p = a Σ m u² over the step, Σ m u² x (1 + e^{−2x})/2, and no shear work is done
  // (u_y = 0): the residual −W_baro − ΔE_kin is the trapezoid's error, −Σ m u² x³/3 + O(x⁴).
  const auto b = engine.energy_balance();
  const double x = a * dt, decay = -std::expm1(-2 * x);  // 1 − e^{−2x}
  BOOST_TEST(b.kinetic_change == -0.5 * sum_uu * decay, tt::tolerance(1e-9));
  BOOST_TEST(b.shear_work == 0.0);
  const double residual = -sum_uu * (x * (2 - decay) / 2 - decay / 2);
  BOOST_TEST_MESSAGE("a dt = " << x << ": residual " << b.residual << ", the trapezoid's "
                               << residual);
  // Relative 1e-4: ΔE_kin's round-off, 1e-16 E_kin = 5e-18, is 3e-6 of this residual (1.9e-12).
  BOOST_TEST(b.residual == residual, tt::tolerance(1e-4));
}

// The force loop visits only the candidate pairs (the listed pairs a bound on their separation
// change lets come into contact; the list skips its displacement check while the drifts' travel
// bound holds): after every step or two, its contacts are every overlapping pair of all N²/2,
// found by brute force from the snapshot, at constant volume (the bounds in use) and pressure
// (the dilation: every pair a candidate, every step checked). Review r10 suggested this check;
// byte-identical timeseries showed it only on the scenes that were compared. With the candidate
// level halved (a mutant of compute_forces) it fails after 252 advances.
template <int D>
void check_contacts_against_all_pairs(bool pressure) {
  std::string text = pressure ? pressure_scene("", 50, D) : sheared_scene("", 50, D);
  text.replace(text.find("particles = 64"), 14, "particles = 150");
  auto engine = sim::make_engine<D>(sim::parse_scene(text, "candidates.toml"));
  // Two steps of strain per advance: ε̇ dt with the scenes' ε̇ = 0.1 at constant volume; under
  // pressure ε̇ ≈ 0.083 (𝓘 = 0.1) and dt ≈ 1.3e-3, so 2e-4 is about two steps too.
  const double dt = dynamic_cast<const sim::InertialSoft<D>&>(*engine).step();
  const double per_advance = pressure ? 2e-4 : 2.0 * 0.1 * dt;
  std::size_t checked = 0, contacts = 0;
  for (int k = 0; k < 1500; ++k) {
    engine->advance_to_strain(engine->strain() + per_advance);
    const auto s = engine->snapshot(sim::kPositions | sim::kContacts);
    std::size_t overlapping = 0;
    for (std::size_t i = 0; i < s.position.size(); ++i) {
      for (std::size_t j = i + 1; j < s.position.size(); ++j) {
        const double reach = 0.5 * (s.diameter[i] + s.diameter[j]);
        overlapping += s.box.minimum_image(s.position[j] - s.position[i]).squaredNorm() < reach * reach;
      }
    }
    if (overlapping != s.contacts.size()) {
      BOOST_ERROR("after advance " << k << " (strain " << engine->strain() << "): " << s.contacts.size()
                                   << " contacts, " << overlapping << " overlapping pairs");
      return;
    }
    ++checked;
    contacts += overlapping;
  }
  BOOST_TEST(checked == 1500u);
  // A dense flow: the check compared ~40 contacts per snapshot (65,339 in 1500 at 2D pressure).
  BOOST_TEST(contacts > 1500u * 20u, "D = " << D << (pressure ? " pressure" : " volume"));
}

BOOST_AUTO_TEST_CASE(the_candidate_pairs_give_every_overlapping_pair_at_every_step) {
  check_contacts_against_all_pairs<2>(false);
  check_contacts_against_all_pairs<3>(false);
  check_contacts_against_all_pairs<2>(true);
}

BOOST_AUTO_TEST_CASE(an_approaching_overlapping_pair_feels_spring_and_its_own_dashpot) {
  // Disks d = 1 and 1.4 at distance 1.1 (δ = 0.1) on the x axis, approaching at 0.5, no shear:
  // f = k δ + η v with η = 2 ζ √(k m_ij), ζ = −ln e/√(π² + ln² e), m_ij = m0 m1/(m0 + m1).
  const double k = 100.0, e = 0.5, m0 = kPi / 4, m1 = kPi / 4 * 1.96;
  sim::Particles<2> p;
  p.resize(2);
  p.diameter = {1.0, 1.4};
  p.mass = {m0, m1};
  p.position[0] = sim::Vec<2>(4, 5);
  p.position[1] = sim::Vec<2>(5.1, 5);
  p.velocity[0] = sim::Vec<2>(0.25, 0);
  p.velocity[1] = sim::Vec<2>(-0.25, 0);
  sim::InertialSoftParams prm;
  prm.stiffness = k;
  prm.restitution = e;
  const sim::InertialSoft<2> engine(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10)), prm);
  const auto s = engine.snapshot(sim::kContacts);
  BOOST_REQUIRE(s.contacts.size() == 1u);
  const double zeta = -std::log(e) / std::sqrt(kPi * kPi + std::log(e) * std::log(e));
  const double eta = 2 * zeta * std::sqrt(k * m0 * m1 / (m0 + m1));
  BOOST_TEST(s.contacts[0].force == k * 0.1 + eta * 0.5, tt::tolerance(1e-12));  // round-off
  // The step: t_c of this (the lightest) pair over 50.
  const double tc = kPi / (std::sqrt(k / (m0 * m1 / (m0 + m1))) * std::sqrt(1 - zeta * zeta));
  BOOST_TEST(engine.step() == tc / 50, tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(a_scene_runs_end_to_end_and_its_summary_has_the_energy_balance) {
  std::string text = sheared_scene("restitution = 0.5\ndrag = 0.05\n", 50);
  text.replace(text.find("strain = 1.0"), 12, "strain = 0.3\ntransient = 0.1");
  text +=
      "[measure]\nevery = 0.01\nobservables = [\"stress\", \"coordination\", \"lever\", "
      "\"power\", \"energy\", \"contact_time_resolution\"]\n";
  const nlohmann::json s = run_summary(text, "run");
  BOOST_TEST(s["status"] == "completed");
  const auto& o = s["observables"];
  for (const char* name :
       {"energy_balance_residual", "power_dissipated_contacts", "power_dissipated_drag",
        "temperature", "collision_rate", "inertial_number", "mu", "lever"}) {
    BOOST_TEST(o.contains(name), name);
  }
  // Per sample below the engine's stated (π dt/t_c)² at 50 steps (4e-3): the mean too.
  BOOST_TEST(std::abs(o["energy_balance_residual"]["mean"].get<double>()) < 4e-3);
  BOOST_TEST(o["contact_time_resolution"]["mean"].get<double>() == 50.0, tt::tolerance(1e-12));
  BOOST_TEST(o["power_dissipated_drag"]["mean"].get<double>() > 0.0);
  BOOST_TEST(s["dimensionless"].contains("stiffness_level"));
}

BOOST_AUTO_TEST_CASE(a_snapshot_start_keeps_its_velocities_or_takes_the_affine_flow_without_them) {
  namespace fs = std::filesystem;
  const fs::path tmp =
      fs::temp_directory_path() / ("jamscale-inertial-soft-xyz-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const sim::Scene source = sim::parse_scene(sheared_scene("", 50), "source.toml");
  auto a = sim::make_engine<2>(source);
  a->advance_to_strain(0.02);
  const auto sa = a->snapshot(sim::kPositions | sim::kVelocities);
  std::ofstream(tmp / "moving.xyz") << sim::xyz_text<2>(sa);
  std::ofstream(tmp / "still.xyz") << sim::xyz_text<2>(a->snapshot(sim::kPositions));
  for (const char* file : {"moving.xyz", "still.xyz"}) {
    std::string text = sheared_scene("", 50);
    text.replace(text.find("particles = 64\n"), 15,
                 "initial = \"" + (tmp / file).string() + "\"\n");
    text.replace(text.find("packing_fraction = 0.8\n"), 23, "");
    auto b = sim::make_engine<2>(sim::parse_scene(text, tmp / "scene.toml"));
    const auto sb = b->snapshot(sim::kVelocities);
    double worst = 0.0;
    for (std::size_t i = 0; i < sb.velocity.size(); ++i) {
      worst = std::max(worst, std::string(file) == "moving.xyz"
                                  ? (sb.velocity[i] - sa.velocity[i]).norm()
                                  : sb.nonaffine_velocity[i].norm());
    }
    // The file's 17 significant digits give the velocities back to round-off (1e-16 of ε̇ L).
    BOOST_TEST(worst < 1e-14, file << ": " << worst);
  }
  fs::remove_all(tmp);
}

BOOST_AUTO_TEST_CASE(the_inertial_and_viscous_numbers_set_the_shear_rate_from_the_target_pressure) {
  // ε̇ = 𝓘 √(p/ρ)/⟨d⟩ and ε̇ = 𝓙 p ⟨d⟩^{d−2}/ξ (Scene::resolved_shear_rate), at ρ = 2, p = 1, ξ =
  // 0.5.
  for (int dim : {2, 3}) {
    std::string text = pressure_scene("density = 2.0\ndrag = 0.5\n", 50, dim, 0.05);
    const sim::Scene si = sim::parse_scene(text, "i.toml");
    text.replace(text.find("inertial_number = 0.05"), 22, "viscous_number = 0.01");
    const sim::Scene sj = sim::parse_scene(text, "j.toml");
    const double dm = 1.3;  // any ⟨d⟩: the resolution is by formula
    constexpr double kRoundOff = 1e-14;
    BOOST_TEST(sim::inertial_soft_params(si, dm).shear_rate == 0.05 * std::sqrt(1.0 / 2.0) / dm,
               tt::tolerance(kRoundOff));
    BOOST_TEST(
        sim::inertial_soft_params(sj, dm).shear_rate == 0.01 * 1.0 * std::pow(dm, dim - 2) / 0.5,
        tt::tolerance(kRoundOff));
    BOOST_TEST(sim::inertial_soft_params(si, dm).pressure_control);
    BOOST_TEST(sim::inertial_soft_params(si, dm).target_pressure == 1.0);
  }
}

BOOST_AUTO_TEST_CASE(a_run_at_inertial_number_0_05_measures_it_and_holds_the_target_pressure) {
  // 2D, N = 64, p = 1, κ = 1e3, e = 0.5, a little drag (ξ = 0.02, so that 𝓙 and St are
  // reported): strain 2 after a transient of 0.2 (four relaxation strains), sampled every 0.01.
  // ⟨𝓘⟩ = ε̇ ⟨d⟩ √(ρ/⟨p⟩) is 0.05 exactly when ⟨p⟩ = p_t: both are tested against their
  // block-averaging error (three standard errors, so that a correct engine fails by chance at
  // the 0.3 % level; the seed is fixed, so the numbers below are those of every run).
  std::string text = pressure_scene("restitution = 0.5\ndrag = 0.02\n", 50, 2, 0.05);
  text.replace(text.find("strain = 1.0"), 12, "strain = 2.2\ntransient = 0.2");
  text +=
      "[measure]\nevery = 0.01\nobservables = [\"stress\", \"inertial_number\", "
      "\"energy_balance_residual\"]\n";
  const nlohmann::json s = run_summary(text, "pressure");
  BOOST_REQUIRE(s["status"] == "completed");
  const auto& o = s["observables"];
  const double p = o["pressure"]["mean"].get<double>(), dp = o["pressure"]["error"].get<double>();
  const double i = o["inertial_number"]["mean"].get<double>();
  const double di = o["inertial_number"]["error"].get<double>();
  BOOST_TEST_MESSAGE("pressure " << p << " ± " << dp << " (target 1), inertial number " << i
                                 << " ± " << di << " (target 0.05), energy balance residual "
                                 << o["energy_balance_residual"]["mean"]
                                 << ", barostat implicit factor "
                                 << s["events"]["barostat_implicit_factor"]);
  BOOST_TEST(s["events"]["barostat_implicit_factor"].get<double>() >= 1.0);  // 1 + G (B + dt C)/p_t
  BOOST_TEST(dp > 0.0);
  BOOST_TEST(di > 0.0);
  BOOST_TEST(std::abs(p - 1.0) < 3.0 * dp);
  BOOST_TEST(std::abs(i - 0.05) < 3.0 * di);
  // The dimensionless numbers of the state point, from ⟨p⟩: 𝓘, 𝓙 = ξ ε̇/p, κ = k/p, St = 𝓘²/𝓙.
  const auto& d = s["dimensionless"];
  for (const char* name :
       {"inertial_number", "viscous_number", "stiffness_level", "stokes_number"}) {
    BOOST_TEST(d.contains(name), name);
  }
  const double rate =
      0.05 * std::sqrt(1.0) /
      sim::mean_diameter(sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 3));
  constexpr double kRoundOff = 1e-12;
  BOOST_TEST(d["viscous_number"].get<double>() == 0.02 * rate / p, tt::tolerance(kRoundOff));
  BOOST_TEST(d["stiffness_level"].get<double>() == 1e3 / p, tt::tolerance(kRoundOff));
  BOOST_TEST(d["stokes_number"].get<double>() == std::pow(d["inertial_number"].get<double>(), 2) /
                                                     d["viscous_number"].get<double>(),
             tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(a_run_at_viscous_number_0_02_measures_it) {
  // The suspension: ξ = 1, 𝓙 = 0.02 at p = 1 (ε̇ = 𝓙 p/ξ = 0.02; 2D, N = 64, κ = 1e3, e = 0.5),
  // strain 1 after 0.2 of transient. ⟨𝓙⟩ = ξ ε̇/⟨p⟩ against its error, three standard errors as
  // for 𝓘 above.
  std::string text = pressure_scene("restitution = 0.5\ndrag = 1.0\n", 50, 2);
  text.replace(text.find("inertial_number = 0.1"), 21, "viscous_number = 0.02");
  text.replace(text.find("strain = 1.0"), 12, "strain = 1.2\ntransient = 0.2");
  text += "[measure]\nevery = 0.01\nobservables = [\"stress\", \"inertial_number\"]\n";
  const nlohmann::json s = run_summary(text, "j");
  BOOST_REQUIRE(s["status"] == "completed");
  const auto& j = s["observables"]["viscous_number"];
  const double value = j["mean"].get<double>(), error = j["error"].get<double>();
  BOOST_TEST_MESSAGE("viscous number " << value << " ± " << error << " (target 0.02), pressure "
                                       << s["observables"]["pressure"]["mean"] << " ± "
                                       << s["observables"]["pressure"]["error"] << ", St "
                                       << s["dimensionless"]["stokes_number"]);
  BOOST_TEST(error > 0.0);
  BOOST_TEST(std::abs(value - 0.02) < 3.0 * error);
  BOOST_TEST(s["dimensionless"].contains("stokes_number"));
}

BOOST_AUTO_TEST_CASE(a_run_beyond_the_step_budget_is_refused_before_it_starts_with_the_estimate) {
  // The sheared scene (k = 1e3, ε̇ = 0.1, strain 1, 50 steps per contact) takes strain/(ε̇ dt)
  // with dt = t_c/50 of the two smallest disks (d = 1, m = π/4 each, m_ij = π/8).
  const auto law = sim::UniformRestitutionSpringDashpot::from_restitution(1e3, 0.5);
  const double dt = law.contact_time(kPi / 8) / 50, steps = 1.0 / (0.1 * dt);
  BOOST_TEST_MESSAGE("the sheared scene takes " << steps << " steps");
  std::string text = sheared_scene("", 50);
  BOOST_TEST(scene_problems(text + "max_steps = 1e5\n").empty());  // steps = 7.8e3 ≤ 1e5
  const auto refused = scene_problems(text + "max_steps = 1000\n");
  std::ostringstream estimate;
  estimate << "the run would take " << steps << " steps";
  BOOST_TEST(mentions(refused, "[numerics] max_steps = 1000: " + estimate.str()));
  BOOST_TEST(mentions(refused, "refused before it starts"));
  // The default budget, 1e9: a stiff, slow scene past it (κ = 1e7 at 𝓘 = 1e-4 over a strain of
  // 10: dt = 1.3e-5 and ε̇ = 8.3e-5, so 9.4e9 steps).
  std::string slow = pressure_scene("", 50, 2, 1e-4);
  slow.replace(slow.find("stiffness = 1e3"), 15, "stiffness = 1e7");
  slow.replace(slow.find("strain = 1.0"), 12, "strain = 10.0");
  BOOST_TEST(mentions(scene_problems(slow), "[numerics] max_steps = 1e+09: the run would take"));
  // A snapshot start is checked when the engine is made (its sizes are the file's), before it
  // runs: the engine factory refuses it with the same message.
  namespace fs = std::filesystem;
  const fs::path tmp =
      fs::temp_directory_path() / ("jamscale-inertial-soft-budget-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  auto a = sim::make_engine<2>(sim::parse_scene(text, "source.toml"));
  std::ofstream(tmp / "start.xyz") << sim::xyz_text<2>(a->snapshot(sim::kPositions));
  std::string from_file = text + "max_steps = 1000\n";
  from_file.replace(from_file.find("particles = 64\n"), 15,
                    "initial = \"" + (tmp / "start.xyz").string() + "\"\n");
  from_file.replace(from_file.find("packing_fraction = 0.8\n"), 23, "");
  const sim::Scene file_scene = sim::parse_scene(from_file, tmp / "scene.toml");
  std::string message;
  try {
    sim::make_engine<2>(file_scene);
  } catch (const sim::EngineError& e) {
    message = e.what();
  }
  BOOST_TEST(message.find("max_steps = 1000: the run would take") != std::string::npos, message);
  fs::remove_all(tmp);
}

namespace {

// The largest |energy_balance_residual| over `samples` intervals of 0.01 strain of a scene.
template <int D>
double largest_residual(const std::string& text, int samples) {
  auto engine = sim::make_engine<D>(sim::parse_scene(text, "extreme.toml"));
  double worst = 0.0;
  for (int k = 1; k <= samples; ++k) {
    engine->advance_to_strain(0.01 * k);
    worst = std::max(
        worst, std::abs(engine->snapshot(0).engine_observables.at("energy_balance_residual")));
  }
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_CASE(extreme_restitutions_shear_with_the_energy_balance_holding) {
  // e = 1 (no dashpot) and e = 0.01 (the smallest accepted, ζ = 0.83), at constant volume and at
  // constant pressure, 10 samples at 50 steps per contact: each residual below the stated
  // (π dt/t_c)² = 3.9e-3.
  const double tolerance = std::pow(kPi / 50.0, 2);
  for (const char* e : {"1.0", "0.01"}) {
    const std::string model = std::string("restitution = ") + e + "\n";
    const double volume = largest_residual<2>(sheared_scene(model, 50), 10);
    const double pressure = largest_residual<2>(pressure_scene(model, 50), 10);
    BOOST_TEST_MESSAGE("e = " << e << ": largest residual " << volume << " (volume), " << pressure
                              << " (pressure)");
    BOOST_TEST(volume < tolerance);
    BOOST_TEST(pressure < tolerance);
  }
}

BOOST_AUTO_TEST_CASE(a_stiff_flow_at_kappa_1e7_follows_the_contact_time_and_stays_stable) {
  // k = 1e7 at p = 1 (κ = 1e7), 𝓘 = 0.1: dt = t_c/50 shrinks with t_c ∝ 1/√k (1000× the
  // steps per strain of κ = 1e3 would be 31.6×); 2 samples of 0.01 strain (19,000 steps).
  std::string text = pressure_scene("restitution = 0.5\n", 50);
  text.replace(text.find("stiffness = 1e3"), 15, "stiffness = 1e7");
  auto engine = sim::make_engine<2>(sim::parse_scene(text, "stiff.toml"));
  const auto c = engine->counters();
  BOOST_TEST(c.at("contact_steps") == 50.0, tt::tolerance(1e-12));
  const auto law = sim::UniformRestitutionSpringDashpot::from_restitution(1e7, 0.5);
  BOOST_TEST(c.at("shortest_contact_time") == law.contact_time(kPi / 8), tt::tolerance(1e-12));
  double worst = 0.0;
  for (int k = 1; k <= 2; ++k) {
    engine->advance_to_strain(0.01 * k);
    worst = std::max(
        worst, std::abs(engine->snapshot(0).engine_observables.at("energy_balance_residual")));
  }
  const auto o = sim::instantaneous_observables<2>(
      engine->snapshot(sim::kPositions | sim::kVelocities | sim::kContacts | sim::kMasses));
  BOOST_TEST_MESSAGE("kappa = 1e7: largest residual "
                     << worst << ", max overlap " << o.at("max_overlap") << ", p "
                     << o.at("pressure") << ", steps " << engine->counters().at("steps")
                     << ", barostat implicit factor "
                     << engine->counters().at("barostat_implicit_factor"));
  BOOST_TEST(worst < std::pow(kPi / 50.0, 2));  // the stated tolerance
  BOOST_TEST(std::isfinite(o.at("pressure")));
  BOOST_TEST(o.at("max_overlap") < 1e-4);  // δ ~ p/k = 1e-7 per contact force of order p
}

BOOST_AUTO_TEST_CASE(a_very_polydisperse_mixture_takes_its_step_from_the_lightest_pair) {
  // Diameters uniform in [1, 5] (mass ratio up to 125 in 2D: 25): t_c of the two smallest
  // particles sets dt; 10 samples at constant volume (φ = 0.8) with the balance holding.
  std::string text = sheared_scene("restitution = 0.5\n", 50);
  text.replace(text.find("seed = 3\n"), 9,
               "seed = 3\ndispersity = \"polydisperse\"\nsize_ratio = 5\n");
  const sim::Scene scene = sim::parse_scene(text, "poly.toml");
  auto engine = sim::make_engine<2>(scene);
  const auto* concrete = dynamic_cast<const sim::InertialSoft<2>*>(engine.get());
  BOOST_REQUIRE(concrete != nullptr);
  std::vector<double> m = concrete->particles().mass;
  std::sort(m.begin(), m.end());
  const auto law = sim::UniformRestitutionSpringDashpot::from_restitution(1e3, 0.5);
  BOOST_TEST(concrete->shortest_contact_time() == law.contact_time(m[0] * m[1] / (m[0] + m[1])),
             tt::tolerance(1e-12));
  BOOST_TEST(m.back() / m.front() > 10.0);  // very polydisperse indeed
  double worst = 0.0;
  for (int k = 1; k <= 10; ++k) {
    engine->advance_to_strain(0.01 * k);
    worst = std::max(
        worst, std::abs(engine->snapshot(0).engine_observables.at("energy_balance_residual")));
  }
  BOOST_TEST_MESSAGE("polydisperse 1:5: largest residual " << worst << ", mass ratio "
                                                           << m.back() / m.front());
  BOOST_TEST(worst < std::pow(kPi / 50.0, 2));
}

BOOST_AUTO_TEST_CASE(a_random_start_too_dense_to_relax_is_refused_with_its_overlap_and_phi) {
  // φ = 0.9 in 2D is above jamming (0.84): FIRE cannot remove the overlaps, and the factory
  // says so (it does not start a run from overlaps of order 0.1 d_s, which the dashpot and
  // spring would turn into an explosion).
  // N = 16 (FIRE's 2e5 iterations before it gives up take 4× less than at 64).
  std::string text = sheared_scene("", 50);
  text.replace(text.find("packing_fraction = 0.8"), 22, "packing_fraction = 0.9");
  text.replace(text.find("particles = 64"), 14, "particles = 16");
  std::string message;
  try {
    sim::make_engine<2>(sim::parse_scene(text, "dense.toml"));
  } catch (const sim::EngineError& e) {
    BOOST_TEST((e.kind() == sim::EngineError::Kind::kInvalid));
    message = e.what();
  }
  BOOST_TEST_MESSAGE(message);
  BOOST_TEST(message.find("the random initial state keeps an overlap of") != std::string::npos);
  BOOST_TEST(message.find("phi = 0.9") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
