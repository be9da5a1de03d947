#pragma once
/// \file slurm.hpp
/// The Slurm executor's parts (campaign.hpp, docs/executors.md): the sbatch job-array script of
/// the points a campaign needs (one array task per point), its time limit from a cost estimate,
/// submission with `sbatch --parsable`, and the wait on `squeue`. The results land in the run
/// folders on the shared file system and are read from there as for the local executor.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "jamscale/verification/campaign.hpp"

namespace jamscale::verification {

/// One array task: `jamscale-sim run SCENE --out DIR --quiet [--resume] > LOG 2>&1`.
struct SlurmTask {
  std::string point;
  std::filesystem::path scene;
  std::filesystem::path dir;
  std::filesystem::path log;
  bool resume = false;  ///< the point's folder holds a checkpoint of this build
};

/// A job array: one per campaign and tier, over the points that are not finished.
struct SlurmArray {
  std::string job_name;           ///< jamscale-<campaign>-<tier>
  std::filesystem::path sim_exe;  ///< absolute: the tasks run wherever Slurm puts them
  std::filesystem::path root;     ///< RUNS/<tier>/<campaign> (absolute); Slurm's logs go here
  std::vector<SlurmTask> tasks;
  std::string time;         ///< sbatch --time
  std::string time_reason;  ///< how `time` was chosen (a comment in the script)
  SlurmOptions options;
};

/// The default time limit of a task when no estimate can be made (minutes): 2 h.
inline constexpr int kDefaultSlurmTimeMinutes = 120;

/// The work of a scene for the cost estimate: particles × strain × packings (each 1 when the
/// scene does not set it). 0 when the text is not TOML.
double scene_work(const std::string& scene_text);

/// A measured cost: the work of a point and the runtime_s of a finished run of its scene (of
/// this build or another: a rebuild runs every point again at about the same cost).
struct MeasuredCost {
  double work = 0.0;
  double runtime_s = 0.0;
};

/// The time limit of the array (one for all its tasks): `options.time` when set; else 3 × the
/// largest estimated runtime among `missing_work`, each estimated from the slowest rate
/// (runtime / work) of the campaign's finished runs, rounded up to minutes, at least 10; else
/// (nothing finished yet) kDefaultSlurmTimeMinutes. `reason` says which.
struct TimeLimit {
  std::string time;
  std::string reason;
};
TimeLimit slurm_time_limit(const std::vector<double>& missing_work,
                           const std::vector<MeasuredCost>& finished, const SlurmOptions& options);

/// The sbatch script (bash) of the array: #SBATCH lines (job name, --array=0-(n-1), one task
/// of `cpus_per_task` CPUs, time, partition, output to ROOT/slurm-%A_%a.out, the extra
/// sbatch_args), JAMSCALE_EXECUTOR=slurm, and a case over SLURM_ARRAY_TASK_ID naming each
/// task's point and resume flag.
std::string slurm_array_script(const SlurmArray& array);

/// A word quoted for a POSIX shell ('...' with embedded quotes escaped).
std::string shell_quote(const std::string& word);

/// Submits the script with `sbatch --parsable`; returns the job id. Throws VerificationError
/// with sbatch's output when it fails.
std::string sbatch_submit(const std::filesystem::path& script, const SlurmOptions& options);

/// Whether any task of the job is still known to squeue (pending, running, completing...).
/// A job squeue no longer knows ("Invalid job id") is not queued. Throws VerificationError
/// when squeue fails otherwise.
bool slurm_job_queued(const std::string& job_id, const SlurmOptions& options);

/// The point of each array task of a script written by slurm_array_script ("K) point='id'").
std::map<std::string, std::size_t> slurm_script_tasks(const std::string& script);

/// What Slurm's accounting says of the tasks of a job that has left the queue: task index →
/// "STATE, exit CODE:SIGNAL" (`sacct -n -P -X -j JOB --format=JobID,State,ExitCode`). Without
/// accounting (no slurmdbd: sacct exits non-zero, or is missing) `state` is empty and
/// `unavailable` holds sacct's reason; a point is still judged by its summary.json alone.
struct SlurmTaskStates {
  std::map<std::size_t, std::string> state;
  std::string unavailable;
};
SlurmTaskStates slurm_task_states(const std::string& job_id, const SlurmOptions& options);

/// Polls slurm_job_queued every options.poll_s seconds until the job has left the queue. Three
/// failed squeue calls in a row (the controller gone) throw.
void slurm_wait(const std::string& job_id, const SlurmOptions& options);

}  // namespace jamscale::verification
