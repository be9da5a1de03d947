#include "accumulators.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cli_support.hpp"
#include "jamscale/sim/observables.hpp"

namespace jamscale::simapp {

namespace fs = std::filesystem;
using nlohmann::json;
using jamscale::cli::write_atomic;

namespace {

std::string row_value(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// Mean over the whole run and the standard error of the finite per-block values.
json over_blocks(double overall, const std::vector<double>& per_block, const char* definition) {
  std::vector<double> v;
  for (double x : per_block) {
    if (std::isfinite(x) && x >= 0) v.push_back(x);
  }
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  if (!v.empty()) mean /= double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  const double err = v.size() > 1 ? std::sqrt(var / double(v.size() - 1) / double(v.size())) : std::nan("");
  return {{"mean", number_or_null(overall)}, {"error", number_or_null(err)}, {"samples", v.size()},
          {"error_converged", v.size() > 1}, {"definition", definition}};
}

// ε_v: C(Δγ) of the contacts' relative non-affine velocities (velocity_correlation.tsv).
template <int D>
class DecorrelationStrain final : public RunAccumulator<D> {
 public:
  DecorrelationStrain(const sim::Scene& scene, std::size_t averaged)
      : every_(scene.every),
        fraction_(scene.decorrelation_fraction),
        c_(std::max<std::size_t>(static_cast<std::size_t>(std::llround(scene.correlation_max_strain / scene.every)), 1),
           scene.error_blocks, averaged) {}
  std::string observable() const override { return "velocity_decorrelation_strain"; }
  std::string component() const override { return "velocity-autocorrelation"; }
  void add(const sim::Snapshot<D>& s, sim::Engine<D>&, bool averaged) override {
    if (averaged) c_.add_sample<D>(s);
  }
  void save(std::ostream& out) const override { c_.save(out); }
  void load(std::istream& in) override { c_.load(in); }
  void write_tables(const fs::path& dir) const override {
    std::ostringstream t;
    t << "# C(dgamma) = <V_r(gamma).V_r(gamma+dgamma)>/<|V_r|^2> over pairs in contact at gamma\n"
      << "# blocks: " << c_.blocks() << " consecutive blocks of time origins\nlag_strain\tC";
    for (std::size_t b = 0; b < c_.blocks(); ++b) t << "\tC_block" << b;
    t << '\n';
    const auto c = c_.correlation();
    std::vector<std::vector<double>> blocks;
    for (std::size_t b = 0; b < c_.blocks(); ++b) blocks.push_back(c_.block_correlation(b));
    for (std::size_t k = 0; k < c.size(); ++k) {
      t << row_value(double(k) * every_) << '\t' << row_value(c[k]);
      for (const auto& bc : blocks) t << '\t' << row_value(bc[k]);
      t << '\n';
    }
    write_atomic(dir / "velocity_correlation.tsv", t.str());
  }
  json summary() const override {
    auto strain = [&](const std::vector<double>& c) {
      const double lag = sim::VelocityCorrelation::crossing(c, fraction_);
      return lag >= 0 ? lag * every_ : std::nan("");
    };
    std::vector<double> per_block;
    for (std::size_t b = 0; b < c_.blocks(); ++b) per_block.push_back(strain(c_.block_correlation(b)));
    return over_blocks(strain(c_.correlation()), per_block, "C falls below decorrelation_fraction");
  }

 private:
  double every_, fraction_;
  sim::VelocityCorrelation c_;
};

// ℓ_c: first minimum of the transverse velocity correlation C_⊥(x).
template <int D>
class CorrelationLength final : public RunAccumulator<D> {
 public:
  CorrelationLength(const sim::Scene& scene, std::size_t averaged)
      : strip_(scene.correlation_strip),
        c_(scene.correlation_bin, scene.correlation_strip, scene.error_blocks, averaged) {}
  std::string observable() const override { return "correlation_length"; }
  std::string component() const override { return "transverse-velocity-correlation"; }
  void add(const sim::Snapshot<D>& s, sim::Engine<D>&, bool averaged) override {
    if (averaged) c_.add_sample<D>(s);
  }
  void save(std::ostream& out) const override { c_.save(out); }
  void load(std::istream& in) override { c_.load(in); }
  void write_tables(const fs::path& dir) const override {
    std::ostringstream t;
    t << "# C_perp(x) = <u_y(R) u_y(R + x e_x)>/<u_y^2>, pairs with |dy| (and |dz|) < " << strip_ << "\nx\tC\n";
    const auto c = c_.correlation();
    for (std::size_t k = 0; k < c.size(); ++k) {
      t << row_value((double(k) + 0.5) * c_.bin_width()) << '\t' << row_value(c[k]) << '\n';
    }
    write_atomic(dir / "transverse_velocity_correlation.tsv", t.str());
  }
  json summary() const override {
    std::vector<double> per_block;
    for (std::size_t b = 0; b < c_.blocks(); ++b) per_block.push_back(c_.first_minimum(c_.block_correlation(b)));
    return over_blocks(c_.first_minimum(c_.correlation()), per_block, "first minimum of C_perp(x)");
  }

 private:
  double strip_;
  sim::TransverseCorrelation c_;
};

// d𝓛/dγ ∼ −𝓛³ between collisions (lever_rate.tsv): the engine's lever trace, binned.
template <int D>
class LeverRate final : public RunAccumulator<D> {
 public:
  explicit LeverRate(sim::Engine<D>& engine) { engine.enable_lever_trace(); }
  std::string observable() const override { return "lever_rate_exponent"; }
  std::string component() const override { return "lever-rate-histogram"; }
  void add(const sim::Snapshot<D>&, sim::Engine<D>& engine, bool averaged) override {
    // The trace of the steps up to this sample (taken every sample); after the transient only.
    const auto trace = engine.take_lever_trace();
    if (averaged) h_.add(trace);
  }
  void save(std::ostream& out) const override { h_.save(out); }
  void load(std::istream& in) override { h_.load(in); }
  void write_tables(const fs::path& dir) const override {
    std::ostringstream t;
    t << "# -dL/dgamma between collisions against L (rms non-affine velocity / (rate <d>)), "
         "binned in log L; a bin enters the fitted exponent with count >= 20 and a positive mean\n"
      << "lever\tminus_dlever_dstrain\terror\tcount\n";
    for (const auto& b : h_.bins()) {
      t << row_value(b.lever) << '\t' << row_value(b.rate) << '\t' << row_value(b.rate_error) << '\t'
        << b.count << '\n';
    }
    write_atomic(dir / "lever_rate.tsv", t.str());
  }
  json summary() const override {
    const auto fit = h_.exponent();
    return {{"mean", number_or_null(fit.exponent)}, {"error", number_or_null(fit.error)},
            {"samples", fit.bins}, {"rates", h_.segments_rates()}, {"error_converged", false}};
  }

 private:
  sim::LeverRateHistogram h_;
};

}  // namespace

template <int D>
std::unique_ptr<RunAccumulator<D>> make_accumulator(const std::string& observable, const sim::Scene& scene,
                                                    std::size_t averaged, sim::Engine<D>& engine) {
  if (observable == "velocity_decorrelation_strain") return std::make_unique<DecorrelationStrain<D>>(scene, averaged);
  if (observable == "correlation_length") return std::make_unique<CorrelationLength<D>>(scene, averaged);
  if (observable == "lever_rate_exponent") return std::make_unique<LeverRate<D>>(engine);
  throw std::logic_error("no accumulator for the run-level observable '" + observable + "'");
}

template std::unique_ptr<RunAccumulator<2>> make_accumulator<2>(const std::string&, const sim::Scene&,
                                                                std::size_t, sim::Engine<2>&);
template std::unique_ptr<RunAccumulator<3>> make_accumulator<3>(const std::string&, const sim::Scene&,
                                                                std::size_t, sim::Engine<3>&);

}  // namespace jamscale::simapp
