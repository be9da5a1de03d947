#include "runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "cli_support.hpp"
#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/estimators.hpp"
#include "accumulators.hpp"
#include "number_format.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/observable_registry.hpp"
#include "jamscale/sim/observables.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/particles.hpp"
#include "jamscale/sim/snapshot_io.hpp"
#include "jamscale/sim/state_io.hpp"
#include "jamscale/version.hpp"

namespace jamscale::simapp {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace jamscale::sim;
using jamscale::cli::write_atomic;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

// The positional checkpoint of earlier builds (still read by load_checkpoint_v3).
constexpr const char* kCheckpointMagicV3 = "jamscale-checkpoint-v3";
// Versions of the runner's own checkpoint sections.
constexpr std::uint32_t kRunSectionVersion = 1;

struct Estimate {
  double mean, error;
  std::size_t samples;
  bool converged;
};

std::vector<double> finite_samples(const std::vector<double>& all) {
  std::vector<double> x;
  x.reserve(all.size());
  for (double v : all) {
    if (std::isfinite(v)) x.push_back(v);
  }
  return x;
}

// Block mean and error over the finite samples: a ratio such as μ = σ/p or 𝓙 is undefined
// (NaN) at an instant without contacts, and such instants are left out and counted.
Estimate block_estimate(const std::vector<double>& all, std::size_t* undefined = nullptr) {
  const std::vector<double> x = finite_samples(all);
  if (undefined) *undefined = all.size() - x.size();
  if (x.size() < 2) return {x.empty() ? std::nan("") : x[0], std::nan(""), x.size(), false};
  const auto b = analysis::block_average(x);
  return {b.mean, b.error, b.samples, b.converged};
}

// √⟨x²⟩ over the finite samples (analysis/estimators.hpp).
Estimate rms_estimate(const std::vector<double>& all) {
  const std::vector<double> x = finite_samples(all);
  if (x.size() < 2) return {x.empty() ? std::nan("") : std::abs(x[0]), std::nan(""), x.size(), false};
  const auto r = analysis::rms_estimate(x);
  return {r.value, r.error, r.samples, r.converged};
}

// (⟨x^k w⟩/⟨w⟩)^{1/k} (observable_registry.hpp, kRatioOfMeans). An instant with w = 0 (where x
// is undefined: μ and 𝓙 at p = 0) adds 0 to ⟨w⟩ and to the numerator what `at_zero` says: 0 (μ p
// = σ = 0 without contacts) or the numerator's mean over the other instants (𝓙 p = ξ ε̇/⟨d⟩^{d−2}
// is set by the drive). An instant with w ≠ 0 and x or w not finite is left out of both. k = 2
// takes the root by the delta method, σ(√R) = σ(R)/(2√R).
Estimate ratio_estimate(const std::vector<double>& x, const std::vector<double>& w, int power,
                        sim::AtZeroWeight at_zero) {
  std::vector<double> a, b;
  std::vector<std::size_t> zero_weight;  // positions in a, b of the instants with w = 0
  a.reserve(x.size());
  b.reserve(x.size());
  double held = 0, total_weight = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (w[i] == 0) {
      zero_weight.push_back(a.size());
      a.push_back(0);
      b.push_back(0);
    } else if (std::isfinite(x[i]) && std::isfinite(w[i])) {
      a.push_back(w[i] * std::pow(x[i], power));
      b.push_back(w[i]);
      held += a.back();
      total_weight += w[i];
    }
  }
  const std::size_t weighted = a.size() - zero_weight.size();
  if (a.size() < 2 || weighted == 0 || total_weight == 0) return {std::nan(""), std::nan(""), a.size(), false};
  if (at_zero == sim::AtZeroWeight::kHeldByDrive) {
    held /= double(weighted);
    for (std::size_t i : zero_weight) a[i] = held;
  }
  const auto r = analysis::ratio_of_means(a, b);
  if (power == 1) return {r.value, r.error, r.samples, r.converged};
  const double root = std::pow(r.value, 1.0 / power);
  const double error = r.value > 0 ? r.error * root / (power * r.value) : std::nan("");
  return {root, error, r.samples, r.converged};
}

json estimate_json(const Estimate& e) {
  return {{"mean", number_or_null(e.mean)}, {"error", number_or_null(e.error)},
          {"samples", e.samples}, {"error_converged", e.converged}};
}

// The running executable's build id (cli_support.hpp), or null where /proc/self/exe cannot be
// read.
json build_id_or_null() {
  try {
    return jamscale::cli::running_build_id();
  } catch (const std::exception&) {
    return nullptr;
  }
}

// summary.json's generated_by: the program, its version and commit, the build id, and where the
// run was made: scene_hash (FNV-1a 64 of the scene file's bytes, as the build id; null when the
// scene has no readable file), host (gethostname) and executor (JAMSCALE_EXECUTOR, as set by
// jamscale-verify's Slurm array tasks; "local" when unset).
json generated_by(const Scene& scene) {
  json scene_hash = nullptr;
  try {
    if (!scene.file.empty()) scene_hash = jamscale::cli::executable_build_id(scene.file);
  } catch (const std::exception&) {
  }
  char host[256] = {};
  const char* executor = std::getenv("JAMSCALE_EXECUTOR");
  return {{"program", "jamscale-sim"},
          {"version", std::string(version_string())},
          {"git_commit", std::string(git_commit())},
          {"build_id", build_id_or_null()},
          {"scene_hash", scene_hash},
          {"host", ::gethostname(host, sizeof host - 1) == 0 ? json(std::string(host)) : json(nullptr)},
          {"executor", executor && *executor ? std::string(executor) : std::string("local")}};
}

// fs::create_directories, its failure a WriteError naming the folder and the reason.
void make_directories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw cli::WriteError(dir, "mkdir", ec.value());
}

// The lock of the output folder (cli::DirectoryLock), taken before anything in it is looked at or
// written; a fresh run makes the folder first. A --resume of a folder that does not exist takes
// none (prepare_directory refuses it).
std::unique_ptr<cli::DirectoryLock> lock_directory(const fs::path& out, const RunOptions& options) {
  if (options.resume && !fs::is_directory(out)) return nullptr;
  if (!options.resume) make_directories(out);
  try {
    return std::make_unique<cli::DirectoryLock>(out);
  } catch (const cli::DirectoryLock::LockHeld& e) {
    throw RunError(e.what());
  }
}

// The temporaries of write_atomic (".NAME.tmp.PID") that a killed run left in the output folder
// and its subfolders: removed under the folder's lock, where no other writer can be at work.
void remove_stale_temporaries(const fs::path& out) {
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos && it->is_regular_file(ec)) {
      stale.push_back(it->path());
    }
  }
  for (const auto& p : stale) fs::remove(p, ec);
}

template <int D>
class Runner {
 public:
  Runner(const Scene& scene, fs::path out, RunOptions options)
      : scene_(scene), out_(std::move(out)), options_(options) {}

  int run() {
    lock_ = lock_directory(out_, options_);
    prepare_directory();
    setup();
    try {
      return run_locked();
    } catch (const cli::WriteError& e) {
      return write_failed(e.what());
    } catch (const fs::filesystem_error& e) {
      return write_failed(e.what());
    }
  }

 private:
  // An output that cannot be written (a full disk, a read-only folder): the rows written after
  // the last checkpoint are cut off (a truncation needs no space), so the folder is as that
  // checkpoint left it and --resume continues from there.
  int write_failed(const std::string& what) {
    std::error_code ec;
    if (checkpointed_rows_ > 0) fs::resize_file(out_ / "timeseries.tsv", checkpointed_rows_, ec);
    std::cerr << "jamscale-sim: error: " << what << "\n";
    if (fs::exists(out_ / "checkpoint")) {
      std::cerr << "jamscale-sim: the checkpoint in " << out_.string() << " (" << clock_name() << " "
                << last_checkpoint_strain_ << ") is intact: make room, then continue with --resume\n";
    }
    return kExitCannotWrite;
  }

  int run_locked() {
    if (options_.resume) {
      load_checkpoint();
    } else {
      start_timeseries();
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto start = std::chrono::steady_clock::now();
    progress_.start(clock());
    std::string failure;
    std::string status = "completed";
    try {
      while (sample_ < total_samples_) {
        if (g_signal) {
          status = "interrupted";
          break;
        }
        const double target = std::min(double(sample_ + 1) * scene_.every, scene_.strain);
        advance_clock(target);
        ++sample_;
        record_sample();
        if (clock() >= last_checkpoint_strain_ + scene_.checkpoint_every - 1e-12) {
          const double so_far = elapsed(start);
          runtime_before_ += so_far;  // the checkpoint stores the run time up to here
          write_checkpoint();
          runtime_before_ -= so_far;
        }
        progress_.update(clock(), false);
      }
    } catch (const EngineError& e) {
      // A jammed state (a state of self-stress) and an inelastic collapse are outcomes of the
      // run, not crashes: the last good state is kept as last_state.xyz for inspection or a
      // restart.
      status = e.kind() == EngineError::Kind::kJammed     ? "jammed"
               : e.kind() == EngineError::Kind::kCollapse ? "collapsed"
                                                          : "failed";
      failure = e.what();
      try {
        write_atomic(out_ / "last_state.xyz", xyz_text<D>(engine_->snapshot(kPositions)));
      } catch (const std::exception&) {
        // the state itself is what failed: nothing more to save
      }
    }
    progress_.finish();
    const double runtime = runtime_before_ + elapsed(start);
    const bool stopped = status != "completed" && status != "interrupted";
    if (!stopped) {
      runtime_before_ = runtime;
      write_checkpoint();
      runtime_before_ = 0;
    }
    write_tables();
    write_summary(status, failure, runtime);
    if (stopped) {
      std::cerr << "jamscale-sim: run stopped (" << status << "): " << failure << "\n";
      return kExitEngineFailure;
    }
    if (status == "interrupted") {
      std::cerr << "jamscale-sim: interrupted at " << clock_name() << " " << clock()
                << "; continue with --resume\n";
      return kExitInterrupted;
    }
    return kExitCompleted;
  }

 private:
  static double elapsed(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // The run's clock (Scene::Clock): the strain, or the collisions per particle of an unsheared
  // run.
  bool unsheared() const { return scene_.clock == Clock::kCollisions; }
  const char* clock_name() const { return unsheared() ? "collisions per particle" : "strain"; }
  double clock() const {
    return unsheared() ? engine_->collisions_per_particle() : engine_->strain();
  }
  void advance_clock(double target) {
    if (unsheared()) {
      engine_->advance_to_collisions(target);
    } else {
      engine_->advance_to_strain(target);
    }
  }

  // (Run under the lock of lock_directory.)
  void prepare_directory() {
    remove_stale_temporaries(out_);
    if (options_.resume && fs::is_directory(out_) && !fs::exists(out_ / "checkpoint") &&
        !fs::exists(out_ / "summary.json")) {
      // Killed before its first checkpoint: there is no state to continue from, and the rows it
      // wrote (if any) are the first rows of the run, made again identically.
      if (!options_.quiet) {
        std::cerr << "jamscale-sim: " << out_.string() << " has no checkpoint yet (the run was killed before its "
                  << "first one): starting it again\n";
      }
      options_.resume = false;
      std::error_code ec;
      fs::remove(out_ / "timeseries.tsv", ec);
    }
    if (options_.resume) {
      if (!fs::exists(out_ / "checkpoint")) {
        throw RunError("--resume: no checkpoint in " + out_.string());
      }
      return;
    }
    if (fs::exists(out_ / "summary.json") || fs::exists(out_ / "checkpoint") ||
        fs::exists(out_ / "timeseries.tsv")) {
      throw RunError(out_.string() + " already holds a run: use --resume to continue it, or another --out");
    }
    make_directories(out_);
    if (scene_.snapshot_every > 0) make_directories(out_ / "snapshots");
  }

  // The union of what the requested observables need (observable_registry.hpp); positions and
  // velocities for the snapshot files.
  unsigned snapshot_fields() const {
    unsigned f = 0;
    for (const auto& o : scene_.observables) {
      if (const sim::ObservableSpec* spec = find_observable(o)) f |= spec->needs;
    }
    if (scene_.snapshot_every > 0) f |= kPositions | kVelocities;
    return f & ~unsigned(kLeverTrace);
  }

  // The per-sample observables that the run estimators of the columns read (a ratio's weight,
  // the series whose zero makes a value 0) and that are not columns themselves: kept for
  // summary.json and the checkpoint, never written to timeseries.tsv.
  void choose_internal_series() {
    auto need = [&](const std::string& name) {
      if (name.empty() || std::find(columns_.begin(), columns_.end(), name) != columns_.end()) return;
      if (std::find(internal_.begin(), internal_.end(), name) != internal_.end()) return;
      internal_.push_back(name);
    };
    for (const auto& c : columns_) {
      if (const sim::ObservableSpec* spec = find_observable(c)) {
        need(spec->weight);
        need(spec->zero_with);
      }
    }
    internal_series_.assign(internal_.size(), {});
  }

  const std::vector<double>& series_of(const std::string& name) const {
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (columns_[k] == name) return series_[k];
    }
    for (std::size_t k = 0; k < internal_.size(); ++k) {
      if (internal_[k] == name) return internal_series_[k];
    }
    throw std::logic_error("runner: no series of '" + name + "'");
  }

  void start_timeseries() {
    std::ostringstream ts;
    ts << "# jamscale-sim " << version_string() << " (" << git_commit() << "), scene '" << scene_.name
       << "', engine " << scene_.engine << ", " << scene_.dimension << "D, N = " << scene_.particles << "\n"
       << "# one row per sample, every " << scene_.every << " of " << clock_name() << "; rows with "
       << clock_name() << " <= transient = " << scene_.transient
       << " are left out of the averages in summary.json\n"
       << "strain\ttime";
    if (unsheared()) ts << "\tcollisions_per_particle";
    for (const auto& c : columns_) ts << '\t' << c;
    ts << '\n';
    write_atomic(out_ / "timeseries.tsv", ts.str());
    checkpointed_rows_ = ts.str().size();
  }

  void record_sample() {
    const bool averaged = sample_ >= first_averaged_;
    const Snapshot<D> s = engine_->snapshot(snapshot_fields());
    const auto obs = instantaneous_observables<D>(s);
    std::ostringstream ts;
    ts << exact_decimal(s.strain) << '\t' << exact_decimal(s.time);
    if (unsheared()) ts << '\t' << exact_decimal(clock());
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      const auto it = obs.find(columns_[k]);
      const double v = it == obs.end() ? std::nan("") : it->second;
      ts << '\t' << exact_decimal(v);
      if (averaged) series_[k].push_back(v);
    }
    ts << '\n';
    cli::append_file(out_ / "timeseries.tsv", ts.str());
    for (std::size_t k = 0; k < internal_.size() && averaged; ++k) {
      const auto it = obs.find(internal_[k]);
      internal_series_[k].push_back(it == obs.end() ? std::nan("") : it->second);
    }
    for (auto& a : accumulators_) a->add(s, *engine_, averaged);
    if (scene_.snapshot_every > 0 && clock() >= next_snapshot_strain_ - 1e-12) {
      std::ostringstream name;
      name << std::setw(6) << std::setfill('0') << snapshots_ << ".xyz";
      write_atomic(out_ / "snapshots" / name.str(), xyz_text<D>(s));
      ++snapshots_;
      next_snapshot_strain_ += scene_.snapshot_every;
    }
  }

  // One section per component (state_io.hpp): the scene, the run's bookkeeping, the series, each
  // accumulator under its observable's name, the engine.
  void write_checkpoint() {
    CheckpointWriter c;
    c.section("scene", kRunSectionVersion, scene_.to_json().dump());
    c.section("build", kRunSectionVersion, this_build().dump());
    const std::uint64_t rows = fs::file_size(out_ / "timeseries.tsv");
    c.section("run", kRunSectionVersion, bytes_of([&](StateWriter& w, std::ostream&) {
                w.value(static_cast<std::uint64_t>(sample_));
                w.value(rows);
                w.value(static_cast<std::uint64_t>(snapshots_));
                w.value(next_snapshot_strain_);
                w.value(runtime_before_);
              }));
    // The columns' series, then the internal ones (choose_internal_series), each under its name.
    c.section("series", kRunSectionVersion, bytes_of([&](StateWriter& w, std::ostream&) {
                w.value(static_cast<std::uint64_t>(series_.size() + internal_series_.size()));
                for (std::size_t k = 0; k < series_.size(); ++k) {
                  w.tag(columns_[k]);
                  w.vector(series_[k]);
                }
                for (std::size_t k = 0; k < internal_series_.size(); ++k) {
                  w.tag(internal_[k]);
                  w.vector(internal_series_[k]);
                }
              }));
    for (const auto& a : accumulators_) {
      c.section(a->observable(), kRunSectionVersion, bytes_of([&](StateWriter&, std::ostream& o) { a->save(o); }));
    }
    engine_->restart_point();
    c.section("engine", kRunSectionVersion, bytes_of([&](StateWriter&, std::ostream& o) { engine_->save_state(o); }));
    write_atomic(out_ / "checkpoint", c.finish());
    last_checkpoint_strain_ = clock();
    checkpointed_rows_ = rows;
  }

  // What the checkpoint's "build" section records: the program, version, commit, build id
  // (cli_support.hpp) and engine. A resume by another build is refused (the trajectory is
  // bit-identical only within one build) unless --allow-other-build.
  json this_build() const {
    json b = generated_by(scene_);
    b["engine"] = scene_.engine;
    return b;
  }

  // The checkpoint's scene (its JSON text) against this scene: another engine is named as such.
  void check_engine(const std::string& text) const {
    const json stored = json::parse(text, nullptr, false);
    if (stored.is_discarded() || !stored.is_object()) throw CheckpointError("the scene section is not JSON");
    const json model = stored.value("model", json::object());
    const std::string engine = model.is_object() ? model.value("engine", std::string("?")) : std::string("?");
    if (engine != scene_.engine) {
      throw RunError("--resume: the checkpoint in " + out_.string() + " was written by engine '" + engine +
                     "', and the scene asks for engine '" + scene_.engine +
                     "' (a checkpoint continues only the run that wrote it: use another --out)");
    }
  }

  void check_build(const std::optional<json>& stored) const {
    if (options_.allow_other_build) return;
    const json mine = this_build();
    if (!stored) {
      throw RunError("--resume: the checkpoint in " + out_.string() +
                     " records no build (it was written by a jamscale-sim before checkpoints named their "
                     "build); this build is " + mine.value("build_id", std::string("?")) +
                     " (--allow-other-build continues it anyway, without the guarantee of a bit-identical resume)");
    }
    const std::string id = stored->is_object() ? stored->value("build_id", std::string()) : std::string();
    if (id.empty() || id != mine.value("build_id", std::string("?"))) {
      const std::string who = stored->is_object()
                                  ? stored->value("version", std::string("?")) + " (" +
                                        stored->value("git_commit", std::string("?")) + "), build " +
                                        (id.empty() ? std::string("?") : id)
                                  : std::string("?");
      throw RunError("--resume: the checkpoint in " + out_.string() + " was written by another build: jamscale-sim " +
                     who + "; this is " + mine.value("version", std::string("?")) + " (" +
                     mine.value("git_commit", std::string("?")) + "), build " + mine.value("build_id", std::string("?")) +
                     " (--allow-other-build continues it anyway, without the guarantee of a bit-identical resume)");
    }
  }

  template <class Write>
  static std::string bytes_of(const Write& write) {
    std::ostringstream out(std::ios::binary);
    StateWriter w(out);
    write(w, out);
    return out.str();
  }

  void load_checkpoint() {
    load_checkpoint_bytes(slurp_binary(out_ / "checkpoint"));
    // Rows written after the checkpoint are written again, identically. The file only grows
    // after a checkpoint: one shorter than the checkpoint says was cut by someone (and a corrupt
    // size must not make a sparse file of petabytes).
    const std::uint64_t have = fs::exists(out_ / "timeseries.tsv") ? fs::file_size(out_ / "timeseries.tsv") : 0;
    if (timeseries_size_ > have) {
      throw RunError("--resume: the checkpoint in " + out_.string() + " continues a timeseries.tsv of " +
                     std::to_string(timeseries_size_) + " bytes, and the file has " + std::to_string(have) +
                     " (it was cut or replaced: start the run again with another --out)");
    }
    fs::resize_file(out_ / "timeseries.tsv", timeseries_size_);
    checkpointed_rows_ = timeseries_size_;
    last_checkpoint_strain_ = clock();
  }

 public:
  // Sets the runner up as run() does, without touching the output directory (the fuzz target of
  // the checkpoint loader and its replay test).
  void setup() {
    engine_ = make_engine<D>(scene_);
    // Samples every `every` of the clock (strain, or collisions per particle at shear_rate = 0:
    // Scene::Clock); a last, shorter interval ends exactly at the run length.
    total_samples_ = static_cast<std::size_t>(std::ceil(scene_.strain / scene_.every - 1e-9));
    first_averaged_ = static_cast<std::size_t>(std::floor(scene_.transient / scene_.every + 1e-9)) + 1;
    const std::size_t averaged = total_samples_ >= first_averaged_ ? total_samples_ - first_averaged_ + 1 : 0;
    for (const auto& o : scene_.observables) {
      const sim::ObservableSpec* spec = find_observable(o);
      if (spec && spec->kind == ObservableKind::kRunLevel) {
        accumulators_.push_back(make_accumulator<D>(o, scene_, averaged, *engine_));
      } else if (!spec || spec->kind == ObservableKind::kPerSample) {
        columns_.push_back(o);
      }
    }
    series_.assign(columns_.size(), {});
    choose_internal_series();
  }

  // The checkpoint's bytes into this runner, as --resume reads them; throws RunError naming the
  // checkpoint and the reason when they are refused.
  void load_checkpoint_bytes(const std::string& bytes) {
    const std::string tag = CheckpointReader::leading_tag(bytes);
    try {
      if (tag == kCheckpointMagicV3) {
        std::istringstream in(bytes, std::ios::binary);
        load_checkpoint_v3(in);
      } else if (tag == kCheckpointMagic) {
        load_sections(CheckpointReader(bytes));
      } else {
        throw CheckpointError("not a jamscale checkpoint");
      }
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const RunError*>(&e)) throw;
      throw RunError("--resume: cannot read " + (out_ / "checkpoint").string() + ": " + e.what() +
                     " (the run can be started again with another --out)");
    } catch (const std::invalid_argument& e) {
      // A state the engine's own checks refuse (a box below twice the neighbour range, ...):
      // found by scripts/fuzz, target checkpoint (tests/corpus/checkpoint/box-length-near-zero).
      throw RunError("--resume: " + (out_ / "checkpoint").string() + " holds a state the engine refuses: " +
                     e.what() + " (the run can be started again with another --out)");
    }
  }

  // The loaded state advanced by `fraction` of a sample interval on the run's clock, as the run
  // after --resume would go on (CheckpointLoader::advance).
  void advance_loaded(double fraction) { advance_clock(clock() + fraction * scene_.every); }

 private:

  static std::string slurp_binary(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    if (!in) throw RunError("--resume: cannot read " + p.string());
    return s.str();
  }

  void check_scene(const std::string& text) const {
    if (text != scene_.to_json().dump()) {
      throw RunError("--resume: the checkpoint in " + out_.string() +
                     " was written by a different scene (compare summary.json's scene)");
    }
  }

  void load_sections(const CheckpointReader& c) {
    const std::string scene_text = c.bytes("scene", kRunSectionVersion);
    check_engine(scene_text);
    std::optional<json> build;
    if (c.has("build")) {
      build = json::parse(c.bytes("build", kRunSectionVersion), nullptr, false);
      if (build->is_discarded()) throw CheckpointError("the build section is not JSON");
    }
    check_build(build);
    check_scene(scene_text);
    {
      std::istringstream in(c.bytes("run", kRunSectionVersion), std::ios::binary);
      StateReader r(in);
      sample_ = r.value<std::uint64_t>();
      timeseries_size_ = r.value<std::uint64_t>();
      snapshots_ = r.value<std::uint64_t>();
      next_snapshot_strain_ = r.value<double>();
      runtime_before_ = r.value<double>();
    }
    {
      std::istringstream in(c.bytes("series", kRunSectionVersion), std::ios::binary);
      StateReader r(in);
      const auto stored = r.value<std::uint64_t>();
      if (stored == series_.size() && !internal_.empty()) throw missing_internal_series();
      if (stored != series_.size() + internal_series_.size()) {
        throw RunError("--resume: checkpoint has a different column set");
      }
      for (std::size_t k = 0; k < series_.size(); ++k) {
        r.expect_tag(columns_[k]);
        r.vector(series_[k]);
      }
      for (std::size_t k = 0; k < internal_series_.size(); ++k) {
        r.expect_tag(internal_[k]);
        r.vector(internal_series_[k]);
      }
    }
    std::size_t sections = build ? 5 : 4;  // scene, build (since it was written), run, series, engine
    for (auto& a : accumulators_) {
      if (!c.has(a->observable())) {
        throw RunError("--resume: the checkpoint has no state for '" + a->observable() + "'");
      }
      std::istringstream in(c.bytes(a->observable(), kRunSectionVersion), std::ios::binary);
      a->load(in);
      ++sections;
    }
    if (c.names().size() != sections) {
      throw RunError("--resume: the checkpoint accumulates other observables than the scene asks for");
    }
    std::istringstream in(c.bytes("engine", kRunSectionVersion), std::ios::binary);
    engine_->load_state(in);
  }

  // The positional layout of earlier builds: the series, then the three accumulators of that
  // time in a fixed order, each behind a presence flag, then the engine.
  void load_checkpoint_v3(std::istream& in) {
    StateReader r(in);
    r.expect_tag(kCheckpointMagicV3);
    const auto n = r.value<std::uint64_t>();
    if (n > (1u << 24)) throw CheckpointError("corrupt scene length");
    std::string scene_text(n, '\0');
    in.read(scene_text.data(), static_cast<std::streamsize>(n));
    if (!in) throw CheckpointError("truncated");
    check_engine(scene_text);
    check_build(std::nullopt);
    check_scene(scene_text);
    sample_ = r.value<std::uint64_t>();
    timeseries_size_ = r.value<std::uint64_t>();
    snapshots_ = r.value<std::uint64_t>();
    next_snapshot_strain_ = r.value<double>();
    runtime_before_ = r.value<double>();
    if (r.value<std::uint64_t>() != series_.size()) throw RunError("--resume: checkpoint has a different column set");
    if (!internal_.empty()) throw missing_internal_series();
    for (auto& s : series_) r.vector(s);
    for (const char* o : {"velocity_decorrelation_strain", "correlation_length", "lever_rate_exponent"}) {
      RunAccumulator<D>* a = nullptr;
      for (auto& x : accumulators_) {
        if (x->observable() == o) a = x.get();
      }
      if (r.value<bool>() != (a != nullptr)) throw RunError("--resume: checkpoint mismatch");
      if (a) a->load(in);
    }
    engine_->load_state(in);
  }

  // A checkpoint of a build that kept only the columns cannot give the ratios their weights.
  RunError missing_internal_series() const {
    std::string names;
    for (const auto& n : internal_) names += (names.empty() ? "" : ", ") + n;
    return RunError("--resume: the checkpoint in " + out_.string() + " holds no series of " + names +
                    ", which this build's run estimators need (start the run again with another --out)");
  }

  void write_tables() {
    for (const auto& a : accumulators_) a->write_tables(out_);
  }

  void write_summary(const std::string& status, const std::string& failure, double runtime) {
    json obs = json::object();
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      obs[columns_[k]] = summary_entry(find_observable(columns_[k]), series_[k]);
    }
    // Other estimates of recorded columns (kSummaryOnly: the lever group's lever_particle and
    // lever_mean).
    for (const auto& spec : observable_specs()) {
      if (spec.kind != ObservableKind::kSummaryOnly) continue;
      const auto c = std::find(columns_.begin(), columns_.end(), spec.source);
      if (c == columns_.end()) continue;
      obs[spec.name] = summary_entry(&spec, series_[std::size_t(c - columns_.begin())]);
      obs[spec.name]["source"] = spec.source;
    }
    for (const auto& a : accumulators_) obs[a->observable()] = a->summary();
    // The dimensionless numbers of the state point: those observables the registry marks so,
    // and the engine's own (its descriptor's hook, e.g. p/k of a soft contact law).
    json dimensionless = json::object();
    for (const auto& o : scene_.observables) {
      const sim::ObservableSpec* spec = find_observable(o);
      if (spec && spec->dimensionless && obs.contains(o)) dimensionless[o] = obs[o]["mean"];
    }
    if (const auto* e = sim::engine_registry().find(scene_.engine); e && e->dimensionless) {
      e->dimensionless(scene_, obs, dimensionless);
    }
    json events = json::object();
    for (const auto& [k, v] : engine_->counters()) events[k] = v;
    std::vector<std::string> components = engine_->components();
    for (const auto& a : accumulators_) components.push_back(a->component());
    if (scene_.snapshot_every > 0) components.push_back("xyz-snapshots");
    components.push_back("block-averaging");
    json j{{"scene", scene_.to_json()},
           {"components", components},
           {"observables", obs},
           {"dimensionless", dimensionless},
           {"strain_done", engine_->strain()},
           {"samples_done", sample_},
           {"runtime_s", runtime},
           {"events", events},
           {"status", status},
           {"generated_by", generated_by(scene_)}};
    if (unsheared()) j["collisions_per_particle_done"] = clock();
    if (!failure.empty()) j["error"] = failure;
    write_atomic(out_ / "summary.json", j.dump(2) + "\n");
  }

  // The summary.json entry of a per-sample series x under its run estimator (observable_registry.hpp):
  // {mean (the value), error, samples, error_converged, estimator}, and for rms and ratio entries
  // the time mean of the instantaneous value as time_mean and time_mean_error. undefined_samples
  // counts the instants where x is undefined (left out of time means; weightless in a ratio).
  json summary_entry(const sim::ObservableSpec* spec, const std::vector<double>& x) const {
    const RunEstimator how = spec ? spec->estimator : RunEstimator::kMean;
    std::size_t undefined = 0;
    const Estimate time_mean = block_estimate(x, &undefined);
    json entry;
    if (how == RunEstimator::kMean && spec && !spec->zero_with.empty()) {
      std::vector<double> filled = x;
      const std::vector<double>& zero = series_of(spec->zero_with);
      for (std::size_t i = 0; i < filled.size(); ++i) {
        if (zero[i] == 0) filled[i] = 0;
      }
      entry = estimate_json(block_estimate(filled, &undefined));
    } else if (how == RunEstimator::kMean) {
      entry = estimate_json(time_mean);
    } else if (how == RunEstimator::kRms) {
      entry = estimate_json(rms_estimate(x));
    } else {
      entry = estimate_json(ratio_estimate(x, series_of(spec->weight), spec->power, spec->at_zero_weight));
      entry["weight"] = spec->weight;
    }
    entry["estimator"] = run_estimator_name(how);
    if (how != RunEstimator::kMean) {
      entry["time_mean"] = number_or_null(time_mean.mean);
      entry["time_mean_error"] = number_or_null(time_mean.error);
    }
    if (undefined) entry["undefined_samples"] = undefined;
    return entry;
  }

  const Scene& scene_;
  fs::path out_;
  RunOptions options_;
  std::unique_ptr<Engine<D>> engine_;
  std::size_t total_samples_ = 0, first_averaged_ = 1, sample_ = 0, snapshots_ = 0;
  double next_snapshot_strain_ = 0.0;
  double last_checkpoint_strain_ = 0.0;
  double runtime_before_ = 0.0;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> series_;
  std::vector<std::string> internal_;  ///< series kept for the run estimators, not columns
  std::vector<std::vector<double>> internal_series_;
  std::vector<std::unique_ptr<RunAccumulator<D>>> accumulators_;
  std::uint64_t timeseries_size_ = 0;    ///< of the checkpoint being resumed
  std::uint64_t checkpointed_rows_ = 0;  ///< timeseries.tsv's size at the last checkpoint
  std::unique_ptr<cli::DirectoryLock> lock_;
  cli::ProgressLine progress_{options_.quiet, scene_.strain, unsheared() ? "collisions per particle" : "strain"};
};

// A packing engine's scene (registry.hpp, EngineKind::kPacking): [system] packings packings from
// the seeds seed … seed + M − 1, each written into packings/<k>/ (its files, then its
// summary.json, each atomically: a packing with a summary.json is finished, and --resume skips
// it), then packings.tsv (one row per packing) and the ensemble's summary.json. A packing that
// did not converge is an outcome: recorded, the others still made, exit code 3 at the end.
class PackingRunner {
 public:
  PackingRunner(const Scene& scene, const EngineDescriptor& engine, fs::path out, RunOptions options)
      : scene_(scene), engine_(engine), out_(std::move(out)), options_(options) {}

  int run() {
    lock_ = lock_directory(out_, options_);
    prepare_directory();
    try {
      return run_locked();
    } catch (const cli::WriteError& e) {
      std::cerr << "jamscale-sim: error: " << e.what() << "\n";
      return kExitCannotWrite;
    } catch (const fs::filesystem_error& e) {
      std::cerr << "jamscale-sim: error: " << e.what() << "\n";
      return kExitCannotWrite;
    }
  }

 private:
  int run_locked() {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::string status = "completed";
    std::vector<std::string> failures;
    progress_.start(0);
    for (std::size_t k = 0; k < scene_.packings; ++k) {
      const fs::path dir = packing_dir(k);
      json summary;
      if (fs::exists(dir / "summary.json")) {
        summary = json::parse(slurp(dir / "summary.json"));
      } else {
        if (g_signal) {
          status = "interrupted";
          break;
        }
        summary = make(k);
        progress_.update(double(k + 1), false);
      }
      if (!summary.value("converged", false)) {
        failures.push_back("packing " + std::to_string(k) + " (seed " + std::to_string(scene_.seed + k) +
                           "): " + summary.value("status", std::string("?")) + ": " +
                           summary.value("message", std::string()));
      }
      done_.push_back(std::move(summary));
    }
    progress_.finish();
    if (status == "completed" && !failures.empty()) status = "not-converged";
    write_table();
    write_summary(status, failures);
    if (status == "interrupted") {
      std::cerr << "jamscale-sim: interrupted after " << done_.size() << " of " << scene_.packings
                << " packings; continue with --resume\n";
      return kExitInterrupted;
    }
    if (!failures.empty()) {
      std::cerr << "jamscale-sim: " << failures.size() << " of " << scene_.packings
                << " packings did not converge: " << failures.front() << "\n";
      return kExitEngineFailure;
    }
    return kExitCompleted;
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path packing_dir(std::size_t k) const {
    std::ostringstream name;
    name << std::setw(4) << std::setfill('0') << k;
    return out_ / "packings" / name.str();
  }

  // The scene is written first (scene.json); a resumed campaign must have the same one.
  void prepare_directory() {
    remove_stale_temporaries(out_);
    const fs::path scene_file = out_ / "scene.json";
    const std::string scene_text = scene_.to_json().dump(2) + "\n";
    if (options_.resume) {
      if (!fs::exists(scene_file)) throw RunError("--resume: no packing campaign (scene.json) in " + out_.string());
      if (slurp(scene_file) != scene_text) {
        throw RunError("--resume: the packings in " + out_.string() +
                       " were made from a different scene (compare its scene.json)");
      }
      return;
    }
    if (fs::exists(out_ / "summary.json") || fs::exists(scene_file) || fs::exists(out_ / "packings")) {
      throw RunError(out_.string() + " already holds packings: use --resume to continue, or another --out");
    }
    make_directories(out_ / "packings");
    write_atomic(scene_file, scene_text);
  }

  json make(std::size_t k) {
    const std::uint64_t seed = scene_.seed + k;
    const auto start = std::chrono::steady_clock::now();
    const PackingOutcome o = engine_.make_packing(scene_, seed);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const fs::path dir = packing_dir(k);
    fs::create_directories(dir);
    for (const auto& [name, text] : o.files) write_atomic(dir / name, text);
    json row = json::array({json::array({"seed", seed})});
    for (const auto& [name, value] : o.row) row.push_back(json::array({name, number_or_null(value)}));
    row.push_back(json::array({"seconds", seconds}));
    json summary = o.summary;
    summary["index"] = k;
    summary["seed"] = seed;
    summary["status"] = o.status;
    summary["converged"] = o.converged;
    if (!o.message.empty()) summary["message"] = o.message;
    summary["runtime_s"] = seconds;
    summary["components"] = o.components;
    summary["row"] = row;
    summary["files"] = [&] {
      json f = json::array();
      for (const auto& file : o.files) f.push_back(file.first);
      return f;
    }();
    if (components_.empty()) components_ = o.components;
    write_atomic(dir / "summary.json", summary.dump(2) + "\n");
    return summary;
  }

  // packings.tsv: one row per finished packing, the columns of its summary's `row`.
  void write_table() const {
    std::ostringstream t;
    t << "# jamscale-sim " << version_string() << " (" << git_commit() << "), scene '" << scene_.name
      << "', engine " << scene_.engine << ", " << scene_.dimension << "D, N = " << scene_.particles << "\n"
      << "# one row per packing (packings/<k>/summary.json has the rest); isostatic and converged are 1 or 0\n";
    bool header = false;
    for (const auto& s : done_) {
      const json& row = s["row"];
      if (!header) {
        for (std::size_t c = 0; c < row.size(); ++c) t << (c ? "\t" : "") << row[c][0].get<std::string>();
        t << '\n';
        header = true;
      }
      for (std::size_t c = 0; c < row.size(); ++c) {
        const json& v = row[c][1];
        t << (c ? "\t" : "") << (v.is_number() ? exact_decimal(v.get<double>()) : std::string("nan"));
      }
      t << '\n';
    }
    write_atomic(out_ / "packings.tsv", t.str());
  }

  // The ensemble: per column of packings.tsv, the mean over the converged packings and its
  // standard error (independent packings: σ/√M).
  void write_summary(const std::string& status, const std::vector<std::string>& failures) const {
    std::map<std::string, std::vector<double>> columns;
    std::vector<std::string> order;
    std::size_t converged = 0, isostatic = 0;
    double runtime = 0;
    for (const auto& s : done_) {
      runtime += s.value("runtime_s", 0.0);
      if (!s.value("converged", false)) continue;
      ++converged;
      for (const auto& c : s["row"]) {
        const std::string name = c[0].get<std::string>();
        if (!columns.count(name)) order.push_back(name);
        if (c[1].is_number()) columns[name].push_back(c[1].get<double>());
        if (name == "isostatic" && c[1] == 1.0) ++isostatic;
      }
    }
    json means = json::object();
    for (const auto& name : order) {
      if (name == "seed") continue;
      const auto& x = columns[name];
      double mean = 0, var = 0;
      for (double v : x) mean += v;
      mean /= double(x.size());
      for (double v : x) var += (v - mean) * (v - mean);
      const double error = x.size() > 1 ? std::sqrt(var / double(x.size() - 1) / double(x.size())) : std::nan("");
      means[name] = {{"mean", number_or_null(mean)}, {"error", number_or_null(error)}, {"samples", x.size()}};
    }
    json j{{"scene", scene_.to_json()},
           {"kind", engine_kind_name(engine_.kind)},
           {"components", components_.empty() ? engine_.components : components_},
           {"packings",
            {{"requested", scene_.packings}, {"done", done_.size()}, {"converged", converged},
             {"isostatic", isostatic}, {"table", "packings.tsv"}, {"folders", "packings/<k>/ (k with 4 digits)"}}},
           {"means", means},
           {"runtime_s", runtime},
           {"status", status},
           {"generated_by", generated_by(scene_)}};
    if (engine_.packing_observables) j["observables"] = engine_.packing_observables(scene_, means);
    if (!failures.empty()) j["failures"] = failures;
    // One packing: its summary entries and files also beside the ensemble's summary.json
    // (INTERFACE.md § Engines: `packing`, packing.xyz, contacts.tsv).
    if (scene_.packings == 1 && done_.size() == 1) {
      for (const auto& [key, value] : done_[0].items()) {
        if (!j.contains(key) && key != "row" && key != "index") j[key] = value;
      }
      for (const auto& name : done_[0].value("files", json::array())) {
        const fs::path from = packing_dir(0) / name.get<std::string>();
        write_atomic(out_ / name.get<std::string>(), slurp(from));
      }
    }
    write_atomic(out_ / "summary.json", j.dump(2) + "\n");
  }

  const Scene& scene_;
  const EngineDescriptor& engine_;
  fs::path out_;
  RunOptions options_;
  std::vector<json> done_;  ///< the summaries of the finished packings, in order
  std::vector<std::string> components_;
  std::unique_ptr<cli::DirectoryLock> lock_;
  cli::ProgressLine progress_{options_.quiet, double(scene_.packings), "packings"};
};

}  // namespace

int run_scene(const Scene& scene, const fs::path& out, const RunOptions& options) {
  try {
    const EngineDescriptor* e = engine_registry().find(scene.engine);
    if (e && e->kind == EngineKind::kPacking) return PackingRunner(scene, *e, out, options).run();
    if (scene.dimension == 2) return Runner<2>(scene, out, options).run();
    return Runner<3>(scene, out, options).run();
  } catch (const cli::WriteError& e) {
    // Before the run started (the folder, its lock, the timeseries header): nothing to keep.
    throw RunError(e.what());
  }
}

struct CheckpointLoader::Impl {
  Scene scene;  // the runner keeps a reference: the loader owns the scene
  std::unique_ptr<Runner<2>> r2;
  std::unique_ptr<Runner<3>> r3;
};

CheckpointLoader::CheckpointLoader(const Scene& scene, const RunOptions& options)
    : impl_(std::make_unique<Impl>(Impl{scene, nullptr, nullptr})) {
  RunOptions o = options;
  o.resume = true;
  o.quiet = true;
  if (scene.dimension == 2) {
    impl_->r2 = std::make_unique<Runner<2>>(impl_->scene, fs::path(), o);
    impl_->r2->setup();
  } else {
    impl_->r3 = std::make_unique<Runner<3>>(impl_->scene, fs::path(), o);
    impl_->r3->setup();
  }
}

CheckpointLoader::~CheckpointLoader() = default;

void CheckpointLoader::load(const std::string& bytes) {
  if (impl_->r2) {
    impl_->r2->load_checkpoint_bytes(bytes);
  } else {
    impl_->r3->load_checkpoint_bytes(bytes);
  }
}

void CheckpointLoader::advance(double fraction) {
  if (impl_->r2) {
    impl_->r2->advance_loaded(fraction);
  } else {
    impl_->r3->advance_loaded(fraction);
  }
}


}  // namespace jamscale::simapp
