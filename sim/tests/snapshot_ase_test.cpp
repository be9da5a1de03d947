// Snapshots are read by ASE (Debian python3-ase, the usual Python reader of extended XYZ) as they
// are meant: the Lees–Edwards cell with its tilt, the periodic axes, positions, radii, size classes
// and velocities, in 2D and 3D. Runs read_snapshot_with_ase.py under the system python3.
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <jamscale/test_support.hpp>

#include "jamscale/sim/particles.hpp"
#include "jamscale/sim/snapshot_io.hpp"

namespace sim = jamscale::sim;
namespace fs = std::filesystem;

namespace {

// A sheared bidisperse state with velocities, straight from the library: what the runner writes.
template <int D>
sim::Snapshot<D> sheared_state() {
  const auto d = sim::make_diameters(D == 2 ? 32 : 40, sim::Dispersity::kBidisperse, 1.4, 5);
  sim::Snapshot<D> s;
  s.box = sim::box_for_packing_fraction<D>(d, 0.5);
  s.box.set_strain(0.37);  // offset 0.37 L_y, well inside ±L_x/2: a visible tilt
  s.strain = 0.37;
  s.time = 3.7;
  s.diameter = d;
  s.position = sim::random_particles<D>(d, s.box, 1.0, 5).position;
  s.velocity.resize(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (int a = 0; a < D; ++a) s.velocity[i][a] = 0.01 * double(i) - 0.1 * a;
  }
  return s;
}

// What ASE made of the snapshot file (the script's JSON); fails the test with ASE's message when
// ASE refuses the file.
nlohmann::json read_with_ase(const fs::path& file) {
  const auto r =
      jamscale::testing::run_captured(std::string("'") + JAMSCALE_PYTHON3 + "' '" +
                                          JAMSCALE_ASE_READER + "' '" + file.string() + "'",
                                      file.parent_path());
  BOOST_TEST_REQUIRE(r.exit_code == 0, "ASE (" << JAMSCALE_PYTHON3
                                               << ", needs python3-ase) refused " << file << ":\n"
                                               << r.err);
  return nlohmann::json::parse(r.out);
}

template <int D>
void ase_reads_the_snapshot_as_written() {
  const auto s = sheared_state<D>();
  BOOST_TEST_REQUIRE(s.box.offset() != 0.0);
  const fs::path dir = fs::temp_directory_path() / ("jamscale_snapshot_ase_" + std::to_string(D));
  fs::create_directories(dir);
  const fs::path file = dir / "state.xyz";
  std::ofstream(file) << sim::xyz_text<D>(s);
  const auto j = read_with_ase(file);
  fs::remove_all(dir);

  // Numbers are written with 17 significant digits and ASE parses them with float(): every value
  // compares exactly (no tolerance).
  const auto& L = s.box.lengths();
  const double d_max = *std::max_element(s.diameter.begin(), s.diameter.end());
  const auto& cell = j.at("cell");
  const double lz = D == 3 ? L[2] : 2.0 * d_max;  // the 2D slab: see snapshot_io.hpp
  const double expected[3][3] = {{L[0], 0, 0}, {s.box.offset(), L[1], 0}, {0, 0, lz}};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      BOOST_TEST(cell[r][c].get<double>() == expected[r][c],
                 "D=" << D << " cell[" << r << "][" << c << "]");
    }
  }
  // The Lees–Edwards tilt is the x component of the second cell vector.
  BOOST_TEST(cell[1][0].get<double>() == s.box.offset());
  const std::vector<bool> pbc = j.at("pbc");
  BOOST_TEST(pbc ==
             (D == 3 ? std::vector<bool>{true, true, true} : std::vector<bool>{true, true, false}));
  BOOST_TEST(j.at("info").at("Strain").get<double>() == s.strain);

  const std::size_t n = s.position.size();
  BOOST_TEST_REQUIRE(j.at("positions").size() == n);
  BOOST_TEST_REQUIRE(j.at("radius").size() == n);
  BOOST_TEST_REQUIRE(j.at("size_class").size() == n);
  BOOST_TEST_REQUIRE(j.at("velo").size() == n);
  int large = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const double x = a < D ? s.position[i][a] : 0.0;
      BOOST_TEST(j["positions"][i][a].get<double>() == x,
                 "D=" << D << " particle " << i << " axis " << a);
      const double v = a < D ? s.velocity[i][a] : 0.0;
      BOOST_TEST(j["velo"][i][a].get<double>() == v,
                 "D=" << D << " particle " << i << " axis " << a);
    }
    BOOST_TEST(j["radius"][i].get<double>() == 0.5 * s.diameter[i], "D=" << D << " particle " << i);
    // Bidisperse 1 : 1.4: class 1 and He are the large ones.
    const int c = j["size_class"][i].get<int>();
    BOOST_TEST(c == (s.diameter[i] > 1.0 ? 1 : 0), "D=" << D << " particle " << i);
    BOOST_TEST(j["symbols"][i].get<std::string>() == (c == 1 ? "He" : "H"));
    large += c;
  }
  BOOST_TEST(large == int(n / 2));  // make_diameters: exactly half are large
}

}  // namespace

BOOST_AUTO_TEST_SUITE(snapshot_ase)

BOOST_AUTO_TEST_CASE(ase_reads_cell_tilt_positions_and_radii_of_a_2d_snapshot) {
  ase_reads_the_snapshot_as_written<2>();
}

BOOST_AUTO_TEST_CASE(ase_reads_cell_tilt_positions_and_radii_of_a_3d_snapshot) {
  ase_reads_the_snapshot_as_written<3>();
}

BOOST_AUTO_TEST_SUITE_END()
