#include "jamscale/verification/campaign.hpp"

#include "cli_support.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <toml++/toml.h>

#include "jamscale/sim/state_io.hpp"
#include "jamscale/verification/slurm.hpp"
#include "toml_file.hpp"

namespace jamscale::verification {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An exclusive advisory lock on a file, released on destruction.
class FileLock {
 public:
  explicit FileLock(const fs::path& p) : fd_(::open(p.c_str(), O_CREAT | O_RDWR, 0644)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) {
      throw VerificationError("cannot lock " + p.string());
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

std::string value_text(const toml::node& n) {
  if (auto s = n.value<std::string>(); s && n.is_string()) return *s;
  std::ostringstream out;
  if (n.is_integer()) out << *n.value<std::int64_t>();
  else if (n.is_floating_point()) out << *n.value<double>();
  else throw VerificationError("campaign point values must be strings or numbers");
  return out.str();
}

}  // namespace

std::map<std::string, Campaign> load_campaigns(const fs::path& file) {
  const toml::table doc = read_toml(file);
  std::map<std::string, Campaign> out;
  const toml::array* list = doc["campaign"].as_array();
  if (!list) return out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::table* t = list->get(i)->as_table();
    const std::string where = file.string() + ": campaign[" + std::to_string(i) + "]";
    if (!t) throw VerificationError(where + " is not a table");
    Campaign c;
    c.id = (*t)["id"].value_or(std::string());
    c.description = (*t)["description"].value_or(std::string());
    if (c.id.empty()) throw VerificationError(where + ": 'id' is required");
    for (const auto& [key, node] : *t) {
      const std::string k(key.str());
      if (k == "id" || k == "description") continue;
      if (k != "quick" && k != "full") throw VerificationError(where + ": unknown key '" + k + "'");
      const toml::table* tier = node.as_table();
      CampaignTier ct;
      ct.scene_template = tier ? (*tier)["scene"].value_or(std::string()) : "";
      if (ct.scene_template.empty()) throw VerificationError(where + "." + k + ": 'scene' is required");
      const toml::array* points = tier ? (*tier)["points"].as_array() : nullptr;
      if (!points || points->empty()) throw VerificationError(where + "." + k + ": 'points' is required");
      for (const auto& p : *points) {
        const toml::table* pt = p.as_table();
        if (!pt || !(*pt)["id"].is_string()) throw VerificationError(where + "." + k + ": every point needs an 'id'");
        StatePoint sp;
        for (const auto& [pk, pv] : *pt) sp.values[std::string(pk.str())] = value_text(pv);
        sp.id = sp.values.at("id");
        ct.points.push_back(std::move(sp));
      }
      c.tiers[k == "quick" ? Tier::kQuick : Tier::kFull] = std::move(ct);
    }
    out[c.id] = std::move(c);
  }
  return out;
}

std::string scene_text(const CampaignTier& tier, const StatePoint& point) {
  std::string s = tier.scene_template;
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '{') {
      out += s[i];
      continue;
    }
    const auto end = s.find('}', i);
    const std::string name = s.substr(i + 1, end - i - 1);
    const auto it = point.values.find(name);
    if (end == std::string::npos || it == point.values.end()) {
      throw VerificationError("campaign point '" + point.id + "' has no value for {" + name + "}");
    }
    out += it->second;
    i = end;
  }
  return "name = \"" + point.id + "\"\n" + out;
}

bool is_outcome(const std::string& status) { return status == "jammed" || status == "collapsed"; }

bool is_finished(const std::string& status) { return status == "completed" || is_outcome(status); }

namespace {

ExecutorOptions& executor_setting() {
  static ExecutorOptions options;
  return options;
}

// A point's state before anything is run: reusable (summary kept), or to run, and then whether
// its folder must be started afresh (a changed scene, another build) or can resume.
struct PointState {
  bool finished = false;
  bool fresh = false;
  std::string text;          // the scene
  double runtime_s = 0.0;    // of a finished run of this scene, of any build (the cost estimate)
};

nlohmann::json read_summary(const fs::path& dir) {
  if (!fs::exists(dir / "summary.json")) return nullptr;
  auto j = nlohmann::json::parse(slurp(dir / "summary.json"), nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

// The build that wrote a checkpoint (its "build" section's build_id), or "" when the file is not
// a checkpoint of this format or records no build. An interrupted run has a checkpoint and no
// summary (a kill, a stop of the machine): the checkpoint says which jamscale-sim may resume it.
std::string checkpoint_build(const fs::path& file) {
  try {
    const sim::CheckpointReader c(slurp(file));
    if (!c.has("build")) return "";
    // Only the section's JSON text is read here, whatever its version.
    const auto b = nlohmann::json::parse(c.bytes("build", c.version("build")), nullptr, false);
    return b.is_object() ? b.value("build_id", std::string()) : std::string();
  } catch (const sim::CheckpointError&) {
    return "";
  }
}

// Classifies every point (reads only). Reuse rule: the scene file is unchanged and the summary's
// generated_by.build_id is `build`; a finished such run is reused, an unfinished one resumed (its
// build read from the summary, or from the checkpoint when the run left no summary).
std::vector<PointState> classify(const Campaign& campaign, const CampaignTier& ct, const fs::path& root,
                                 const std::string& build, const fs::path& sim_exe, bool quiet,
                                 std::vector<PointResult>& results) {
  std::vector<PointState> states(ct.points.size());
  results.assign(ct.points.size(), {});
  for (std::size_t k = 0; k < ct.points.size(); ++k) {
    const StatePoint& p = ct.points[k];
    const fs::path dir = root / p.id;
    const fs::path scene = root / (p.id + ".toml");
    states[k].text = scene_text(ct, p);
    results[k] = {p.id, dir, nullptr, false};
    const bool same_scene = fs::exists(scene) && slurp(scene) == states[k].text;
    bool same_build = false;
    if (same_scene && fs::exists(dir / "summary.json")) {
      const nlohmann::json summary = read_summary(dir);
      const std::string made_by = !summary.is_object() || !summary.contains("generated_by")
                                      ? std::string()
                                      : summary["generated_by"].value("build_id", std::string());
      same_build = made_by == build;
      if (summary.is_object() && is_finished(summary.value("status", ""))) {
        states[k].runtime_s = summary.value("runtime_s", 0.0);
      }
      if (same_build && is_finished(summary.value("status", ""))) {
        results[k].summary = summary;
        results[k].reused = true;
        states[k].finished = true;
        continue;
      }
      if (!same_build && !quiet) {
        std::cerr << "jamscale-verify: " << campaign.id << "/" << p.id << ": the run was made by build "
                  << (made_by.empty() ? std::string("(none recorded)") : made_by) << ", not by " << build
                  << " (" << sim_exe.string() << "): running it again\n";
      }
    } else if (same_scene && fs::exists(dir / "checkpoint")) {
      // Interrupted without a summary: resumed if this build wrote the checkpoint.
      const std::string made_by = checkpoint_build(dir / "checkpoint");
      same_build = made_by == build;
      if (!same_build && !quiet) {
        std::cerr << "jamscale-verify: " << campaign.id << "/" << p.id
                  << ": the interrupted run's checkpoint was written by build "
                  << (made_by.empty() ? std::string("(none recorded, or unreadable)") : made_by) << ", not by "
                  << build << " (" << sim_exe.string() << "): running it again\n";
      }
    }
    // A changed scene, or a run (or checkpoint) of another build: start again from nothing.
    states[k].fresh = !same_scene || !same_build;
  }
  return states;
}

std::vector<std::string> missing_ids(const CampaignTier& ct, const std::vector<PointState>& states) {
  std::vector<std::string> ids;
  for (std::size_t k = 0; k < states.size(); ++k) {
    if (!states[k].finished) ids.push_back(ct.points[k].id);
  }
  return ids;
}

std::string joined(const std::vector<std::string>& ids) {
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ", ") + id;
  return s;
}

[[noreturn]] void throw_incomplete(const Campaign& campaign, Tier tier, const std::vector<std::string>& ids,
                                   std::size_t total, const std::string& why) {
  throw CampaignIncomplete("campaign '" + campaign.id + "' (" + tier_name(tier) + "): " +
                               std::to_string(ids.size()) + " of " + std::to_string(total) +
                               " point(s) not finished: " + joined(ids) + " (" + why + ")",
                           campaign.id, ids);
}

// The local pool: `parallel` runs at a time with std::system, as before the executors. On a
// terminal a progress line counts the points done (`label` names the campaign); logs get none.
void run_local(const CampaignTier& ct, const fs::path& root, const fs::path& sim_exe,
               const std::vector<std::size_t>& todo, int parallel, std::vector<PointResult>& results,
               std::vector<std::string>& failures, const std::string& label) {
  std::atomic<std::size_t> next{0};
  std::mutex m;
  cli::ProgressLine progress(false, double(todo.size()), "points of " + label);
  progress.start(0.0);
  progress.update(0.0, true);
  std::size_t done = 0;
  auto worker = [&] {
    for (std::size_t q; (q = next++) < todo.size();) {
      const std::size_t k = todo[q];
      const fs::path dir = results[k].dir;
      const fs::path scene = root / (ct.points[k].id + ".toml");
      const bool resume = fs::exists(dir / "checkpoint");
      const std::string cmd = "'" + sim_exe.string() + "' run '" + scene.string() + "' --out '" +
                              dir.string() + "' --quiet" + (resume ? " --resume" : "") + " > '" +
                              (root / (ct.points[k].id + ".log")).string() + "' 2>&1";
      const int status = std::system(cmd.c_str());
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::lock_guard<std::mutex> g(m);
      // A run stopped by its physics (exit 3 with status jammed or collapsed) is an outcome of
      // the point, kept with its summary; the fits leave it out and say so (claim_fit.hpp).
      nlohmann::json summary = nullptr;
      if ((rc == 0 || rc == kExitEngineStopped) && fs::exists(dir / "summary.json")) {
        summary = nlohmann::json::parse(slurp(dir / "summary.json"), nullptr, false);
      }
      const bool finished = !summary.is_null() && !summary.is_discarded() &&
                            (rc == 0 || is_outcome(summary.value("status", "")));
      if (!finished) {
        failures.push_back(ct.points[k].id + " (exit " + std::to_string(rc) + ", see " +
                           (root / (ct.points[k].id + ".log")).string() + ")");
      } else {
        results[k].summary = std::move(summary);
      }
      progress.update(double(++done), true);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, parallel); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  progress.finish();
}

SlurmArray slurm_array(const Campaign& campaign, Tier tier, const CampaignTier& ct, const fs::path& root,
                       const fs::path& sim_exe, const std::vector<PointState>& states,
                       const SlurmOptions& options) {
  SlurmArray a;
  a.job_name = "jamscale-" + campaign.id + "-" + tier_name(tier);
  a.sim_exe = fs::absolute(sim_exe);
  a.root = fs::absolute(root);
  a.options = options;
  std::vector<double> missing_work;
  std::vector<MeasuredCost> finished;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const std::string& id = ct.points[k].id;
    // The cost of a finished run of the same scene, reused or not (a rebuild runs it again).
    if (states[k].runtime_s > 0) finished.push_back({scene_work(states[k].text), states[k].runtime_s});
    if (states[k].finished) continue;
    missing_work.push_back(scene_work(states[k].text));
    // A fresh point's folder is removed before submission: it resumes nothing.
    a.tasks.push_back({id, a.root / (id + ".toml"), a.root / id, a.root / (id + ".log"),
                       !states[k].fresh && fs::exists(root / id / "checkpoint")});
  }
  const TimeLimit t = slurm_time_limit(missing_work, finished, options);
  a.time = t.time;
  a.time_reason = t.reason;
  return a;
}

// The Slurm executor: submits (or finds still queued) the array of the points to run, and waits.
// Returns the id of the job waited for.
std::string run_slurm(const Campaign& campaign, Tier tier, const fs::path& root, const SlurmArray& array,
                      const ExecutorOptions& ex, const std::vector<std::string>& ids, std::size_t total) {
  // A job of an earlier submission that is still queued is waited for, not submitted again.
  const fs::path job_file = root / "slurm-job";
  std::string job;
  if (fs::exists(job_file)) {
    std::istringstream(slurp(job_file)) >> job;
    if (!job.empty() && !slurm_job_queued(job, ex.slurm)) job.clear();
  }
  if (job.empty()) {
    const fs::path script = root / "slurm-array.sh";
    cli::write_atomic(script, slurm_array_script(array));
    job = sbatch_submit(script, ex.slurm);
    cli::write_atomic(job_file, job + "\n");
    std::cerr << "jamscale-verify: " << campaign.id << " (" << tier_name(tier) << "): submitted Slurm job "
              << job << ", " << array.tasks.size() << " task(s): " << joined(ids) << " (" << script.string()
              << ")\n";
  } else {
    std::cerr << "jamscale-verify: " << campaign.id << " (" << tier_name(tier) << "): Slurm job " << job
              << " of an earlier submission is still queued\n";
  }
  if (!ex.wait) throw_incomplete(campaign, tier, ids, total, "Slurm job " + job + " submitted; --no-wait");
  slurm_wait(job, ex.slurm);
  fs::remove(job_file);
  return job;
}

}  // namespace

void set_campaign_executor(const ExecutorOptions& options) { executor_setting() = options; }

const ExecutorOptions& campaign_executor() { return executor_setting(); }

std::vector<PointResult> run_campaign(const Campaign& campaign, Tier tier, const fs::path& runs_dir,
                                      const fs::path& sim_exe) {
  return run_campaign(campaign, tier, runs_dir, sim_exe, campaign_executor());
}

std::vector<PointResult> run_campaign(const Campaign& campaign, Tier tier, const fs::path& runs_dir,
                                      const fs::path& sim_exe, const ExecutorOptions& ex) {
  const auto it = campaign.tiers.find(tier);
  if (it == campaign.tiers.end()) {
    throw VerificationError("campaign '" + campaign.id + "' has no " + tier_name(tier) + " tier");
  }
  const CampaignTier& ct = it->second;
  const fs::path root = runs_dir / tier_name(tier) / campaign.id;
  // A finished run is reused, and an interrupted one resumed, only when the jamscale-sim that made
  // it is the one that would run now (summary.json generated_by.build_id: a hash of the binary).
  const std::string build = cli::executable_build_id(sim_exe);
  std::vector<PointResult> results;
  const bool writes = !ex.collect && !(ex.kind == ExecutorKind::kSlurm && ex.dry_run);
  if (!writes) {
    // --collect and --dry-run read the run folders and change nothing (no lock, no folder).
    const auto states = classify(campaign, ct, root, build, sim_exe, true, results);
    const auto ids = missing_ids(ct, states);
    if (ids.empty()) return results;
    if (ex.collect) throw_incomplete(campaign, tier, ids, states.size(), "--collect runs nothing");
    // Each campaign's script once per process, though several claims need it.
    static std::mutex printed_mutex;
    static std::vector<fs::path> printed;
    std::lock_guard<std::mutex> g(printed_mutex);
    if (std::find(printed.begin(), printed.end(), root) == printed.end() && ex.script_out) {
      printed.push_back(root);
      *ex.script_out << "# --dry-run: campaign " << campaign.id << " (" << tier_name(tier)
                     << "), would be written to " << (fs::absolute(root) / "slurm-array.sh").string()
                     << " and submitted with sbatch\n"
                     << slurm_array_script(slurm_array(campaign, tier, ct, root, sim_exe, states, ex.slurm));
    }
    throw_incomplete(campaign, tier, ids, states.size(), "--dry-run submits nothing");
  }
  fs::create_directories(root);
  const FileLock lock(root / ".lock");
  const auto states = classify(campaign, ct, root, build, sim_exe, false, results);
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < states.size(); ++k) {
    if (states[k].finished) continue;
    if (states[k].fresh) {
      fs::remove_all(results[k].dir);
      std::ofstream(root / (ct.points[k].id + ".toml")) << states[k].text;
    }
    todo.push_back(k);
  }
  if (todo.empty()) return results;
  std::vector<std::string> failures;
  if (ex.kind == ExecutorKind::kLocal) {
    run_local(ct, root, sim_exe, todo, ex.parallel, results, failures,
              "campaign " + campaign.id + " (" + tier_name(tier) + ")");
  } else {
    const SlurmArray array = slurm_array(campaign, tier, ct, root, sim_exe, states, ex.slurm);
    const std::string job = run_slurm(campaign, tier, root, array, ex, missing_ids(ct, states), states.size());
    // A point is finished when its summary says so; for one that is not, what Slurm's accounting
    // says of its task (when the cluster keeps accounting) and where its logs are. The task
    // indices are those of the script the job ran (a job of an earlier submission ran its own).
    std::map<std::string, std::size_t> task_of;
    std::optional<SlurmTaskStates> accounting;
    for (std::size_t k : todo) {
      const nlohmann::json summary = read_summary(results[k].dir);
      if (summary.is_object() && is_finished(summary.value("status", ""))) {
        results[k].summary = summary;
        continue;
      }
      if (!accounting) {
        task_of = slurm_script_tasks(slurp(root / "slurm-array.sh"));
        accounting = slurm_task_states(job, ex.slurm);
      }
      const std::string& id = ct.points[k].id;
      std::string what = summary.is_object() ? "status " + summary.value("status", std::string("?"))
                                             : std::string("no summary.json");
      std::string slurm_log = (root / ("slurm-" + job + "_<task>.out")).string();
      if (const auto t = task_of.find(id); t != task_of.end()) {
        slurm_log = (root / ("slurm-" + job + "_" + std::to_string(t->second) + ".out")).string();
        const auto s = accounting->state.find(t->second);
        what += s != accounting->state.end() ? "; Slurm: " + s->second
                                             : "; Slurm: unknown (" + (accounting->unavailable.empty()
                                                                           ? "sacct has no record of task " +
                                                                                 std::to_string(t->second)
                                                                           : accounting->unavailable) +
                                                   ")";
      }
      failures.push_back(id + " (" + what + ", see " + (root / (id + ".log")).string() + " and " + slurm_log + ")");
    }
  }
  if (!failures.empty()) {
    std::string msg = "campaign '" + campaign.id + "': runs failed: ";
    for (std::size_t i = 0; i < failures.size(); ++i) msg += (i ? "; " : "") + failures[i];
    throw VerificationError(msg);
  }
  return results;
}

}  // namespace jamscale::verification
