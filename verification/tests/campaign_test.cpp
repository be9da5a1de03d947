// A campaign keeps a point whose run its engine stopped for a physical reason (jammed,
// collapsed: exit 3 with that status) as an outcome, and fails on any other stop; a run killed
// before it wrote a summary is resumed from its checkpoint by the build that wrote it, and run
// again by another. The simulator is a stand-in script that writes what jamscale-sim writes.
#include <sys/stat.h>
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"
#include "jamscale/sim/state_io.hpp"
#include "jamscale/test_support.hpp"
#include "jamscale/verification/campaign.hpp"

namespace v = jamscale::verification;
namespace fs = std::filesystem;
using jamscale::testing::slurp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_campaign_test_" + std::to_string(::getpid()));

// A stand-in for jamscale-sim: `run SCENE --out DIR --quiet` writes DIR/summary.json with the
// status and exits with the code.
fs::path fake_sim(const std::string& status, int code) {
  fs::create_directories(kDir);
  const fs::path p = kDir / ("sim-" + status + ".sh");
  std::ofstream(p) << "#!/bin/sh\nmkdir -p \"$4\"\nprintf '{\"status\": \"" << status
                   << "\", \"strain_done\": 0.5, \"generated_by\": {\"build_id\": \"x\"}}' > "
                      "\"$4/summary.json\"\n"
                   << "exit " << code << "\n";
  ::chmod(p.c_str(), 0755);
  return p;
}

v::Campaign one_point() {
  v::Campaign c;
  c.id = "test";
  c.tiers[v::Tier::kQuick] = {"[system]\nparticles = {n}\n", {{"p1", {{"n", "4"}}}}};
  return c;
}

// A stand-in for a jamscale-sim that is killed once: each call appends its arguments, and whether
// a checkpoint was there, to DIR/../calls; without --resume it copies `checkpoint` into DIR and
// exits 137 (killed: no summary); with --resume it writes a finished summary.
fs::path killed_once_sim(const fs::path& checkpoint) {
  fs::create_directories(kDir);
  const fs::path p = kDir / "sim-killed-once.sh";
  std::ofstream(p)
      << "#!/bin/sh\nmkdir -p \"$4\"\n"
      << "if [ -f \"$4/checkpoint\" ]; then c=checkpoint; else c=none; fi\n"
      << "echo \"$* $c\" >> \"$4/../calls\"\n"
      << "if [ \"$6\" = --resume ]; then\n"
      << "  printf '{\"status\": \"finished\", \"generated_by\": {\"build_id\": \"x\"}}' > "
         "\"$4/summary.json\"\n  exit 0\nfi\n"
      << "cp '" << checkpoint.string() << "' \"$4/checkpoint\"\nexit 137\n";
  ::chmod(p.c_str(), 0755);
  return p;
}

// A checkpoint whose "build" section names `build_id` (as jamscale-sim's runner writes it).
fs::path checkpoint_of(const std::string& build_id) {
  fs::create_directories(kDir);
  jamscale::sim::CheckpointWriter c;
  c.section("build", 1, "{\"build_id\": \"" + build_id + "\"}");
  const fs::path p = kDir / ("checkpoint-" + build_id);
  std::ofstream(p, std::ios::binary) << c.finish();
  return p;
}

struct Cleanup {
  ~Cleanup() { fs::remove_all(kDir); }
};

}  // namespace

BOOST_FIXTURE_TEST_SUITE(campaign, Cleanup)

BOOST_AUTO_TEST_CASE(a_jammed_or_collapsed_point_is_an_outcome_another_stop_a_failure) {
  for (const char* status : {"jammed", "collapsed"}) {
    const auto r =
        v::run_campaign(one_point(), v::Tier::kQuick, kDir / status, fake_sim(status, 3));
    BOOST_REQUIRE(r.size() == 1u);
    BOOST_TEST(r[0].summary["status"] == status);
  }
  BOOST_CHECK_THROW(
      v::run_campaign(one_point(), v::Tier::kQuick, kDir / "failed", fake_sim("failed", 3)),
      v::VerificationError);
  // Exit 3 without a summary, or another exit code, fails too.
  BOOST_CHECK_THROW(
      v::run_campaign(one_point(), v::Tier::kQuick, kDir / "crash", fake_sim("jammed", 1)),
      v::VerificationError);
}

BOOST_AUTO_TEST_CASE(a_killed_run_is_resumed_from_its_checkpoint_only_by_the_build_that_wrote_it) {
  // The same build: the second campaign resumes the point (--resume, checkpoint kept).
  {
    const fs::path sim = killed_once_sim(kDir / "checkpoint-self");
    fs::copy_file(checkpoint_of(jamscale::cli::executable_build_id(sim)), kDir / "checkpoint-self");
    const fs::path runs = kDir / "same";
    BOOST_CHECK_THROW(v::run_campaign(one_point(), v::Tier::kQuick, runs, sim),
                      v::VerificationError);
    BOOST_TEST(fs::exists(runs / "quick" / "test" / "p1" / "checkpoint"));
    BOOST_TEST(!fs::exists(runs / "quick" / "test" / "p1" / "summary.json"));
    const auto r = v::run_campaign(one_point(), v::Tier::kQuick, runs, sim);
    BOOST_REQUIRE(r.size() == 1u);
    BOOST_TEST(r[0].summary["status"] == "finished");
    std::istringstream calls(slurp(runs / "quick" / "test" / "calls"));
    std::string first, second;
    std::getline(calls, first);
    std::getline(calls, second);
    BOOST_TEST(first.find("--resume") == std::string::npos);
    BOOST_TEST(first.substr(first.size() - 4) == "none");
    BOOST_TEST(second.find("--quiet --resume checkpoint") != std::string::npos, second);
  }
  // Another build's checkpoint: the point starts again from nothing (no --resume, folder emptied).
  {
    const fs::path runs = kDir / "other";
    const fs::path sim = killed_once_sim(checkpoint_of("0123456789abcdef"));
    BOOST_CHECK_THROW(v::run_campaign(one_point(), v::Tier::kQuick, runs, sim),
                      v::VerificationError);
    BOOST_TEST(fs::exists(runs / "quick" / "test" / "p1" / "checkpoint"));
    BOOST_CHECK_THROW(v::run_campaign(one_point(), v::Tier::kQuick, runs, sim),
                      v::VerificationError);
    const std::string calls = slurp(runs / "quick" / "test" / "calls");
    BOOST_TEST(calls.find("--resume") == std::string::npos, calls);
    BOOST_TEST(calls.find("checkpoint\n") == std::string::npos, calls);
  }
}

BOOST_AUTO_TEST_SUITE_END()
