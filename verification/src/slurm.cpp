#include "jamscale/verification/slurm.hpp"

#include <sys/wait.h>

#include <toml++/toml.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

namespace jamscale::verification {

namespace fs = std::filesystem;

namespace {

// Runs a shell command; returns its exit code (-1 when it did not exit) and its output (stdout
// and stderr together).
int capture(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) output.append(buf, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

std::string shell_quote(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

double scene_work(const std::string& scene_text) {
  toml::table doc;
  try {
    doc = toml::parse(scene_text);
  } catch (const toml::parse_error&) {
    return 0.0;
  }
  auto number = [&](const char* table, const char* key) {
    const toml::node_view<toml::node> n = doc[table][key];
    if (n.is_integer()) return static_cast<double>(*n.value<std::int64_t>());
    if (n.is_floating_point()) return *n.value<double>();
    return 1.0;
  };
  return number("system", "particles") * number("drive", "strain") * number("system", "packings");
}

TimeLimit slurm_time_limit(const std::vector<double>& missing_work,
                           const std::vector<MeasuredCost>& finished, const SlurmOptions& options) {
  if (!options.time.empty()) return {options.time, "set with --slurm-time"};
  double rate = 0.0;  // seconds per unit of work, the slowest finished point's
  for (const auto& f : finished) {
    if (f.work > 0 && f.runtime_s > 0) rate = std::max(rate, f.runtime_s / f.work);
  }
  double largest = 0.0;
  for (double w : missing_work) largest = std::max(largest, w);
  if (rate == 0.0 || largest == 0.0) {
    return {std::to_string(kDefaultSlurmTimeMinutes),
            "the default (no finished point of this campaign to estimate the cost from)"};
  }
  const double estimate_s = rate * largest;
  const int minutes = std::max(10, static_cast<int>(std::ceil(3.0 * estimate_s / 60.0)));
  std::ostringstream why;
  why << "3 x the estimate " << std::lround(estimate_s)
      << " s of the largest point (particles x strain x "
      << "packings, at the slowest rate of the " << finished.size()
      << " finished point(s)), at least 10 min";
  return {std::to_string(minutes), why.str()};
}

std::string slurm_array_script(const SlurmArray& a) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# jamscale-verify --executor slurm: " << a.tasks.size()
    << " task(s), one per point not finished in\n"
    << "# " << a.root.string() << "\n"
    << "#SBATCH --job-name=" << a.job_name << "\n"
    << "#SBATCH --array=0-" << a.tasks.size() - 1 << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << a.options.cpus_per_task << "\n"
    << "# time (minutes, or Slurm's [D-]HH:MM:SS): " << a.time_reason << "\n"
    << "#SBATCH --time=" << a.time << "\n";
  if (!a.options.partition.empty()) s << "#SBATCH --partition=" << a.options.partition << "\n";
  for (const auto& arg : a.options.sbatch_args) s << "#SBATCH " << arg << "\n";
  s << "#SBATCH --output=" << (a.root / "slurm-%A_%a.out").string() << "\n"
    << "set -u\n"
    << "export JAMSCALE_EXECUTOR=slurm\n"
    << "sim=" << shell_quote(a.sim_exe.string()) << "\n"
    << "case \"${SLURM_ARRAY_TASK_ID:-}\" in\n";
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    const SlurmTask& t = a.tasks[i];
    s << "  " << i << ") point=" << shell_quote(t.point)
      << "; scene=" << shell_quote(t.scene.string()) << "; out=" << shell_quote(t.dir.string())
      << "; log=" << shell_quote(t.log.string()) << "; resume=" << (t.resume ? "--resume" : "''")
      << " ;;\n";
  }
  s << "  *) echo \"jamscale: no point for array task ${SLURM_ARRAY_TASK_ID:-(unset)}\" >&2; exit "
       "2 ;;\n"
    << "esac\n"
    // A fresh point's folder was removed before submission, so a checkpoint there now is this
    // task's own first attempt's: Slurm requeued it (node failure, preemption, scontrol requeue).
    << "if [ -z \"$resume\" ] && [ \"${SLURM_RESTART_COUNT:-0}\" -gt 0 ] && [ -f "
       "\"$out/checkpoint\" ]; "
       "then\n"
    << "  resume=--resume\n"
    << "  echo \"jamscale: requeued (restart ${SLURM_RESTART_COUNT}): resuming $out\"\n"
    << "fi\n"
    << "echo \"jamscale: point $point on $(hostname)\"\n"
    << "exec \"$sim\" run \"$scene\" --out \"$out\" --quiet ${resume:+\"$resume\"} > \"$log\" "
       "2>&1\n";
  return s.str();
}

std::string sbatch_submit(const fs::path& script, const SlurmOptions& options) {
  std::string output;
  const int rc =
      capture(shell_quote(options.sbatch) + " --parsable " + shell_quote(script.string()), output);
  const std::string text = trimmed(output);
  // --parsable prints "jobid" or "jobid;cluster".
  const std::string id = text.substr(0, text.find(';'));
  if (rc != 0 || !all_digits(id)) {
    throw VerificationError("sbatch " + script.string() + " failed (exit " + std::to_string(rc) +
                            "): " + text);
  }
  return id;
}

bool slurm_job_queued(const std::string& job_id, const SlurmOptions& options) {
  std::string output;
  const int rc =
      capture(shell_quote(options.squeue) + " -h -j " + shell_quote(job_id) + " -o %i", output);
  if (rc != 0) {
    if (output.find("Invalid job id") != std::string::npos) return false;
    throw VerificationError("squeue -j " + job_id + " failed (exit " + std::to_string(rc) +
                            "): " + trimmed(output));
  }
  return !trimmed(output).empty();
}

std::map<std::string, std::size_t> slurm_script_tasks(const std::string& script) {
  std::map<std::string, std::size_t> tasks;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    // "  K) point='id'; scene=..." (shell_quote never puts a quote inside the id unescaped).
    const auto close = line.find(") point='");
    if (close == std::string::npos || line.rfind("  ", 0) != 0) continue;
    const std::string index = line.substr(2, close - 2);
    if (!all_digits(index)) continue;
    const auto begin = close + 9;
    const auto end = line.find("';", begin);
    if (end == std::string::npos) continue;
    tasks[line.substr(begin, end - begin)] = std::stoul(index);
  }
  return tasks;
}

SlurmTaskStates slurm_task_states(const std::string& job_id, const SlurmOptions& options) {
  std::string output;
  const int rc = capture(shell_quote(options.sacct) + " -n -P -X -j " + shell_quote(job_id) +
                             " --format=JobID,State,ExitCode",
                         output);
  SlurmTaskStates states;
  if (rc != 0) {
    const std::string text = trimmed(output);
    states.unavailable =
        "sacct exit " + std::to_string(rc) + ": " +
        (text.empty() ? std::string("no output") : text.substr(0, text.find('\n')));
    return states;
  }
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    // JOB_K|STATE|CODE:SIGNAL; the array's own record before it split (JOB_[0-2]) has no K.
    const auto bar1 = line.find('|');
    const auto bar2 = bar1 == std::string::npos ? bar1 : line.find('|', bar1 + 1);
    if (bar2 == std::string::npos) continue;
    const std::string id = line.substr(0, bar1);
    if (id.rfind(job_id + "_", 0) != 0) continue;
    const std::string index = id.substr(job_id.size() + 1);
    if (!all_digits(index)) continue;
    states.state[std::stoul(index)] =
        line.substr(bar1 + 1, bar2 - bar1 - 1) + ", exit " + trimmed(line.substr(bar2 + 1));
  }
  if (states.state.empty()) states.unavailable = "sacct knows no task of job " + job_id;
  return states;
}

void slurm_wait(const std::string& job_id, const SlurmOptions& options) {
  int failures = 0;
  const auto pause = std::chrono::duration<double>(std::max(0.05, options.poll_s));
  for (;;) {
    try {
      if (!slurm_job_queued(job_id, options)) return;
      failures = 0;
    } catch (const VerificationError&) {
      if (++failures == 3) throw;
    }
    std::this_thread::sleep_for(pause);
  }
}

}  // namespace jamscale::verification
