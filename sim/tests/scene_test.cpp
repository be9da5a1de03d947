// Scene validation: defaults, and every kind of bad input reported together with the key, the
// value and the accepted range.
#include <boost/test/unit_test.hpp>
#include <string>

#include "jamscale/sim/scene.hpp"
#include "tests/scene_problems.hpp"

namespace sim = jamscale::sim;

namespace {

using jamscale::testing::mentions;
using jamscale::testing::scene_problems;

const std::string kGood = R"(
name = "t"
[system]
particles = 64
[model]
engine = "overdamped-soft"
[drive]
control = "pressure"
pressure = 1e-3
viscous_number = 1e-2
strain = 1.0
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  BOOST_REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(scene)

BOOST_AUTO_TEST_CASE(a_minimal_scene_gets_its_defaults) {
  const auto s = sim::parse_scene(kGood, "scene.toml");
  BOOST_TEST(s.dimension == 2);
  BOOST_TEST((s.dispersity == sim::Dispersity::kBidisperse));
  BOOST_TEST(s.size_ratio == 1.4);
  BOOST_TEST(s.every == 0.01);
  BOOST_TEST(s.wants("max_overlap"));
  BOOST_TEST(s.wants("packing_fraction"));
  BOOST_TEST(s.wants("viscous_number"));  // the stress group adds the engine's number
  BOOST_TEST(s.number("numerics", "tolerance") == 1e-6);
  const auto j = s.to_json();
  BOOST_TEST(j["drive"]["viscous_number"].get<double>() == 1e-2);
  // ε̇ = 𝓙 p ⟨d⟩^{d−2} / ξ; in 2D the diameter drops out.
  BOOST_TEST(s.resolved_shear_rate(1.2) == 1e-5, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(a_typo_gets_a_suggestion_and_a_misplaced_key_its_section) {
  auto ps = scene_problems(replace(kGood, "particles = 64", "particles = 64\nseeed = 2\npressure = 1"));
  BOOST_TEST(mentions(ps, "unknown key [system] seeed (did you mean 'seed'?)"));
  BOOST_TEST(mentions(ps, "unknown key [system] pressure (it belongs in [drive])"));
  BOOST_TEST(ps.size() == 2u);
}

BOOST_AUTO_TEST_CASE(out_of_range_values_name_the_accepted_range) {
  BOOST_TEST(mentions(scene_problems(replace(kGood, "particles = 64", "particles = -5")),
                      "[system] particles = -5 is out of range: accepted [2, 10000000]"));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "strain = 1.0", "strain = 1.0\npacking_fraction = 1.2")),
                      "[drive] packing_fraction = 1.2 is out of range: accepted (0, 1)"));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "pressure = 1e-3", "pressure = -1")),
                      "[drive] pressure = -1 is out of range"));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "[system]", "[system]\ndimension = 4")),
                      "accepted 2 or 3"));
}

BOOST_AUTO_TEST_CASE(unknown_and_unimplemented_engines_are_refused) {
  const auto unknown = scene_problems(replace(kGood, "\"overdamped-soft\"", "\"overdamped-sofft\""));
  BOOST_TEST(mentions(unknown, "'overdamped-sofft' is unknown (did you mean 'overdamped-soft'?)"));
  BOOST_TEST(mentions(unknown, "known: overdamped-hard, overdamped-soft"));
  // Every engine INTERFACE.md names is built: none is refused as not implemented.
  BOOST_TEST(sim::planned_engine_names().empty());
  BOOST_TEST(!mentions(unknown, "planned"));  // and the message does not announce an empty list
}

BOOST_AUTO_TEST_CASE(a_key_of_another_engine_is_an_error_naming_its_engines) {
  BOOST_TEST(mentions(scene_problems(replace(kGood, "[model]", "[model]\nrestitution = 0.5")),
                      "[model] restitution does not apply to engine 'overdamped-soft' (it applies "
                      "to: inertial-soft, inertial-hard)"));
}

BOOST_AUTO_TEST_CASE(hard_engine_numerics_have_defaults_ranges_and_a_solver_choice) {
  const std::string hard = replace(kGood, "\"overdamped-soft\"", "\"overdamped-hard\"");
  const auto s = sim::parse_scene(hard, "scene.toml");
  BOOST_TEST(s.number("numerics", "max_overlap") == 1e-8);
  BOOST_TEST(s.number("numerics", "step_displacement") == 3e-3);
  BOOST_TEST(s.text("numerics", "solver") == "cholmod");
  BOOST_TEST(mentions(scene_problems(hard + "[numerics]\nsolver = \"lu\"\n"), "solver = 'lu' is unknown"));
  BOOST_TEST(mentions(scene_problems(replace(hard, "particles = 64", "particles = 4000") +
                               "[numerics]\nsolver = \"dense\"\n"),
                      "exceeds its 2000"));
  BOOST_TEST(mentions(scene_problems(hard + "[numerics]\nstep_displacement = 0.5\n"), "step_displacement = 0.5 is out of range"));
  // A skin thinner than the gap within which the contact solver needs every pair listed.
  BOOST_TEST(mentions(scene_problems(hard + "[numerics]\nskin = 0.012\n"),
                      "skin = 0.012 is out of range for overdamped-hard at step_displacement = 0.003: accepted skin > 0.015"));
  BOOST_TEST(scene_problems(hard + "[numerics]\nskin = 0.05\n").empty());
  // A soft-particle key names the engines it belongs to.
  BOOST_TEST(mentions(scene_problems(replace(hard, "[model]", "[model]\nstiffness = 1.0")),
                      "stiffness does not apply to engine 'overdamped-hard' (it applies to: "
                      "overdamped-soft, quasistatic, inertial-soft)"));
}

BOOST_AUTO_TEST_CASE(inconsistent_drives_are_refused) {
  BOOST_TEST(mentions(scene_problems(replace(kGood, "pressure = 1e-3\n", "")),
                      "[drive] pressure is required with control = \"pressure\""));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "strain = 1.0", "strain = 1.0\nshear_rate = 1e-4")),
                      "give exactly one of shear_rate, viscous_number, inertial_number (found 2)"));
  const std::string volume = replace(replace(kGood, "\"pressure\"", "\"volume\""), "pressure = 1e-3\n",
                                     "packing_fraction = 0.8\n");
  BOOST_TEST(mentions(scene_problems(volume), "viscous_number needs control = \"pressure\""));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "strain = 1.0", "strain = 1.0\ntransient = 2.0")),
                      "[drive] transient = 2 is out of range"));
}

BOOST_AUTO_TEST_CASE(constant_volume_above_jamming_is_refused_for_soft_particles) {
  const std::string volume =
      replace(replace(replace(kGood, "\"pressure\"", "\"volume\""), "pressure = 1e-3\n",
                      "packing_fraction = 0.86\n"),
              "viscous_number = 1e-2", "shear_rate = 1e-4");
  BOOST_TEST(mentions(scene_problems(volume), "at or above phi_J"));
  BOOST_TEST(scene_problems(replace(volume, "0.86", "0.82")).empty());
}

BOOST_AUTO_TEST_CASE(too_few_particles_for_the_box_are_refused) {
  BOOST_TEST(mentions(scene_problems(replace(kGood, "particles = 64", "particles = 4")),
                      "use more particles"));
}

BOOST_AUTO_TEST_CASE(observables_are_checked_against_the_list_and_the_engine) {
  BOOST_TEST(mentions(scene_problems(replace(kGood, "strain = 1.0", "strain = 1.0\n[measure]\nobservables = [\"levr\"]")),
                      "names 'levr', not an observable or group (did you mean 'lever'?)"));
  BOOST_TEST(mentions(scene_problems(replace(kGood, "strain = 1.0", "strain = 1.0\n[measure]\nobservables = [\"energy\"]")),
                      "'kinetic_energy', which engine 'overdamped-soft' does not provide"));
}

BOOST_AUTO_TEST_CASE(all_problems_are_reported_together) {
  const auto ps = scene_problems("[system]\nparticles = -1\n[model]\nengine = \"x\"\n[drive]\nstrain = -1\n");
  BOOST_TEST(ps.size() >= 5u);  // particles, engine, control, rate, strain
  BOOST_TEST(mentions(ps, "[drive] control is required"));
}

BOOST_AUTO_TEST_CASE(toml_syntax_errors_name_the_line) {
  BOOST_TEST(mentions(scene_problems("[system\nparticles = 3\n"), "line 1"));
}

BOOST_AUTO_TEST_SUITE_END()
