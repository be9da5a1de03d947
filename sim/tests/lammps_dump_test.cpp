// The reader of a LAMMPS round trip's dumps (sim/app/lammps_dump.hpp) and `jamscale-analyze
// lammps` on a tiny hand-written run: six disks, two frames after step 0, in a tilted cell.
// Particles 1-4 overlap pairwise (a square of side 0.7, diagonals 0.99: six contacts, each disk
// three, so none is a rattler in 2D), 5 and 6 touch across the y boundary through the tilt (found
// only with the Lees-Edwards image: both are rattlers); disk 2 moves at 0.2 in y against the
// affine flow. The values below are worked by hand from that. A dump with a word where a number
// belongs, or without a column, is refused naming the file and line (exit 2 from the tool).
#include <unistd.h>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "jamscale/test_support.hpp"
#include "lammps_dump.hpp"

namespace fs = std::filesystem;
namespace app = jamscale::simapp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_lammps_dump_test_" + std::to_string(::getpid()));

constexpr double kRate = 0.1;

std::string box_and_header(long step, const std::string& count_item, std::size_t rows) {
  return "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: " + count_item + "\n" +
         std::to_string(rows) +
         "\nITEM: BOX BOUNDS xy xz yz pp pp pp\n0 10.5 0.5\n0 10 0\n-0.5 0.5 0\n";
}

// One atoms frame: affine velocities ε̇ y, disk 2 with v_y = 0.2 on top (ids out of order: the
// reader sorts by id).
std::string atoms_frame(long step, const std::string& bad_row = "") {
  const double xy[6][2] = {{1, 1}, {1.7, 1}, {1, 1.7}, {1.7, 1.7}, {5, 0.2}, {5.5, 9.5}};
  std::string s = box_and_header(step, "NUMBER OF ATOMS", 6) +
                  "ITEM: ATOMS id type diameter mass x y z vx vy vz\n";
  for (int k = 5; k >= 0; --k) {
    const double vy = k == 1 ? 0.2 : 0.0;
    char row[256];
    std::snprintf(row, sizeof row, "%d 1 1 0.78539816339744828 %.17g %.17g 0 %.17g %.17g 0\n",
                  k + 1, xy[k][0], xy[k][1], kRate * xy[k][1], vy);
    s += (k == 2 && !bad_row.empty()) ? bad_row + "\n" : std::string(row);
  }
  return s;
}

std::string contacts_frame(long step) {
  // dist and force; the pair 5-6 is listed as LAMMPS does, once.
  return box_and_header(step, "NUMBER OF ENTRIES", 7) +
         "ITEM: ENTRIES c_contact_ids[1] c_contact_ids[2] c_contact_force[1] "
         "c_contact_force[2]\n"
         "1 2 0.7 30\n1 3 0.7 30\n2 4 0.7 30\n3 4 0.7 30\n1 4 0.99 1\n3 2 0.99 1\n6 5 0.7 30\n";
}

void write_run(const fs::path& dir, const std::string& bad_atom_row = "",
               const std::string& contacts_override = "") {
  fs::create_directories(dir);
  std::ofstream(dir / "jamscale-export.json")
      << R"({"dimension": 2, "particles": 6, "shear_rate": 0.1, "dt": 0.01, "steps": 20,
            "dump_every": 10, "every": 0.01, "transient": 0, "strain": 0.02, "error_blocks": 4})";
  std::ofstream(dir / "atoms.dump")
      << atoms_frame(0) << atoms_frame(10, bad_atom_row) << atoms_frame(20);
  std::ofstream(dir / "contacts.dump")
      << contacts_frame(0) << (contacts_override.empty() ? contacts_frame(10) : contacts_override)
      << contacts_frame(20);
  std::ofstream(dir / "stress.txt") << "# step pressure shear_stress\n10 1.5 0.3\n20 2.5 0.7\n";
}

jamscale::testing::CommandResult analyze(const fs::path& dir, const std::string& format) {
  return jamscale::testing::run_captured(
      std::string(JAMSCALE_ANALYZE_EXE) + " lammps '" + dir.string() + "' --format " + format,
      kDir);
}

struct Cleanup {
  ~Cleanup() { fs::remove_all(kDir); }
};

}  // namespace

BOOST_AUTO_TEST_CASE(reads_a_hand_written_run) {
  Cleanup cleanup;
  write_run(kDir / "good");
  const app::LammpsRunSeries run = app::read_lammps_run(kDir / "good");
  BOOST_TEST(run.dimension == 2);
  BOOST_TEST(run.particles == 6u);
  // Step 0 is the initial state, not a sample (the runner's samples start at every).
  BOOST_TEST(run.steps.size() == 2u);
  BOOST_TEST(run.strain.at(1) == 0.02, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(run.first_averaged == 1u);
  const auto at = [&](const std::string& name) { return run.series.at(name).at(0); };
  // Round-off tolerance: every value is a few operations on exact inputs.
  const auto tol = boost::test_tools::tolerance(1e-12);
  // φ = 6 (π/4) / (10.5 − 0.5)·10: the box edges come back from the tilted bounding box.
  BOOST_TEST(at("packing_fraction") == 6 * std::numbers::pi / 4 / 100, tol);
  // Six contacts among four non-rattlers: z = 2·6/4 = 3; disks 5 and 6 are rattlers.
  BOOST_TEST(at("coordination") == 3.0, tol);
  BOOST_TEST(at("rattler_fraction") == 2.0 / 6.0, tol);
  // The pair 5-6 across the tilted boundary: overlap 1 − 0.7 = 0.3 (the largest).
  BOOST_TEST(at("max_overlap") == 0.3, tol);
  // Lever: V_r² = 0.2² for the three contacts of disk 2, 0 for the other four (the pair 5-6
  // moves affinely across the boundary): √(3·0.04/7) / (ε̇ ⟨d⟩).
  BOOST_TEST(at("lever") == std::sqrt(3 * 0.04 / 7) / kRate, tol);
  // p and σ are LAMMPS's (stress.txt), μ their ratio.
  BOOST_TEST(at("pressure") == 1.5);
  BOOST_TEST(at("shear_stress") == 0.3);
  BOOST_TEST(run.series.at("mu").at(1) == 0.7 / 2.5, tol);
  BOOST_TEST(run.estimators.at("mu").kind == "ratio-of-means");
  BOOST_TEST(run.estimators.at("lever").kind == "rms");
  BOOST_TEST(run.estimators.at("coordination").kind == "mean");

  const auto r = analyze(kDir / "good", "json");
  BOOST_TEST_REQUIRE(r.exit_code == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  BOOST_TEST(j.at("averaged_samples") == 2);
  // ⟨σ⟩/⟨p⟩ = 1.0/4.0 over the two frames, not the mean of the two ratios.
  BOOST_TEST(j.at("observables").at("mu").at("mean").get<double>() == 0.25, tol);
  BOOST_TEST(j.at("observables").at("coordination").at("mean").get<double>() == 3.0, tol);
}

BOOST_AUTO_TEST_CASE(refuses_malformed_dumps_naming_file_and_line) {
  Cleanup cleanup;
  write_run(kDir / "word", "3 1 1 0.785 abc 1.7 0 0.17 0 0");
  const auto r = analyze(kDir / "word", "text");
  BOOST_TEST(r.exit_code == 2);
  // Frame 0 has 9 + 6 lines, frame 10's atom rows start at 25; disk 3 is the fourth row.
  BOOST_TEST(r.err.find("atoms.dump:28: atom row: 'abc' is not a number") != std::string::npos,
             r.err);
  BOOST_TEST(r.out.empty());

  write_run(kDir / "column", "",
            box_and_header(10, "NUMBER OF ENTRIES", 1) +
                "ITEM: ENTRIES c_contact_ids[1] c_contact_ids[2]\n1 2\n");
  const auto c = analyze(kDir / "column", "json");
  BOOST_TEST(c.exit_code == 2);
  BOOST_TEST(c.err.find("contacts.dump:25: no column 'c_contact_force[2]'") != std::string::npos,
             c.err);

  BOOST_CHECK_THROW(app::read_lammps_run(kDir / "missing"), app::LammpsDumpError);
  const auto m = analyze(kDir / "missing", "text");
  BOOST_TEST(m.exit_code == 2);
  BOOST_TEST(m.err.find("jamscale-export.json: cannot be opened") != std::string::npos, m.err);
}
