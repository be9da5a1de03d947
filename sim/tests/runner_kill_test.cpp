// kill -9 at random points: 30 runs of one short scene (checkpoints every 0.02 of strain), each
// killed at a time drawn from a fixed seed (uniform over the uninterrupted run's wall time, so
// before the first checkpoint, inside a checkpoint write, or after the end), then resumed with
// --resume (killed again at a random time in half of the trials), then resumed once more, which
// must complete (a run killed before it made its folder is started afresh instead). Every time
// the final timeseries.tsv must be byte-identical to the uninterrupted run's and summary.json's
// observables equal. About 30 s: label integration (not run under ASan).
#include <boost/test/unit_test.hpp>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "runner_fixtures.hpp"

namespace fs = std::filesystem;
using jamscale::testing::slurp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_runner_kill_" + std::to_string(::getpid()));
struct Cleanup {
  ~Cleanup() { fs::remove_all(kDir); }
} cleanup;

const std::string kExe = JAMSCALE_SIM_EXE;

// Starts `argv` and kills it with SIGKILL after `delay` (if it still runs); the exit code, or
// 128 + 9 when killed.
int run_and_kill(const std::vector<std::string>& argv, std::chrono::microseconds delay) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* e = std::freopen("/dev/null", "w", stderr);
    (void)e;
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  const auto until = std::chrono::steady_clock::now() + delay;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

BOOST_AUTO_TEST_CASE(kill_9_at_30_random_times_then_resume_gives_the_uninterrupted_run) {
  const fs::path scene = jamscale::testing::write_small_scene(kDir, "kill", 0.5, 0.02);
  const fs::path ref = kDir / "ref";
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_REQUIRE(
      jamscale::testing::run_child({kExe, "run", scene.string(), "--out", ref.string(), "--quiet"},
                                   kDir / "ref.err", [] {}) == 0);
  const auto full =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
  const std::string rows = slurp(ref / "timeseries.tsv");
  const auto observables = nlohmann::json::parse(slurp(ref / "summary.json"))["observables"];
  std::mt19937_64 rng(18);  // issue 18: the same kill times on every machine of the same speed
  std::uniform_int_distribution<long> when(0, full.count());
  int killed = 0, killed_resumes = 0, before_first_checkpoint = 0;  // reported, and killed checked
  for (int trial = 0; trial < 30; ++trial) {
    const fs::path out = kDir / ("kill-" + std::to_string(trial));
    const std::vector<std::string> fresh{kExe,    "run",        scene.string(),
                                         "--out", out.string(), "--quiet"};
    std::vector<std::string> resume = fresh;
    resume.push_back("--resume");
    if (run_and_kill(fresh, std::chrono::microseconds(when(rng))) == 128 + 9) {
      ++killed;
      if (!fs::exists(out / "checkpoint")) ++before_first_checkpoint;
    }
    const bool kill_again = trial % 2 == 1;
    if (kill_again && run_and_kill(resume, std::chrono::microseconds(when(rng))) == 128 + 9)
      ++killed_resumes;
    int rc = -1;
    // Killed before it made its folder: nothing to resume, so it is started again.
    rc = jamscale::testing::run_child(fs::exists(out) ? resume : fresh, kDir / "resume.err", [] {});
    BOOST_TEST(rc == 0, "trial " << trial << ": " << slurp(kDir / "resume.err"));
    BOOST_TEST((slurp(out / "timeseries.tsv") == rows),
               "trial " << trial << ": the timeseries differs");
    const auto summary = nlohmann::json::parse(slurp(out / "summary.json"), nullptr, false);
    BOOST_TEST(summary["status"] == "completed", "trial " << trial);
    BOOST_TEST((summary["observables"] == observables),
               "trial " << trial << ": the observables differ");
    BOOST_TEST(jamscale::testing::no_temporaries(out), "trial " << trial);
  }
  BOOST_TEST_MESSAGE("killed " << killed << " of 30 first runs (" << before_first_checkpoint
                               << " before their first checkpoint) and " << killed_resumes
                               << " resumes; run of " << full.count() / 1000 << " ms");
  // Most draws fall inside the run: a test that killed nothing would test nothing.
  BOOST_TEST(killed >= 15);
}
