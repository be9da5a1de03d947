// The LAMMPS input that `jamscale-sim bench --lammps-input` writes (scripts/bench-lammps): its key
// lines against the scene and the engine's state (N, φ, masses, k, the damping mapping, dt, shear
// rate, skin, steps). Needs no LAMMPS.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bench.hpp"
#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/scene.hpp"

namespace sim = jamscale::sim;
namespace app = jamscale::simapp;

namespace {

std::string scene_text(int dimension, double phi) {
  return "[system]\ndimension = " + std::to_string(dimension) +
         "\nparticles = 64\nseed = 3\n[model]\nengine = \"inertial-soft\"\nstiffness = 1000\n"
         "restitution = 0.5\n[drive]\ncontrol = \"volume\"\npacking_fraction = " +
         std::to_string(phi) + "\nshear_rate = 0.1\nstrain = 1\n";
}

// The line of `text` that starts with `head` (empty if none).
std::string line_starting(const std::string& text, const std::string& head) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(head, 0) == 0) return line;
  }
  return "";
}

std::vector<double> numbers_after(const std::string& line, std::size_t skip_words) {
  std::istringstream in(line);
  std::string w;
  for (std::size_t k = 0; k < skip_words; ++k) in >> w;
  std::vector<double> x;
  double v;
  while (in >> v) x.push_back(v);
  return x;
}

template <int D>
void check_input(double phi) {
  const sim::Scene scene = sim::parse_scene(scene_text(D, phi), "test");
  auto engine = sim::make_engine<D>(scene);
  engine->advance_to_strain(0.01);
  const auto s = engine->snapshot(sim::kPositions | sim::kVelocities | sim::kMasses);
  const double dt = engine->counters().at("step");
  app::LammpsModel m{1000.0, 0.5, dt, 0.1, 0.3, 1234, 17, "test"};
  const app::LammpsInput in = app::lammps_input<D>(s, m);

  // Data file: N, the box (φ), every atom's diameter, mass and position.
  BOOST_TEST(line_starting(in.data, "64 atoms") == "64 atoms");
  BOOST_TEST(line_starting(in.data, "2 atom types") == "2 atom types");
  const double lx = numbers_after(line_starting(in.data, "0 "), 0).at(1);
  std::istringstream data(in.data);
  std::string line;
  double ly = 0, lz = 1, xy = 0;
  while (std::getline(data, line) && line.rfind("Atoms", 0) != 0) {
    if (line.find("ylo yhi") != std::string::npos) ly = numbers_after(line, 0).at(1);
    if (line.find("zlo zhi") != std::string::npos && D == 3) lz = numbers_after(line, 0).at(1);
    if (line.find("xy xz yz") != std::string::npos) xy = numbers_after(line, 0).at(0);
  }
  BOOST_TEST(lx == s.box.length(sim::kFlow), boost::test_tools::tolerance(1e-15));
  BOOST_TEST(ly == s.box.length(sim::kGradient), boost::test_tools::tolerance(1e-15));
  BOOST_TEST(xy == s.box.offset());
  BOOST_TEST(std::abs(xy) <= 0.5 * lx);
  std::getline(data, line);  // blank
  double solid = 0, mass = 0;
  for (std::size_t i = 0; i < 64; ++i) {
    std::getline(data, line);
    const auto a = numbers_after(line, 0);  // id type diameter density x y z
    BOOST_REQUIRE(a.size() == 7);
    BOOST_TEST(a[0] == double(i + 1));
    BOOST_TEST(a[2] == s.diameter[i]);
    const double d = a[2];
    // LAMMPS: m = density π d³/6 (in 2D too); it must be jamscale's mass.
    BOOST_TEST(a[3] * std::numbers::pi * d * d * d / 6 == s.mass[i],
               boost::test_tools::tolerance(1e-14));
    solid += D == 2 ? std::numbers::pi * d * d / 4 : std::numbers::pi * d * d * d / 6;
    mass += s.mass[i];
    // Inside the triclinic cell, the same point modulo L_x.
    const double x = a[4], y = a[5];
    BOOST_TEST(y == s.position[i][sim::kGradient]);
    const double sx = (x - xy * y / ly) / lx;
    BOOST_TEST((sx >= 0.0 && sx < 1.0));
    const double shift = (x - s.position[i][sim::kFlow]) / lx;
    BOOST_TEST(std::abs(shift - std::round(shift)) < 1e-12);
    if (D == 2) BOOST_TEST(a[6] == 0.0);
  }
  BOOST_TEST(solid / (lx * ly * lz) == scene.packing_fraction, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(line_starting(in.data, "Velocities") == "Velocities");

  // Input: the model's numbers.
  BOOST_TEST(line_starting(in.input, "dimension") == "dimension " + std::to_string(D));
  BOOST_TEST(line_starting(in.input, "atom_style") == "atom_style sphere");
  BOOST_TEST(line_starting(in.input, "comm_modify") == "comm_modify vel yes");
  const auto pair = numbers_after(line_starting(in.input, "pair_style gran/hooke"), 2);
  BOOST_REQUIRE(pair.size() == 6);
  BOOST_TEST(pair[0] == 1000.0);
  BOOST_TEST(pair[1] == 0.0);  // Kt
  BOOST_TEST(pair[3] == 0.0);  // gamma_t
  BOOST_TEST(pair[4] == 0.0);  // xmu
  BOOST_TEST(pair[5] == 0.0);  // dampflag
  // gamma_n: F = −m_ij γ_n v_n gives jamscale's e = 0.5 to the small–large pair only.
  const double m_small = std::pow(1.0, D) * (D == 2 ? std::numbers::pi / 4 : std::numbers::pi / 6);
  const double m_large = m_small * std::pow(1.4, D);
  const double m_sl = m_small * m_large / (m_small + m_large);
  const double zeta = sim::LinearSpringDashpot::damping_ratio_for_restitution(0.5);
  BOOST_TEST(pair[2] == 2 * zeta * std::sqrt(1000.0 / m_sl), boost::test_tools::tolerance(1e-12));
  BOOST_REQUIRE(in.damping.pairs.size() == 3);
  BOOST_TEST(in.damping.pairs[1].restitution == 0.5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(in.damping.pairs[0].restitution > 0.5);  // small–small: less damped
  BOOST_TEST(in.damping.pairs[2].restitution < 0.5);  // large–large: more damped
  const sim::LinearSpringDashpot lammps_ss{1000.0, pair[2] * m_small / 2};
  BOOST_TEST(in.damping.pairs[0].restitution == lammps_ss.restitution(m_small / 2),
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(numbers_after(line_starting(in.input, "timestep"), 1).at(0) == dt);
  BOOST_TEST(line_starting(in.input, "fix shear") ==
             "fix shear all deform 1 xy erate 0.10000000000000001 remap v flip yes");
  BOOST_TEST(line_starting(in.input, "fix integrate") == "fix integrate all nve/sphere");
  BOOST_TEST((line_starting(in.input, "fix plane") == "fix plane all enforce2d") == (D == 2));
  BOOST_TEST(line_starting(in.input, "neighbor") == "neighbor 0.29999999999999999 bin");
  BOOST_TEST(line_starting(in.input, "thermo 17") == "thermo 17");
  BOOST_TEST(line_starting(in.input, "run") == "run 1234");
  BOOST_TEST(numbers_after(line_starting(in.input, "variable jamscale_mass"), 3).at(0) == mass,
             boost::test_tools::tolerance(1e-15));
}

}  // namespace

BOOST_AUTO_TEST_CASE(lammps_input_2d) { check_input<2>(0.80); }
BOOST_AUTO_TEST_CASE(lammps_input_3d) { check_input<3>(0.55); }

BOOST_AUTO_TEST_CASE(lammps_input_refuses_drag) {
  sim::Snapshot<2> s;
  s.drag = 1.0;
  BOOST_CHECK_THROW(app::lammps_input<2>(s, app::LammpsModel{}), std::invalid_argument);
}
