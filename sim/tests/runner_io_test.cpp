// jamscale-sim run when its output cannot be written: a full disk (a small tmpfs where the
// container allows mounting one: ENOSPC; else RLIMIT_FSIZE with SIGXFSZ ignored, which gives
// EFBIG on the write that crosses the limit) and a read-only output folder (a read-only bind
// mount; else the run as user nobody, for whom the root-owned folder is not writable). Each must
// end with exit 2 (runner.hpp kExitCannotWrite), a message naming the path, the call and the
// system's reason, no temporary left, and the last checkpoint intact: resumed with room again,
// the run ends with the uninterrupted run's timeseries.tsv. A condition that cannot be set up
// here makes the test exit 77 (SKIP) saying which.
#include <pwd.h>
#include <sys/mount.h>
#include <sys/resource.h>

#include <boost/test/unit_test.hpp>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "jamscale/sim/state_io.hpp"
#include "runner_fixtures.hpp"

namespace fs = std::filesystem;
using jamscale::testing::run_child;
using jamscale::testing::slurp;

namespace {

const fs::path kDir =
    fs::temp_directory_path() / ("jamscale_runner_io_" + std::to_string(::getpid()));
struct Cleanup {
  ~Cleanup() {
    ::umount2((kDir / "small").c_str(), MNT_DETACH);
    ::umount2((kDir / "ro").c_str(), MNT_DETACH);
    fs::remove_all(kDir);
  }
} cleanup;

const std::string kExe = JAMSCALE_SIM_EXE;

void skip(const std::string& why) {
  std::cerr << "SKIP: " << why << "\n";
  std::exit(77);
}

// The uninterrupted run's rows (strain 0.6, a checkpoint every 0.1).
const fs::path& scene() {
  static const fs::path s = jamscale::testing::write_small_scene(kDir, "io", 0.6, 0.1);
  return s;
}
const std::string& reference_rows() {
  static const std::string rows = [] {
    const fs::path ref = kDir / "ref";
    BOOST_REQUIRE(run_child({kExe, "run", scene().string(), "--out", ref.string(), "--quiet"},
                            kDir / "ref.err", [] {}) == 0);
    return slurp(ref / "timeseries.tsv");
  }();
  return rows;
}

// After a failed write: exit 2, the message, no temporary, a loadable checkpoint; then resumed
// where there is room, the uninterrupted rows.
void check_failed_then_resumed(int rc, const fs::path& out, const fs::path& err_file,
                               const std::string& reason, const fs::path& roomy) {
  const std::string err = slurp(err_file);
  BOOST_TEST(rc == 2, err);
  BOOST_TEST(err.find("jamscale-sim: error: cannot write " + out.string()) != std::string::npos,
             err);
  BOOST_TEST(err.find(reason) != std::string::npos, err);
  BOOST_TEST(jamscale::testing::no_temporaries(out));
  BOOST_REQUIRE_MESSAGE(fs::exists(out / "checkpoint"),
                        "no checkpoint before the failure: " << err);
  BOOST_CHECK_NO_THROW(jamscale::sim::CheckpointReader(slurp(out / "checkpoint")));
  BOOST_TEST(!fs::exists(out / "summary.json"));
  fs::copy(out, roomy, fs::copy_options::recursive);
  BOOST_TEST(
      run_child({kExe, "run", scene().string(), "--out", roomy.string(), "--resume", "--quiet"},
                kDir / "resume.err", [] {}) == 0,
      slurp(kDir / "resume.err"));
  BOOST_TEST((slurp(roomy / "timeseries.tsv") == reference_rows()), "the resumed rows differ");
  BOOST_TEST(nlohmann::json::parse(slurp(roomy / "summary.json"))["status"] == "completed");
}

}  // namespace

BOOST_AUTO_TEST_SUITE(runner_io)

BOOST_AUTO_TEST_CASE(
    a_full_disk_stops_the_run_with_the_path_and_reason_and_keeps_the_last_checkpoint) {
  // tmpfs: the first checkpoint (about 50 kB, nearly its final size: the accumulators' buffers)
  // fits beside the first rows and a snapshot; the second, written beside the first before the
  // rename, does not. RLIMIT_FSIZE limits each file: 4/5 of the rows stops timeseries.tsv.
  const std::size_t rows = reference_rows().size();  // runs the reference first
  const std::size_t room = fs::file_size(kDir / "ref" / "checkpoint") * 3 / 2 + rows + 16384;
  const fs::path small = kDir / "small";
  fs::create_directories(small);
  const std::string options = "size=" + std::to_string(room);
  // JAMSCALE_TEST_NO_MOUNT=1 takes the fallbacks (to check them where mounting works).
  const bool tmpfs = !std::getenv("JAMSCALE_TEST_NO_MOUNT") &&
                     ::mount("tmpfs", small.c_str(), "tmpfs", 0, options.c_str()) == 0;
  const fs::path out = small / "run";
  int rc;
  if (tmpfs) {
    BOOST_TEST_MESSAGE("full disk: a tmpfs of " << room << " bytes (ENOSPC)");
    rc = run_child({kExe, "run", scene().string(), "--out", out.string(), "--quiet"},
                   kDir / "full.err", [] {});
  } else {
    const std::size_t limit = rows * 4 / 5;
    BOOST_TEST_MESSAGE("full disk: mount refused here; RLIMIT_FSIZE of "
                       << limit << " bytes instead (EFBIG)");
    rc = run_child({kExe, "run", scene().string(), "--out", out.string(), "--quiet"},
                   kDir / "full.err", [limit] {
                     std::signal(SIGXFSZ, SIG_IGN);
                     const rlimit l{rlim_t(limit), rlim_t(limit)};
                     ::setrlimit(RLIMIT_FSIZE, &l);
                   });
  }
  check_failed_then_resumed(rc, out, kDir / "full.err",
                            tmpfs ? "No space left on device" : "File too large",
                            kDir / "full-resumed");
}

BOOST_AUTO_TEST_CASE(
    a_read_only_output_folder_is_refused_with_the_path_and_reason_and_the_checkpoint_kept) {
  // A long run (strain 20: seconds) interrupted once it has a checkpoint, whose folder then
  // became read-only.
  const fs::path long_scene = jamscale::testing::write_small_scene(kDir, "io-long", 20.0, 0.1);
  const fs::path ro = kDir / "ro";
  const fs::path out = ro / "run";
  fs::create_directories(out);
  const std::string interrupt_once_checkpointed =
      " --quiet 2> /dev/null & pid=$!; i=0; while [ ! -f " + (out / "checkpoint").string() +
      " ] && [ $i -lt 2000 ]; do sleep 0.01; i=$((i+1)); done; sleep 0.1; kill -INT $pid; wait "
      "$pid";
  {
    const int rc = jamscale::testing::shell(kExe + " run " + long_scene.string() + " --out " +
                                            out.string() + interrupt_once_checkpointed);
    BOOST_REQUIRE_MESSAGE(rc == 130, "the run to make read-only was not interrupted: exit " << rc);
  }
  const double interrupted_at =
      nlohmann::json::parse(slurp(out / "summary.json"))["strain_done"].get<double>();
  const std::string checkpoint = slurp(out / "checkpoint");
  fs::remove(out / "summary.json");
  bool bind = !std::getenv("JAMSCALE_TEST_NO_MOUNT") &&
              ::mount(ro.c_str(), ro.c_str(), nullptr, MS_BIND, nullptr) == 0;
  if (bind &&
      ::mount(nullptr, ro.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) != 0) {
    ::umount2(ro.c_str(), MNT_DETACH);
    bind = false;
  }
  const std::vector<std::string> resume{
      kExe, "run", long_scene.string(), "--out", out.string(), "--resume", "--quiet"};
  int rc;
  std::string reason;
  if (bind) {
    BOOST_TEST_MESSAGE("read-only: a read-only bind mount (EROFS)");
    rc = run_child(resume, kDir / "ro.err", [] {});
    reason = "Read-only file system";
  } else {
    const passwd* nobody = ::getpwnam("nobody");
    if (!nobody || ::getuid() != 0)
      skip("read-only folder: neither a bind mount nor a run as nobody is possible here");
    BOOST_TEST_MESSAGE("read-only: mount refused here; the run as nobody (EACCES)");
    fs::permissions(kDir, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
    const uid_t uid = nobody->pw_uid;
    const gid_t gid = nobody->pw_gid;
    rc = run_child(resume, kDir / "ro.err", [uid, gid] {
      if (::setgid(gid) != 0 || ::setuid(uid) != 0) ::_exit(126);
    });
    reason = "Permission denied";
  }
  const std::string err = slurp(kDir / "ro.err");
  BOOST_TEST(rc == 2, err);
  BOOST_TEST(err.find("cannot write " + (out / ".lock").string()) != std::string::npos, err);
  BOOST_TEST(err.find(reason) != std::string::npos, err);
  BOOST_TEST((slurp(out / "checkpoint") == checkpoint), "the checkpoint changed");
  if (bind) ::umount2(ro.c_str(), MNT_DETACH);
  // Writable again: the resume continues from the checkpoint (stopped after 1 s: time to load it
  // and go on, also under ASan).
  const int again = jamscale::testing::shell(
      kExe + " run " + long_scene.string() + " --out " + out.string() +
      " --resume --quiet 2> /dev/null & pid=$!; sleep 1; kill -INT $pid; wait $pid");
  BOOST_TEST(again == 130);
  BOOST_TEST(nlohmann::json::parse(slurp(out / "summary.json"))["strain_done"].get<double>() >
             interrupted_at);
}

BOOST_AUTO_TEST_SUITE_END()
