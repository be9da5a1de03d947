#include "runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "jamscale/analysis/blocking.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/observables.hpp"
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

constexpr const char* kCheckpointMagic = "jamscale-checkpoint-v3";

// Observables that are per-run results (from correlation functions), not per-sample columns.
bool is_run_level(const std::string& o) {
  return o == "velocity_decorrelation_strain" || o == "correlation_length" || o == "lever_rate_exponent";
}

std::string format_row_value(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

struct Estimate {
  double mean, error;
  std::size_t samples;
  bool converged;
};

// Block mean and error over the finite samples: a ratio such as μ = σ/p or 𝓙 is undefined
// (NaN) at an instant without contacts, and such instants are left out and counted.
Estimate block_estimate(const std::vector<double>& all, std::size_t* undefined = nullptr) {
  std::vector<double> x;
  x.reserve(all.size());
  for (double v : all) {
    if (std::isfinite(v)) x.push_back(v);
  }
  if (undefined) *undefined = all.size() - x.size();
  if (x.size() < 2) return {x.empty() ? std::nan("") : x[0], std::nan(""), x.size(), false};
  const auto b = analysis::block_average(x);
  return {b.mean, b.error, b.samples, b.converged};
}

// Mean and standard error over the finite per-block values.
Estimate over_blocks(double overall, const std::vector<double>& per_block) {
  std::vector<double> v;
  for (double x : per_block) {
    if (std::isfinite(x) && x >= 0) v.push_back(x);
  }
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  if (!v.empty()) mean /= double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  const double err = v.size() > 1 ? std::sqrt(var / double(v.size() - 1) / double(v.size())) : std::nan("");
  return {overall, err, v.size(), v.size() > 1};
}

template <int D>
class Runner {
 public:
  Runner(const Scene& scene, fs::path out, RunOptions options)
      : scene_(scene), out_(std::move(out)), options_(options) {}

  int run() {
    prepare_directory();
    engine_ = make_engine<D>(scene_);
    // Samples every `every` of strain; a last, shorter interval ends exactly at the total strain.
    total_samples_ = static_cast<std::size_t>(std::ceil(scene_.strain / scene_.every - 1e-9));
    first_averaged_ = static_cast<std::size_t>(std::floor(scene_.transient / scene_.every + 1e-9)) + 1;
    const std::size_t averaged = total_samples_ >= first_averaged_ ? total_samples_ - first_averaged_ + 1 : 0;
    if (scene_.wants("velocity_decorrelation_strain")) {
      const auto lag = static_cast<std::size_t>(std::llround(scene_.correlation_max_strain / scene_.every));
      vcorr_.emplace(std::max<std::size_t>(lag, 1), scene_.error_blocks, averaged);
    }
    if (scene_.wants("correlation_length")) {
      tcorr_.emplace(scene_.correlation_bin, scene_.correlation_strip, scene_.error_blocks, averaged);
    }
    if (scene_.wants("lever_rate_exponent")) {
      lever_rate_.emplace();
      engine_->enable_lever_trace();
    }
    for (const auto& o : scene_.observables) {
      if (!is_run_level(o)) columns_.push_back(o);
    }
    series_.assign(columns_.size(), {});
    if (options_.resume) {
      load_checkpoint();
    } else {
      start_timeseries();
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto start = std::chrono::steady_clock::now();
    std::string failure;
    std::string status = "completed";
    try {
      while (sample_ < total_samples_) {
        if (g_signal) {
          status = "interrupted";
          break;
        }
        const double target = std::min(double(sample_ + 1) * scene_.every, scene_.strain);
        engine_->advance_to_strain(target);
        ++sample_;
        record_sample();
        if (engine_->strain() >= last_checkpoint_strain_ + scene_.checkpoint_every - 1e-12) {
          const double so_far = elapsed(start);
          runtime_before_ += so_far;  // the checkpoint stores the run time up to here
          write_checkpoint();
          runtime_before_ -= so_far;
        }
        progress(start);
      }
    } catch (const EngineError& e) {
      // A jammed state (a state of self-stress) is an outcome of the run, not a crash: the last
      // good state is kept as last_state.xyz for inspection or a restart.
      status = e.kind() == EngineError::Kind::kJammed ? "jammed" : "failed";
      failure = e.what();
      try {
        write_atomic(out_ / "last_state.xyz", xyz_text<D>(engine_->snapshot(kPositions)));
      } catch (const std::exception&) {
        // the state itself is what failed: nothing more to save
      }
    }
    if (progress_shown_) std::cerr << "\n";
    const double runtime = runtime_before_ + elapsed(start);
    const bool stopped = status == "failed" || status == "jammed";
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
      std::cerr << "jamscale-sim: interrupted at strain " << engine_->strain()
                << "; continue with --resume\n";
      return kExitInterrupted;
    }
    return kExitCompleted;
  }

 private:
  static double elapsed(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  void prepare_directory() {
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
    fs::create_directories(out_);
    if (scene_.snapshot_every > 0) fs::create_directories(out_ / "snapshots");
  }

  unsigned snapshot_fields() const {
    unsigned f = kContacts;
    for (const char* o : {"lever", "nonaffine_velocity", "power_injected", "power_dissipated",
                          "velocity_decorrelation_strain", "correlation_length"}) {
      if (scene_.wants(o)) f |= kVelocities;
    }
    if (scene_.wants("correlation_length") || scene_.snapshot_every > 0) f |= kPositions | kVelocities;
    return f;
  }

  void start_timeseries() {
    std::ofstream ts(out_ / "timeseries.tsv", std::ios::trunc);
    ts << "# jamscale-sim " << version_string() << " (" << git_commit() << "), scene '" << scene_.name
       << "', engine " << scene_.engine << ", " << scene_.dimension << "D, N = " << scene_.particles << "\n"
       << "# one row per sample, every " << scene_.every << " of strain; rows with strain <= transient = "
       << scene_.transient << " are left out of the averages in summary.json\n"
       << "strain\ttime";
    for (const auto& c : columns_) ts << '\t' << c;
    ts << '\n';
    ts.flush();
    if (!ts) throw RunError("cannot write " + (out_ / "timeseries.tsv").string());
  }

  void record_sample() {
    const bool averaged = sample_ >= first_averaged_;
    const Snapshot<D> s = engine_->snapshot(snapshot_fields());
    const auto obs = instantaneous_observables<D>(s);
    std::ofstream ts(out_ / "timeseries.tsv", std::ios::app);
    ts << format_row_value(s.strain) << '\t' << format_row_value(s.time);
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      const auto it = obs.find(columns_[k]);
      const double v = it == obs.end() ? std::nan("") : it->second;
      ts << '\t' << format_row_value(v);
      if (averaged) series_[k].push_back(v);
    }
    ts << '\n';
    if (lever_rate_) {
      // The trace of the steps up to this sample; after the transient only.
      const auto trace = engine_->take_lever_trace();
      if (averaged) lever_rate_->add(trace);
    }
    if (averaged) {
      if (vcorr_) vcorr_->add_sample<D>(s);
      if (tcorr_) tcorr_->add_sample<D>(s);
    }
    if (scene_.snapshot_every > 0 && s.strain >= next_snapshot_strain_ - 1e-12) {
      std::ostringstream name;
      name << std::setw(6) << std::setfill('0') << snapshots_ << ".xyz";
      write_atomic(out_ / "snapshots" / name.str(), xyz_text<D>(s));
      ++snapshots_;
      next_snapshot_strain_ += scene_.snapshot_every;
    }
  }

  void write_checkpoint() {
    std::ostringstream out(std::ios::binary);
    StateWriter w(out);
    w.tag(kCheckpointMagic);
    w.tag(scene_.to_json().dump());
    w.value(static_cast<std::uint64_t>(sample_));
    w.value(static_cast<std::uint64_t>(fs::file_size(out_ / "timeseries.tsv")));
    w.value(static_cast<std::uint64_t>(snapshots_));
    w.value(next_snapshot_strain_);
    w.value(runtime_before_);
    w.value(static_cast<std::uint64_t>(series_.size()));
    for (const auto& s : series_) w.vector(s);
    w.value(vcorr_.has_value());
    if (vcorr_) vcorr_->save(out);
    w.value(tcorr_.has_value());
    if (tcorr_) tcorr_->save(out);
    w.value(lever_rate_.has_value());
    if (lever_rate_) lever_rate_->save(out);
    engine_->restart_point();
    engine_->save_state(out);
    write_atomic(out_ / "checkpoint", out.str());
    last_checkpoint_strain_ = engine_->strain();
  }

  void load_checkpoint() {
    std::ifstream in(out_ / "checkpoint", std::ios::binary);
    StateReader r(in);
    try {
      r.expect_tag(kCheckpointMagic);
      const std::string scene_text = [&] {
        const auto n = r.value<std::uint64_t>();
        std::string t(n, '\0');
        in.read(t.data(), static_cast<std::streamsize>(n));
        return t;
      }();
      if (scene_text != scene_.to_json().dump()) {
        throw RunError("--resume: the checkpoint in " + out_.string() +
                       " was written by a different scene (compare summary.json's scene)");
      }
      sample_ = r.value<std::uint64_t>();
      const auto ts_size = r.value<std::uint64_t>();
      snapshots_ = r.value<std::uint64_t>();
      next_snapshot_strain_ = r.value<double>();
      runtime_before_ = r.value<double>();
      const auto ncol = r.value<std::uint64_t>();
      if (ncol != series_.size()) throw RunError("--resume: checkpoint has a different column set");
      for (auto& s : series_) r.vector(s);
      if (r.value<bool>() != vcorr_.has_value()) throw RunError("--resume: checkpoint mismatch");
      if (vcorr_) vcorr_->load(in);
      if (r.value<bool>() != tcorr_.has_value()) throw RunError("--resume: checkpoint mismatch");
      if (tcorr_) tcorr_->load(in);
      if (r.value<bool>() != lever_rate_.has_value()) throw RunError("--resume: checkpoint mismatch");
      if (lever_rate_) lever_rate_->load(in);
      engine_->load_state(in);
      // Rows written after the checkpoint are written again, identically.
      fs::resize_file(out_ / "timeseries.tsv", ts_size);
      last_checkpoint_strain_ = engine_->strain();
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const RunError*>(&e)) throw;
      throw RunError("--resume: cannot read " + (out_ / "checkpoint").string() + ": " + e.what());
    }
  }

  void progress(std::chrono::steady_clock::time_point start) {
    if (options_.quiet || !isatty(STDERR_FILENO)) return;
    const double t = elapsed(start);
    const double done = engine_->strain();
    const double rate = t > 0 ? (done - start_strain()) / t : 0;
    const double left = rate > 0 ? (scene_.strain - done) / rate : 0;
    std::fprintf(stderr, "\rstrain %.4g / %.4g   %.3g strain/s   %.0f s left   ", done,
                 scene_.strain, rate, left);
    progress_shown_ = true;
  }
  double start_strain() {
    if (!start_strain_) start_strain_ = engine_->strain() - scene_.every;
    return *start_strain_;
  }

  void write_tables() {
    if (vcorr_) {
      std::ostringstream t;
      t << "# C(dgamma) = <V_r(gamma).V_r(gamma+dgamma)>/<|V_r|^2> over pairs in contact at gamma\n"
        << "# blocks: " << vcorr_->blocks() << " consecutive blocks of time origins\nlag_strain\tC";
      for (std::size_t b = 0; b < vcorr_->blocks(); ++b) t << "\tC_block" << b;
      t << '\n';
      const auto c = vcorr_->correlation();
      std::vector<std::vector<double>> blocks;
      for (std::size_t b = 0; b < vcorr_->blocks(); ++b) blocks.push_back(vcorr_->block_correlation(b));
      for (std::size_t k = 0; k < c.size(); ++k) {
        t << format_row_value(double(k) * scene_.every) << '\t' << format_row_value(c[k]);
        for (const auto& bc : blocks) t << '\t' << format_row_value(bc[k]);
        t << '\n';
      }
      write_atomic(out_ / "velocity_correlation.tsv", t.str());
    }
    if (lever_rate_) {
      std::ostringstream t;
      t << "# -dL/dgamma between collisions against L (rms non-affine velocity / (rate <d>)), "
           "binned in log L; a bin enters the fitted exponent with count >= 20 and a positive mean\n"
        << "lever\tminus_dlever_dstrain\terror\tcount\n";
      for (const auto& b : lever_rate_->bins()) {
        t << format_row_value(b.lever) << '\t' << format_row_value(b.rate) << '\t'
          << format_row_value(b.rate_error) << '\t' << b.count << '\n';
      }
      write_atomic(out_ / "lever_rate.tsv", t.str());
    }
    if (tcorr_) {
      std::ostringstream t;
      t << "# C_perp(x) = <u_y(R) u_y(R + x e_x)>/<u_y^2>, pairs with |dy| (and |dz|) < "
        << scene_.correlation_strip << "\nx\tC\n";
      const auto c = tcorr_->correlation();
      for (std::size_t k = 0; k < c.size(); ++k) {
        t << format_row_value((double(k) + 0.5) * tcorr_->bin_width()) << '\t' << format_row_value(c[k]) << '\n';
      }
      write_atomic(out_ / "transverse_velocity_correlation.tsv", t.str());
    }
  }

  void write_summary(const std::string& status, const std::string& failure, double runtime) {
    json obs = json::object();
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      std::size_t undefined = 0;
      const Estimate e = block_estimate(series_[k], &undefined);
      obs[columns_[k]] = {{"mean", std::isfinite(e.mean) ? json(e.mean) : json(nullptr)},
                          {"error", std::isfinite(e.error) ? json(e.error) : json(nullptr)},
                          {"samples", e.samples}, {"error_converged", e.converged}};
      if (undefined) obs[columns_[k]]["undefined_samples"] = undefined;
    }
    if (vcorr_) {
      std::vector<double> per_block;
      for (std::size_t b = 0; b < vcorr_->blocks(); ++b) {
        const double lag = VelocityCorrelation::crossing(vcorr_->block_correlation(b), scene_.decorrelation_fraction);
        per_block.push_back(lag >= 0 ? lag * scene_.every : std::nan(""));
      }
      const double lag = VelocityCorrelation::crossing(vcorr_->correlation(), scene_.decorrelation_fraction);
      const Estimate e = over_blocks(lag >= 0 ? lag * scene_.every : std::nan(""), per_block);
      obs["velocity_decorrelation_strain"] = {{"mean", e.mean}, {"error", e.error}, {"samples", e.samples},
                                              {"error_converged", e.converged},
                                              {"definition", "C falls below decorrelation_fraction"}};
    }
    if (lever_rate_) {
      const auto fit = lever_rate_->exponent();
      obs["lever_rate_exponent"] = {{"mean", std::isfinite(fit.exponent) ? json(fit.exponent) : json(nullptr)},
                                    {"error", std::isfinite(fit.error) ? json(fit.error) : json(nullptr)},
                                    {"samples", fit.bins}, {"rates", lever_rate_->segments_rates()},
                                    {"error_converged", false}};
    }
    if (tcorr_) {
      std::vector<double> per_block;
      for (std::size_t b = 0; b < tcorr_->blocks(); ++b) per_block.push_back(tcorr_->first_minimum(tcorr_->block_correlation(b)));
      const Estimate e = over_blocks(tcorr_->first_minimum(tcorr_->correlation()), per_block);
      obs["correlation_length"] = {{"mean", e.mean}, {"error", e.error}, {"samples", e.samples},
                                   {"error_converged", e.converged},
                                   {"definition", "first minimum of C_perp(x)"}};
    }
    json dimensionless = json::object();
    if (obs.contains("viscous_number")) dimensionless["viscous_number"] = obs["viscous_number"]["mean"];
    if (scene_.has("model", "stiffness") && obs.contains("pressure") && obs["pressure"]["mean"].is_number()) {
      // Distance from the hard limit of a soft contact law: p/k (p d_s/k in 3D; d_s = 1).
      dimensionless["pressure_over_stiffness"] = obs["pressure"]["mean"].get<double>() / scene_.number("model", "stiffness");
    }
    json events = json::object();
    for (const auto& [k, v] : engine_->counters()) events[k] = v;
    std::vector<std::string> components = engine_->components();
    if (vcorr_) components.push_back("velocity-autocorrelation");
    if (tcorr_) components.push_back("transverse-velocity-correlation");
    if (lever_rate_) components.push_back("lever-rate-histogram");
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
           {"generated_by", {{"program", "jamscale-sim"}, {"version", std::string(version_string())},
                             {"git_commit", std::string(git_commit())}}}};
    if (!failure.empty()) j["error"] = failure;
    write_atomic(out_ / "summary.json", j.dump(2) + "\n");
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
  std::optional<VelocityCorrelation> vcorr_;
  std::optional<LeverRateHistogram> lever_rate_;
  std::optional<TransverseCorrelation> tcorr_;
  bool progress_shown_ = false;
  std::optional<double> start_strain_;
};

}  // namespace

int run_scene(const Scene& scene, const fs::path& out, const RunOptions& options) {
  if (scene.dimension == 2) return Runner<2>(scene, out, options).run();
  return Runner<3>(scene, out, options).run();
}

}  // namespace jamscale::simapp
