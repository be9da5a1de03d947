// jamscale-sim run under conditions a long campaign meets: two runs at one --out (the folder's
// lock), a checkpoint of another build or engine, the progress line on a terminal and its absence
// in logs. The disk-full and read-only cases are runner_io_test.cpp; kill -9 at random times is
// runner_kill_test.cpp (integration).
#include <boost/test/unit_test.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_support.hpp"
#include "jamscale/sim/state_io.hpp"
#include "runner.hpp"
#include "runner_fixtures.hpp"

namespace fs = std::filesystem;
using jamscale::testing::slurp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_runner_robustness_" + std::to_string(::getpid()));
struct Cleanup {
  ~Cleanup() { fs::remove_all(kDir); }
} cleanup;

std::string exe() {
  return JAMSCALE_SIM_EXE;
}
int sh(const std::string& cmd) {
  return jamscale::testing::shell(cmd);
}

// Waits (up to 20 s) until `p` exists and is not empty.
bool wait_for(const fs::path& p) {
  for (int i = 0; i < 2000; ++i) {
    if (fs::exists(p) && fs::file_size(p) > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runner_robustness)

BOOST_AUTO_TEST_CASE(
    a_second_run_at_the_same_out_is_refused_naming_the_lock_and_pid_and_kill_9_frees_it) {
  // A long run (strain 200: minutes) holds the lock while the second one tries.
  const fs::path scene = jamscale::testing::write_small_scene(kDir, "locked", 200.0, 0.05);
  const fs::path out = kDir / "locked";
  const fs::path pid_file = kDir / "holder.pid";
  BOOST_REQUIRE(sh(exe() + " run " + scene.string() + " --out " + out.string() +
                   " --quiet > /dev/null 2>&1 & echo $! > " + pid_file.string()) == 0);
  BOOST_REQUIRE(wait_for(pid_file));
  const std::string holder = std::to_string(std::stol(slurp(pid_file)));
  BOOST_REQUIRE(wait_for(out / "checkpoint"));  // running, with a checkpoint to resume
  for (const char* resume : {"", " --resume"}) {
    const int rc = sh(exe() + " run " + scene.string() + " --out " + out.string() + resume +
                      " --quiet 2> " + (kDir / "err").string());
    const std::string err = slurp(kDir / "err");
    BOOST_TEST(rc == 2, resume);
    BOOST_TEST(err.find((out / ".lock").string()) != std::string::npos, err);
    BOOST_TEST(err.find("pid " + holder) != std::string::npos, err);
  }
  // The refused runs wrote nothing: the holder's rows are whole lines.
  BOOST_TEST(slurp(out / ".lock") == holder + "\n");
  BOOST_REQUIRE(sh("kill -9 " + holder + "; while kill -0 " + holder +
                   " 2>/dev/null; do sleep 0.01; done") == 0);
  // The kernel dropped the dead holder's lock: a resume takes it (and is stopped by SIGINT).
  const int rc = sh(exe() + " run " + scene.string() + " --out " + out.string() +
                    " --resume --quiet 2> /dev/null & pid=$!; sleep 1; kill -INT $pid; wait $pid");
  BOOST_TEST(rc == 130);
  BOOST_TEST(nlohmann::json::parse(slurp(out / "summary.json"))["status"] == "interrupted");
}

BOOST_AUTO_TEST_CASE(a_checkpoint_of_another_build_or_engine_is_refused_with_the_reason) {
  const fs::path scene = jamscale::testing::write_small_scene(kDir, "builds", 0.3, 0.1);
  const fs::path good = kDir / "builds";
  BOOST_REQUIRE(sh(exe() + " run " + scene.string() + " --out " + good.string() + " --quiet") == 0);
  const std::string expected = slurp(good / "timeseries.tsv");
  // The same checkpoint with another build id in its build section (checksums recomputed).
  const jamscale::sim::CheckpointReader original(slurp(good / "checkpoint"));
  BOOST_REQUIRE(original.has("build"));
  auto build = nlohmann::json::parse(original.bytes("build", 1));
  BOOST_TEST(build["engine"] == "overdamped-soft");
  BOOST_TEST(build["build_id"].get<std::string>().size() == 16u);
  build["build_id"] = "0123456789abcdef";
  jamscale::sim::CheckpointWriter w;
  for (const auto& name : original.names()) {
    w.section(name, original.version(name),
              name == "build" ? build.dump() : original.bytes(name, 1));
  }
  const fs::path other = kDir / "builds-other";
  fs::copy(good, other, fs::copy_options::recursive);
  std::ofstream(other / "checkpoint", std::ios::binary | std::ios::trunc) << w.finish();
  const std::string before = slurp(other / "summary.json");
  int rc = sh(exe() + " run " + scene.string() + " --out " + other.string() +
              " --resume --quiet 2> " + (kDir / "err").string());
  std::string err = slurp(kDir / "err");
  BOOST_TEST(rc == 2);
  BOOST_TEST(err.find("written by another build") != std::string::npos, err);
  BOOST_TEST(err.find("0123456789abcdef") != std::string::npos, err);
  BOOST_TEST(err.find("--allow-other-build") != std::string::npos, err);
  BOOST_TEST((slurp(other / "summary.json") == before), "a refused resume touched summary.json");
  // The override continues it (from its final checkpoint: the rows stay as they were).
  BOOST_TEST(sh(exe() + " run " + scene.string() + " --out " + other.string() +
                " --resume --allow-other-build --quiet") == 0);
  BOOST_TEST((slurp(other / "timeseries.tsv") == expected));

  // Another engine: the scene of the same name under overdamped-hard.
  std::string text = slurp(scene);
  text.replace(text.find("overdamped-soft"), 15, "overdamped-hard");
  text.replace(text.find("pressure = 1e-2"), 15, "pressure = 1e-3");
  const fs::path hard = kDir / "builds-hard.toml";
  std::ofstream(hard) << text;
  rc = sh(exe() + " run " + hard.string() + " --out " + good.string() + " --resume --quiet 2> " +
          (kDir / "err").string());
  err = slurp(kDir / "err");
  BOOST_TEST(rc == 2);
  BOOST_TEST(
      err.find(
          "written by engine 'overdamped-soft', and the scene asks for engine 'overdamped-hard'") !=
          std::string::npos,
      err);
}

BOOST_AUTO_TEST_CASE(the_progress_line_formats_strain_rate_and_time_left) {
  using jamscale::cli::format_duration;  // the progress line of runs and campaigns
                                         // (cli_support.hpp)
  using jamscale::cli::format_progress;
  BOOST_TEST(format_duration(42.4) == "42 s");
  BOOST_TEST(format_duration(200) == "3 min 20 s");
  BOOST_TEST(format_duration(2 * 3600 + 5 * 60 + 1) == "2 h 05 min");
  BOOST_TEST(format_duration(5 * 86400.0) == "5 d 00 h");
  BOOST_TEST(format_duration(-1) == "--");
  BOOST_TEST(format_duration(std::nan("")) == "--");
  BOOST_TEST(format_progress("strain", 1.2, 3, 0.5) == "strain 1.2 / 3 (40%)  0.5/s  4 s left");
  // Not yet a rate (the first redraw): no rate and no time left.
  BOOST_TEST(format_progress("strain", 0, 3, 0) == "strain 0 / 3 (0%)");
  BOOST_TEST(format_progress("collisions per particle", 30, 20, 10) ==
             "collisions per particle 30 / 20 (100%)  10/s  0 s left");
}

BOOST_AUTO_TEST_CASE(progress_goes_to_a_terminal_only_and_never_to_logs_or_under_quiet) {
  const fs::path scene = jamscale::testing::write_small_scene(kDir, "progress", 0.3, 0.1);
  // stderr to a file (a log): nothing but what a log needs, here nothing.
  BOOST_REQUIRE(sh(exe() + " run " + scene.string() + " --out " + (kDir / "p-log").string() +
                   " 2> " + (kDir / "log").string()) == 0);
  BOOST_TEST(slurp(kDir / "log").empty(), slurp(kDir / "log"));
  // On a terminal (script(1) gives the run a pseudo-terminal): the line, redrawn in place.
  if (sh("command -v script > /dev/null") != 0) {
    BOOST_TEST_MESSAGE("script(1) missing (bsdutils): the terminal case is not checked here");
    return;
  }
  for (const char* quiet : {"", " --quiet"}) {
    const fs::path out = kDir / (std::string("p-tty") + (*quiet ? "-quiet" : ""));
    BOOST_REQUIRE(sh("script -qec '" + exe() + " run " + scene.string() + " --out " + out.string() +
                     quiet + "' " + (kDir / "tty").string() + " > /dev/null") == 0);
    const std::string tty = slurp(kDir / "tty");
    if (*quiet) {
      BOOST_TEST(tty.find("strain ") == std::string::npos, tty);
    } else {
      BOOST_TEST(tty.find("\rstrain ") != std::string::npos, tty);
      BOOST_TEST(tty.find(" / 0.3 (") != std::string::npos, tty);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_resume_of_a_run_killed_before_its_first_checkpoint_starts_it_again) {
  const fs::path scene = jamscale::testing::write_small_scene(kDir, "early-kill", 0.3, 0.1);
  const fs::path ref = kDir / "early-ref";
  BOOST_REQUIRE(sh(exe() + " run " + scene.string() + " --out " + ref.string() + " --quiet") == 0);
  // What a run killed after its first rows and before its first checkpoint leaves.
  const fs::path out = kDir / "early-kill";
  fs::create_directories(out);
  const std::string rows = slurp(ref / "timeseries.tsv");
  std::ofstream(out / "timeseries.tsv") << rows.substr(0, rows.size() / 3);
  BOOST_TEST(
      sh(exe() + " run " + scene.string() + " --out " + out.string() + " --resume --quiet") == 0);
  BOOST_TEST((slurp(out / "timeseries.tsv") == rows));
  // Without the start of a run there is nothing to resume.
  BOOST_TEST(sh(exe() + " run " + scene.string() + " --out " + (kDir / "nothing").string() +
                " --resume --quiet 2> /dev/null") == 2);
  BOOST_TEST(!fs::exists(kDir / "nothing"));
}

BOOST_AUTO_TEST_SUITE_END()
