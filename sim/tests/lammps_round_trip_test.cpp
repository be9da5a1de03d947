// The LAMMPS round trip (docs/engines/inertial-soft.md § Beyond one machine: LAMMPS): one small
// sheared 2D inertial-soft scene (sim/tests/data/lammps-round-trip-2d.toml, N = 256, strain 2),
// run by our engine (summary.json) and exported with `jamscale-sim export --to lammps`, run by
// `mpirun -np 2 lmp` (the domain split over two ranks) and read back with `jamscale-analyze
// lammps`. Both start from the same state, but the flow is chaotic: the two trajectories part
// within a strain of a few 0.01 and the comparison is statistical, of two independent runs of
// one model. μ, p, σ, z, 𝓛 and ε_v must agree within kSigmas combined 1σ block errors, φ to
// round-off (constant volume), and the pressures of the first samples, before the trajectories
// part, within kEarlyRelative. Without lmp or mpirun the test says so and exits 77 (ctest:
// skipped).
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "jamscale/test_support.hpp"

namespace fs = std::filesystem;
using jamscale::testing::run_captured;
using jamscale::testing::slurp;

namespace {

// Six observables compared, each a difference of two independent estimates with block errors
// from 600 correlated samples that are themselves uncertain by ~20-30 % (error_converged is
// false at this length): 4σ keeps a false failure below ~1e-3 per run even when the errors are
// 30 % small. What that resolves: a wrong mass, stiffness, step, rate, a contact list with pairs
// missing or a lever with another normalisation (tens of %); not a dashpot that gives the
// species pairs another e (gran/hooke's one γ_n, e = 0.55/0.50/0.43: 1.4σ off in μ and p when
// measured at every = 0.01, docs/engines/inertial-soft.md), which is why the input sets η per pair
// of types.
constexpr double kSigmas = 4.0;
// φ at constant volume is the same number in both: the box and diameters are copied exactly;
// what is left is round-off of the box edges through LAMMPS's bounding box.
constexpr double kPhiRelative = 1e-12;
// Before the trajectories part, the same state and model give nearly the same numbers: over the
// first kEarlySamples samples (strain 0.03, 1176 steps; LAMMPS dumps every 98 steps, the
// scene's interval is 98.034, so its k-th dump is 0.034 k steps early, 0.4 at the 12th) the
// pressures differed by 1.0e-2 relative at the first sample, then 5.9e-3, 2.6e-3, and 1e-4 to 4e-3
// after it, LAMMPS always a little lower at the start: the two integrators differ in the dashpot,
// which LAMMPS feeds the half-step velocity (first order in dt) and ours the predicted end-of-step
// one (docs), and that matters most while the first contacts form. 2 % is twice the largest: it
// catches a wrong initial state, mass, stiffness, step or stress (the transient's pressure is set
// by them, changes of order one), not the dashpot (gran/hooke's one γ_n changed the pressure at
// strain 0.01 by 7e-4).
constexpr std::size_t kEarlySamples = 12;
constexpr double kEarlyRelative = 2e-2;

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_lammps_round_trip_" + std::to_string(::getpid()));

bool on_path(const std::string& program) {
  return jamscale::testing::shell("command -v " + program + " > /dev/null 2>&1") == 0;
}

}  // namespace

BOOST_AUTO_TEST_CASE(lammps_run_agrees_with_our_engine) {
  for (const char* program : {"lmp", "mpirun"}) {
    if (!on_path(program)) {
      std::printf(
          "SKIP: no %s on PATH (scripts/jamscale installs the Debian packages lammps and "
          "openmpi-bin)\n",
          program);
      std::fflush(stdout);
      std::_Exit(77);
    }
  }
  fs::remove_all(kDir);
  const std::string scene = std::string(JAMSCALE_TEST_DATA) + "/lammps-round-trip-2d.toml";
  const std::string sim = JAMSCALE_SIM_EXE;
  const auto ours = run_captured(sim + " run '" + scene + "' --out ours --quiet", kDir);
  BOOST_TEST_REQUIRE(ours.exit_code == 0, ours.err);
  const auto exported =
      run_captured(sim + " export --to lammps '" + scene + "' --out lammps", kDir);
  BOOST_TEST_REQUIRE(exported.exit_code == 0, exported.err);
  // OpenMPI refuses root without these (CI runs as root).
  const auto lmp = run_captured(
      "cd lammps && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 "
      "mpirun --oversubscribe -np 2 lmp -in in.lammps -log log.lammps -screen none",
      kDir);
  BOOST_TEST_REQUIRE(lmp.exit_code == 0, lmp.err + slurp(kDir / "lammps" / "log.lammps"));
  const auto analyzed =
      run_captured(std::string(JAMSCALE_ANALYZE_EXE) + " lammps lammps --format json", kDir);
  BOOST_TEST_REQUIRE(analyzed.exit_code == 0, analyzed.err);

  const auto summary = nlohmann::json::parse(slurp(kDir / "ours" / "summary.json"));
  const auto theirs = nlohmann::json::parse(analyzed.out);
  // The dumps come every whole number of steps nearest the scene's interval: the same count of
  // averaged samples, give or take the last one.
  BOOST_TEST(std::abs(theirs.at("averaged_samples").get<double>() -
                      summary.at("observables").at("mu").at("samples").get<double>()) <= 1.0);
  // The pressure from the dumped contacts and velocities against LAMMPS's own global stress: the
  // dumps hold every contact. They differ by the dashpot's velocities only (LAMMPS's virial uses
  // the half-step velocities of its force call, the dump the full-step ones): 1 % bounds it.
  BOOST_TEST(theirs.at("stress_mismatch").get<double>() < 1e-2);
  for (const char* name : {"mu", "pressure", "coordination", "lever", "shear_stress",
                           "velocity_decorrelation_strain"}) {
    const auto& a = summary.at("observables").at(name);
    const auto& b = theirs.at("observables").at(name);
    BOOST_TEST_REQUIRE((a.at("mean").is_number() && a.at("error").is_number()), name << ": " << a);
    BOOST_TEST_REQUIRE((b.at("mean").is_number() && b.at("error").is_number()), name << ": " << b);
    const double ma = a.at("mean"), mb = b.at("mean"), ea = a.at("error"), eb = b.at("error");
    const double combined = std::hypot(ea, eb);
    const double z = std::abs(ma - mb) / combined;
    std::printf("%-14s ours %.6g +- %.3g  lammps %.6g +- %.3g  |diff| = %.2f sigma\n", name, ma, ea,
                mb, eb, z);
    BOOST_TEST(z <= kSigmas, name << ": " << ma << " vs " << mb << " (" << z << " sigma)");
  }
  // The first samples of each: timeseries.tsv's first rows, stress.txt's lines after step 0.
  {
    std::istringstream ts(slurp(kDir / "ours" / "timeseries.tsv"));
    std::string line;
    while (std::getline(ts, line) && (line.empty() || line[0] == '#')) {
    }
    std::istringstream header(line);
    std::size_t column = 0;
    for (std::string name; header >> name && name != "pressure";) ++column;
    std::vector<double> ours_p, lammps_p;
    while (ours_p.size() < kEarlySamples && std::getline(ts, line)) {
      std::istringstream row(line);
      std::string value;
      for (std::size_t k = 0; k <= column; ++k) row >> value;
      ours_p.push_back(std::stod(value));
    }
    std::istringstream st(slurp(kDir / "lammps" / "stress.txt"));
    while (lammps_p.size() < kEarlySamples && std::getline(st, line)) {
      if (line.empty() || line[0] == '#') continue;
      long step = 0;
      double p = 0, shear = 0;
      std::istringstream(line) >> step >> p >> shear;
      if (step > 0) lammps_p.push_back(p);
    }
    BOOST_TEST_REQUIRE(ours_p.size() == kEarlySamples);
    BOOST_TEST_REQUIRE(lammps_p.size() == kEarlySamples);
    for (std::size_t k = 0; k < kEarlySamples; ++k) {
      std::printf("sample %zu: pressure ours %.9g, lammps %.9g (%+.2e)\n", k + 1, ours_p[k],
                  lammps_p[k], lammps_p[k] / ours_p[k] - 1);
      BOOST_TEST(lammps_p[k] == ours_p[k], boost::test_tools::tolerance(kEarlyRelative));
    }
  }
  const double phi_a = summary.at("observables").at("packing_fraction").at("mean");
  const double phi_b = theirs.at("observables").at("packing_fraction").at("mean");
  BOOST_TEST(phi_b == phi_a, boost::test_tools::tolerance(kPhiRelative));
  fs::remove_all(kDir);
}
