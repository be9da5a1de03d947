#pragma once
/// \file campaign.hpp
/// Campaigns: the state points a tier of the verification runs, as scenes generated from a
/// template in claims.toml. Points are run with jamscale-sim into RUNS/<tier>/<campaign>/<point>/
/// by an executor (docs/executors.md): `local` (two at a time on this machine, the default) or
/// `slurm` (one sbatch job array per campaign, one task per point, on a cluster whose file
/// system holds RUNS). A finished run whose scene is unchanged and whose summary.json build_id is
/// the current jamscale-sim's is reused, so a re-submission runs only the missing or failed
/// points; a file lock lets several claims (ctest -j) share one campaign.

#include <filesystem>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

struct StatePoint {
  std::string id;
  std::map<std::string, std::string> values;  ///< substitutions into the scene template
};

struct CampaignTier {
  std::string scene_template;  ///< TOML with {name} placeholders
  std::vector<StatePoint> points;
};

struct Campaign {
  std::string id;
  std::string description;
  std::map<Tier, CampaignTier> tiers;
};

/// A finished point: its summary.json and where it ran.
struct PointResult {
  std::string id;
  std::filesystem::path dir;
  nlohmann::json summary;
  bool reused = false;
};

/// A run's status that is an outcome of its state point, not a failure: "jammed" (a state of
/// self-stress at fixed volume) or "collapsed" (inelastic collapse without the TC model). Such a
/// run exits 3 (kExitEngineStopped) with its summary.json; the campaign keeps it (and reuses it
/// like a completed one), and the fits leave it out with its status and strain.
bool is_outcome(const std::string& status);
/// "completed" or an outcome.
bool is_finished(const std::string& status);
/// jamscale-sim's exit code for a run its engine stopped (INTERFACE.md).
inline constexpr int kExitEngineStopped = 3;

/// The Slurm executor's settings (jamscale-verify --slurm-*, --sbatch-arg).
struct SlurmOptions {
  std::string partition;  ///< sbatch --partition; empty: the cluster's default
  std::string time;       ///< sbatch --time; empty: from the cost estimate (slurm.hpp)
  int cpus_per_task = 1;  ///< sbatch --cpus-per-task (jamscale-sim runs on one core)
  std::vector<std::string> sbatch_args;  ///< further sbatch options, one word each (--account=x)
  double poll_s = 5.0;                   ///< seconds between two squeue polls while waiting
  std::string sbatch = "sbatch";         ///< the commands (looked up on PATH)
  std::string squeue = "squeue";
  std::string sacct = "sacct";  ///< asked for the state of failed tasks (accounting may be off)
};

enum class ExecutorKind { kLocal, kSlurm };

/// How run_campaign runs the points it needs. The default is today's local pool.
struct ExecutorOptions {
  ExecutorKind kind = ExecutorKind::kLocal;
  int parallel = 2;      ///< local: runs at a time
  bool collect = false;  ///< run nothing, write nothing: missing points throw CampaignIncomplete
  bool dry_run = false;  ///< slurm: print the array script to `script_out`, submit nothing
  bool wait = true;  ///< slurm: wait for the array job (false: submit and throw CampaignIncomplete)
  SlurmOptions slurm;
  std::ostream* script_out = nullptr;  ///< where --dry-run prints (jamscale-verify: stdout)
};

/// The executor every run_campaign call of this process uses (jamscale-verify sets it once from
/// its options, before evaluating; the claim and convergence evaluations call run_campaign).
void set_campaign_executor(const ExecutorOptions& options);
const ExecutorOptions& campaign_executor();

/// Some points of a campaign have no finished run and none was made here (--collect, --dry-run,
/// --no-wait, or a job of an earlier submission still queued). The claims that need the campaign
/// are reported not-run, with `missing` in their reason and row.extra["missing_points"].
class CampaignIncomplete : public VerificationError {
 public:
  CampaignIncomplete(const std::string& what, std::string campaign_id,
                     std::vector<std::string> missing_ids)
      : VerificationError(what),
        campaign(std::move(campaign_id)),
        missing(std::move(missing_ids)) {}
  std::string campaign;
  std::vector<std::string> missing;  ///< point ids, in the campaign's order
};

/// Reads the [[campaign]] tables of a claims file (validated like the claims).
std::map<std::string, Campaign> load_campaigns(const std::filesystem::path& file);

/// The scene text of one point (placeholders substituted; an unknown placeholder is an error).
std::string scene_text(const CampaignTier& tier, const StatePoint& point);

/// Runs (or reuses) every point of the campaign at `tier` with campaign_executor(); throws
/// VerificationError naming the point if a run fails (a run stopped with an outcome status,
/// is_outcome(), is kept), and CampaignIncomplete when points are missing and the executor runs
/// nothing now (collect, dry run, no wait). `sim_exe` is jamscale-sim, `runs_dir` the root of the
/// run directories.
std::vector<PointResult> run_campaign(const Campaign& campaign, Tier tier,
                                      const std::filesystem::path& runs_dir,
                                      const std::filesystem::path& sim_exe);
/// The same with an explicit executor (tests).
std::vector<PointResult> run_campaign(const Campaign& campaign, Tier tier,
                                      const std::filesystem::path& runs_dir,
                                      const std::filesystem::path& sim_exe,
                                      const ExecutorOptions& executor);

}  // namespace jamscale::verification
