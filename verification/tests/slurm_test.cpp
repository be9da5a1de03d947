// The Slurm executor without a cluster: the array script of --dry-run (one task per missing
// point, the resources, the resume flag), a re-submission that carries only the missing point
// (stand-ins for sbatch and squeue that run the array's tasks in turn), and --collect on a runs
// directory with one point missing (nothing run, nothing written, the point named). The
// simulator is a stand-in script (slurm_integration.sh beside this file does the same on a real
// Slurm); the last case runs the real jamscale-sim for the provenance of its summary.json.
#include <sys/stat.h>
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cli_support.hpp"
#include "jamscale/test_support.hpp"
#include "jamscale/verification/campaign.hpp"
#include "jamscale/verification/claims.hpp"
#include "jamscale/verification/report.hpp"
#include "jamscale/verification/slurm.hpp"

namespace v = jamscale::verification;
namespace fs = std::filesystem;
using jamscale::testing::slurp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_slurm_test_" + std::to_string(::getpid()));

void executable(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  ::chmod(p.c_str(), 0755);
}

// A stand-in for jamscale-sim: `run SCENE --out DIR --quiet [--resume]` appends its arguments
// and JAMSCALE_EXECUTOR to calls.log and writes a completed summary.json (runtime 600 s) with the
// build id of the script itself (kept in the file build-id beside it).
fs::path fake_sim() {
  fs::create_directories(kDir);
  const fs::path p = kDir / "sim.sh";
  executable(p,
             "#!/bin/sh\nd=$(dirname \"$0\")\necho \"$* executor=${JAMSCALE_EXECUTOR:-}\" >> "
             "\"$d/calls.log\"\n"
             "mkdir -p \"$4\"\nprintf '{\"status\": \"completed\", \"runtime_s\": 600, "
             "\"generated_by\": {\"build_id\": \"%s\"}}' \"$(cat \"$d/build-id\")\" > "
             "\"$4/summary.json\"\n");
  std::ofstream(kDir / "build-id") << jamscale::cli::executable_build_id(p);
  return p;
}

// sbatch: saves the script as submitted-K.sh, runs each array task of it in turn, prints a job id.
// squeue: knows no job (every job has left the queue).
v::ExecutorOptions fake_slurm() {
  executable(kDir / "sbatch.sh",
             "#!/bin/sh\nd=$(dirname \"$0\")\nk=$(ls \"$d\" | grep -c '^submitted-')\ncp \"$2\" "
             "\"$d/submitted-$k.sh\"\n"
             "n=$(grep -c '^  [0-9]*) point=' \"$2\")\ni=0\nwhile [ $i -lt $n ]; do "
             "SLURM_ARRAY_TASK_ID=$i bash "
             "\"$2\" > /dev/null; i=$((i+1)); done\necho 4$k\n");
  executable(kDir / "squeue.sh", "#!/bin/sh\nexit 0\n");
  v::ExecutorOptions ex;
  ex.kind = v::ExecutorKind::kSlurm;
  ex.slurm.sbatch = (kDir / "sbatch.sh").string();
  ex.slurm.squeue = (kDir / "squeue.sh").string();
  ex.slurm.poll_s = 0.05;
  return ex;
}

// Three points; work particles x strain = 4, 4, 8 (the cost estimate's input).
v::Campaign three_points() {
  v::Campaign c;
  c.id = "tiny";
  c.tiers[v::Tier::kQuick] = {"[system]\nparticles = {n}\n[drive]\nstrain = 1.0\n",
                              {{"p1", {{"id", "p1"}, {"n", "4"}}},
                               {"p2", {{"id", "p2"}, {"n", "4"}}},
                               {"p3", {{"id", "p3"}, {"n", "8"}}}}};
  return c;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    names.insert(e.path().string() + " " +
                 std::to_string(fs::is_regular_file(e) ? fs::file_size(e) : 0));
  }
  return names;
}

struct Cleanup {
  Cleanup() { fs::remove_all(kDir); }
  ~Cleanup() { fs::remove_all(kDir); }
};

const fs::path kRoot = kDir / "runs" / "quick" / "tiny";

}  // namespace

BOOST_FIXTURE_TEST_SUITE(slurm, Cleanup)

BOOST_AUTO_TEST_CASE(
    dry_run_prints_one_task_per_missing_point_with_resources_and_resume_and_submits_nothing) {
  const fs::path sim = fake_sim();
  v::ExecutorOptions local;
  v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, local);
  // p2 never ran; p3 was interrupted with a checkpoint of this build (resumes).
  fs::remove_all(kRoot / "p2");
  std::ofstream(kRoot / "p3" / "summary.json")
      << "{\"status\": \"interrupted\", \"generated_by\": {\"build_id\": \""
      << slurp(kDir / "build-id") << "\"}}";
  std::ofstream(kRoot / "p3" / "checkpoint") << "x";
  v::ExecutorOptions ex = fake_slurm();
  const auto before = listing(kDir);
  ex.dry_run = true;
  ex.slurm.partition = "debug";
  ex.slurm.cpus_per_task = 2;
  std::ostringstream out;
  ex.script_out = &out;
  try {
    v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
    BOOST_FAIL("a dry run returned results for points that have not run");
  } catch (const v::CampaignIncomplete& e) {
    BOOST_TEST(e.missing == (std::vector<std::string>{"p2", "p3"}), e.what());
    BOOST_TEST(std::string(e.what()).find("--dry-run") != std::string::npos, e.what());
  }
  const std::string script = out.str();
  BOOST_TEST(script.find("#SBATCH --array=0-1\n") != std::string::npos, script);
  BOOST_TEST(count(script, ") point=") == 2u, script);
  BOOST_TEST(script.find("0) point='p2'; scene='" + fs::absolute(kRoot / "p2.toml").string() +
                         "'") != std::string::npos,
             script);
  BOOST_TEST(script.find("point='p1'") == std::string::npos, script);
  // The resume flag: p3 has a checkpoint, p2 has not.
  BOOST_TEST(script.find("log='" + fs::absolute(kRoot / "p2.log").string() + "'; resume='' ;;") !=
                 std::string::npos,
             script);
  BOOST_TEST(script.find("1) point='p3'") != std::string::npos, script);
  BOOST_TEST(script.find("resume=--resume ;;") != std::string::npos, script);
  // Resources: the cost estimate from p1 (600 s for work 4) for p3 (work 8): 3 x 1200 s = 60 min.
  BOOST_TEST(script.find("#SBATCH --time=60\n") != std::string::npos, script);
  BOOST_TEST(script.find("#SBATCH --partition=debug\n") != std::string::npos, script);
  BOOST_TEST(script.find("#SBATCH --cpus-per-task=2\n") != std::string::npos, script);
  BOOST_TEST(script.find("export JAMSCALE_EXECUTOR=slurm\n") != std::string::npos, script);
  // Nothing submitted, nothing written.
  BOOST_TEST(!fs::exists(kDir / "submitted-0.sh"));
  BOOST_TEST((listing(kDir) == before));

  // The script itself runs its task's point with the flag: task 1 is p3, resumed.
  const fs::path file = kDir / "array.sh";
  std::ofstream(file) << script.substr(script.find("#!/bin/bash"));
  BOOST_REQUIRE(std::system(("SLURM_ARRAY_TASK_ID=1 bash '" + file.string() + "'").c_str()) == 0);
  const std::string calls = slurp(kDir / "calls.log");
  BOOST_TEST(calls.find("run " + fs::absolute(kRoot / "p3.toml").string() + " --out " +
                        fs::absolute(kRoot / "p3").string() +
                        " --quiet --resume executor=slurm\n") != std::string::npos,
             calls);
  // A task Slurm requeued resumes what its first attempt checkpointed: task 0 (p2, submitted
  // fresh) with a checkpoint in its folder resumes only when SLURM_RESTART_COUNT > 0.
  fs::create_directories(kRoot / "p2");
  std::ofstream(kRoot / "p2" / "checkpoint") << "x";
  const std::string p2_call = "run " + fs::absolute(kRoot / "p2.toml").string() + " --out " +
                              fs::absolute(kRoot / "p2").string() + " --quiet";
  BOOST_REQUIRE(std::system(("SLURM_ARRAY_TASK_ID=0 bash '" + file.string() + "'").c_str()) == 0);
  BOOST_TEST(slurp(kDir / "calls.log").find(p2_call + " executor=slurm\n") != std::string::npos,
             slurp(kDir / "calls.log"));
  BOOST_REQUIRE(std::system(("SLURM_ARRAY_TASK_ID=0 SLURM_RESTART_COUNT=1 bash '" + file.string() +
                             "' > /dev/null")
                                .c_str()) == 0);
  BOOST_TEST(
      slurp(kDir / "calls.log").find(p2_call + " --resume executor=slurm\n") != std::string::npos,
      slurp(kDir / "calls.log"));
  // A task index the array does not have is refused.
  BOOST_TEST(
      std::system(("SLURM_ARRAY_TASK_ID=2 bash '" + file.string() + "' 2>/dev/null").c_str()) != 0);
}

BOOST_AUTO_TEST_CASE(
    the_time_limit_is_the_default_without_a_finished_point_or_the_option_when_set) {
  v::SlurmOptions o;
  BOOST_TEST(v::slurm_time_limit({8.0}, {}, o).time == std::to_string(v::kDefaultSlurmTimeMinutes));
  // A fast campaign still gets 10 minutes: 3 x 1 s would be below Slurm's scheduling granularity.
  BOOST_TEST(v::slurm_time_limit({1.0}, {{1.0, 1.0}}, o).time == "10");
  o.time = "1-00:00:00";
  BOOST_TEST(v::slurm_time_limit({8.0}, {{4.0, 600.0}}, o).time == "1-00:00:00");
}

BOOST_AUTO_TEST_CASE(a_resubmission_carries_only_the_missing_point) {
  const fs::path sim = fake_sim();
  const v::ExecutorOptions ex = fake_slurm();
  const auto first = v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
  BOOST_REQUIRE(first.size() == 3u);
  for (const auto& p : first) BOOST_TEST((p.summary["status"] == "completed"), p.id);
  BOOST_TEST(count(slurp(kDir / "submitted-0.sh"), ") point=") == 3u);
  BOOST_TEST(count(slurp(kDir / "calls.log"), "executor=slurm") == 3u);

  fs::remove_all(kRoot / "p2");  // a task that died (scancel, a node lost)
  const auto again = v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
  const std::string second = slurp(kDir / "submitted-1.sh");
  BOOST_TEST(count(second, ") point=") == 1u, second);
  BOOST_TEST(second.find("0) point='p2'") != std::string::npos, second);
  BOOST_TEST(count(slurp(kDir / "calls.log"), "executor=slurm") == 4u);
  BOOST_TEST(again[0].reused);
  BOOST_TEST(!again[1].reused);
  BOOST_TEST(again[2].reused);
  // Everything finished: a third call submits nothing.
  v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
  BOOST_TEST(!fs::exists(kDir / "submitted-2.sh"));
}

// A task that fails leaves no summary.json: the error names each point with what sacct says of its
// task (state and exit code) and its two logs, or why sacct could not say (no accounting).
BOOST_AUTO_TEST_CASE(a_failed_task_is_reported_with_its_slurm_state_and_logs) {
  fs::create_directories(kDir);
  const fs::path sim = kDir / "failing-sim.sh";
  executable(sim, "#!/bin/sh\nexit 3\n");
  v::ExecutorOptions ex = fake_slurm();
  // Job 40 (the fake sbatch's first id): the array's own record, then its three tasks.
  executable(kDir / "sacct.sh",
             "#!/bin/sh\nprintf '40_[0-2]|FAILED|3:0\\n40_0|FAILED|3:0\\n40_1|COMPLETED|0:0\\n"
             "40_2|TIMEOUT|0:15\\n'\n");
  ex.slurm.sacct = (kDir / "sacct.sh").string();
  auto failure = [&] {
    try {
      v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
    } catch (const v::VerificationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string first = failure();
  const std::string job0 = (kRoot / "slurm-40_0.out").string();
  BOOST_TEST(first.find("p1 (no summary.json; Slurm: FAILED, exit 3:0, see " +
                        (kRoot / "p1.log").string() + " and " + job0 + ")") != std::string::npos,
             first);
  BOOST_TEST(first.find("p2 (no summary.json; Slurm: COMPLETED, exit 0:0") != std::string::npos,
             first);
  BOOST_TEST(first.find("p3 (no summary.json; Slurm: TIMEOUT, exit 0:15, see") != std::string::npos,
             first);
  BOOST_TEST(first.find((kRoot / "slurm-40_2.out").string()) != std::string::npos, first);
  // No accounting on the cluster: sacct refuses, and the error says so (job 41, resubmitted).
  executable(kDir / "sacct.sh",
             "#!/bin/sh\necho 'Slurm accounting storage is disabled' >&2\nexit 1\n");
  const std::string second = failure();
  BOOST_TEST(second.find("p1 (no summary.json; Slurm: unknown (sacct exit 1: Slurm accounting "
                         "storage is disabled), see") != std::string::npos,
             second);
  BOOST_TEST(second.find((kRoot / "slurm-41_0.out").string()) != std::string::npos, second);
}

BOOST_AUTO_TEST_CASE(collect_names_the_missing_point_runs_nothing_and_writes_nothing) {
  const fs::path sim = fake_sim();
  v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, v::ExecutorOptions{});
  fs::remove_all(kRoot / "p2");
  const auto before = listing(kDir);
  v::ExecutorOptions ex;
  ex.collect = true;
  try {
    v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
    BOOST_FAIL("--collect returned results for a campaign with a missing point");
  } catch (const v::CampaignIncomplete& e) {
    BOOST_TEST(e.missing == std::vector<std::string>{"p2"});
    BOOST_TEST(e.campaign == "tiny");
    BOOST_TEST(
        std::string(e.what()) ==
        "campaign 'tiny' (quick): 1 of 3 point(s) not finished: p2 (--collect runs nothing)");
  }
  BOOST_TEST((listing(kDir) == before));  // no run (calls.log unchanged), no folder, no lock
  // A campaign that has never run at all: every point missing, and still nothing created.
  try {
    v::run_campaign(three_points(), v::Tier::kQuick, kDir / "elsewhere", sim, ex);
    BOOST_FAIL("--collect returned results for a campaign that never ran");
  } catch (const v::CampaignIncomplete& e) {
    BOOST_TEST(e.missing.size() == 3u);
  }
  BOOST_TEST(!fs::exists(kDir / "elsewhere"));
  // Every point back: --collect returns them all, reused.
  v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, v::ExecutorOptions{});
  const auto all = v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, ex);
  BOOST_TEST(all.size() == 3u);
  for (const auto& p : all) BOOST_TEST(p.reused, p.id);
}

BOOST_AUTO_TEST_CASE(a_claim_with_a_missing_point_is_not_run_and_its_row_names_the_point) {
  const fs::path sim = fake_sim();
  v::run_campaign(three_points(), v::Tier::kQuick, kDir / "runs", sim, v::ExecutorOptions{});
  fs::remove_all(kRoot / "p3");
  const fs::path claims = kDir / "claims.toml";
  std::ofstream(claims) << "[[claim]]\nid = \"tiny.check\"\nkind = \"check\"\nrelation = \"r\"\n"
                           "paper_ref = \"p\"\npredicts = []\nliterature = \"\"\nneeds = \"n\"\n"
                           "[claim.check]\nexpected = 1.0\ntolerance = 0.5\nreason = \"a test\"\n"
                           "[claim.quick]\ncampaign = \"tiny\"\npoints = [\"p1\", \"p2\", \"p3\"]\n"
                           "x = \"power_dissipated\"\ny = \"power_injected\"\nmodel = \"ratio\"\n"
                           "measure = \"exponent\"\n";
  const auto claim = v::load_claims(claims).at(0);
  const v::VerifyContext ctx{{{"tiny", three_points()}}, kDir / "runs", sim};
  v::ExecutorOptions collect;
  collect.collect = true;
  v::set_campaign_executor(collect);
  const auto rows = v::evaluate_claim(claim, v::Tier::kQuick, 0.4, ctx);
  v::set_campaign_executor(v::ExecutorOptions{});
  BOOST_REQUIRE(rows.size() == 1u);
  BOOST_TEST((rows[0].verdict == v::Verdict::kNotRun));
  BOOST_TEST(rows[0].reason ==
             "not run: campaign 'tiny' (quick): 1 of 3 point(s) not finished: p3 (--collect runs "
             "nothing)");
  BOOST_TEST(rows[0].extra["missing_points"] == nlohmann::json::array({"p3"}));
  // Not an evaluation failure: jamscale-verify does not exit 1 for it.
  BOOST_TEST(!rows[0].extra.value("evaluation_failed", false));
}

// The provenance of the real jamscale-sim's summary (sim/app/runner.cpp generated_by): the
// scene file's hash, the host, the executor from JAMSCALE_EXECUTOR ("local" when unset).
BOOST_AUTO_TEST_CASE(a_summary_records_scene_hash_host_and_executor) {
  fs::create_directories(kDir);
  const fs::path scene = kDir / "tiny.toml";
  std::ofstream(scene)
      << "name = \"tiny\"\n[system]\ndimension = 2\nparticles = 16\nseed = 1\n"
         "[model]\nengine = \"overdamped-soft\"\nstiffness = 1.0\ndrag = 1.0\n"
         "[drive]\ncontrol = \"pressure\"\npressure = 1e-3\nviscous_number = 4e-2\n"
         "strain = 0.02\ntransient = 0.01\n[measure]\nevery = 4e-3\nobservables = [\"stress\"]\n";
  const std::string sim = JAMSCALE_SIM_EXE;
  auto run = [&](const std::string& env, const std::string& out) {
    const std::string cmd = env + " '" + sim + "' run '" + scene.string() + "' --out '" +
                            (kDir / out).string() + "' --quiet > /dev/null 2>&1";
    BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, cmd);
    return nlohmann::json::parse(slurp(kDir / out / "summary.json"))["generated_by"];
  };
  const auto local = run("env -u JAMSCALE_EXECUTOR", "a");
  const auto slurm = run("JAMSCALE_EXECUTOR=slurm", "b");
  char host[256] = {};
  BOOST_REQUIRE(::gethostname(host, sizeof host - 1) == 0);
  BOOST_TEST(local["executor"] == "local");
  BOOST_TEST(slurm["executor"] == "slurm");
  BOOST_TEST(local["host"] == std::string(host));
  BOOST_TEST(local["scene_hash"] == jamscale::cli::executable_build_id(scene));
  BOOST_TEST(slurm["scene_hash"] == local["scene_hash"]);
  // One byte more in the scene file (a comment): another hash.
  std::ofstream(scene, std::ios::app) << "#\n";
  BOOST_TEST(run("", "c")["scene_hash"] != local["scene_hash"]);
}

BOOST_AUTO_TEST_SUITE_END()
