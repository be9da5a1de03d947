#include "accumulators.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cli_support.hpp"
#include "jamscale/sim/observables.hpp"
#include "number_format.hpp"

namespace jamscale::simapp {

namespace fs = std::filesystem;
using nlohmann::json;
using jamscale::cli::write_atomic;

namespace {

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
      t << exact_decimal(double(k) * every_) << '\t' << exact_decimal(c[k]);
      for (const auto& bc : blocks) t << '\t' << exact_decimal(bc[k]);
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

// Half-width m of the parabola fitted around C_⊥'s first minimum: 5 bins, the fewest that leave
// the parabola's three parameters two degrees of freedom, so that one noisy bin does not set the
// vertex alone; a wider window adds the bias of C_⊥'s asymmetry about its minimum (the cubic term).
constexpr std::size_t kCorrelationHalfWindow = 2;

// ℓ_c: the vertex of a parabola through C_⊥(x) around its first minimum (sim::parabola_minimum),
// not quantized by the bins; its error is a jackknife over the error blocks, each leave-one-out
// sample located and fitted by the same rule.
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
      t << exact_decimal((double(k) + 0.5) * c_.bin_width()) << '\t' << exact_decimal(c[k]) << '\n';
    }
    write_atomic(dir / "transverse_velocity_correlation.tsv", t.str());
  }
  json summary() const override {
    const double w = c_.bin_width();
    const auto all = sim::parabola_minimum(c_.correlation(), w, kCorrelationHalfWindow);
    const auto wider = sim::parabola_minimum(c_.correlation(), w, kCorrelationHalfWindow + 1);
    std::vector<double> leave_one_out;
    for (std::size_t b = 0; b < c_.blocks(); ++b) {
      leave_one_out.push_back(
          sim::parabola_minimum(c_.correlation_without(b), w, kCorrelationHalfWindow).position);
    }
    const auto jk = sim::jackknife_error(leave_one_out);
    const double first_bin = c_.first_minimum(c_.correlation());
    json j = {
        {"mean", number_or_null(all.position)},
        {"error", number_or_null(std::isfinite(all.position) ? jk.error : std::nan(""))},
        {"samples", jk.used},
        // Converged when every leave-one-block-out sample gave an estimate.
        {"error_converged", std::isfinite(all.position) && jk.used == c_.blocks() && jk.used > 1},
        {"definition",
         "vertex of a least-squares parabola through the " +
             std::to_string(2 * kCorrelationHalfWindow + 1) +
             " bins of C_perp(x) centred on the first bin that is the lowest of them; "
             "error: jackknife over the error blocks"},
        {"error_method", "jackknife"},
        {"half_window_bins", kCorrelationHalfWindow},
        {"bin_width", w},
        {"window", {number_or_null(all.window_min), number_or_null(all.window_max)}},
        {"curvature", number_or_null(all.curvature)},
        {"first_minimum_bin", number_or_null(first_bin >= 0 ? first_bin : std::nan(""))},
        {"mean_wider_window", number_or_null(wider.position)}};
    if (!all.reason.empty()) j["reason"] = all.reason;
    return j;
  }

 private:
  double strip_;
  sim::TransverseCorrelation c_;
};

json fit_json(const sim::LeverRateFit& f) {
  return {{"exponent", number_or_null(f.exponent)},
          {"error", number_or_null(f.error)},
          {"error_unscaled", number_or_null(f.error_unscaled)},
          {"chi2_dof", number_or_null(f.chi2_dof)},
          {"bins", f.bins},
          {"lever_min", number_or_null(f.lever_min)},
          {"lever_max", number_or_null(f.lever_max)}};
}

// d𝓛/dγ ∼ −𝓛³ between collisions (lever_rate.tsv): the engine's lever trace, binned; the exponent
// over the bins above the lower cut of sim::LeverRateHistogram::fit_above_cut.
template <int D>
class LeverRate final : public RunAccumulator<D> {
 public:
  LeverRate(const sim::Scene& scene, std::size_t averaged, sim::Engine<D>& engine)
      : h_(8, 20, scene.error_blocks, averaged) {
    engine.enable_lever_trace();
  }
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
    const auto fit = h_.exponent();
    std::set<int> fitted;
    for (const auto& b : h_.robust_bins()) {
      if (b.index >= fit.window.first_index && b.index <= fit.window.last_index)
        fitted.insert(b.index);
    }
    std::ostringstream t;
    t << "# -dL/dgamma between collisions against L (rms non-affine velocity / (rate <d>)), "
         "binned in log L; a bin is usable with count >= "
      << h_.min_count() << " and a positive mean, in every leave-one-block-out sample\n"
      << "# fitted: the usable bins with L in [" << exact_decimal(fit.window.lever_min) << ", "
      << exact_decimal(fit.window.lever_max)
      << "] (lower cut by the rule in summary.json), column fitted\n"
      << "lever\tminus_dlever_dstrain\terror\tcount\tfitted\n";
    for (const auto& b : h_.bins()) {
      t << exact_decimal(b.lever) << '\t' << exact_decimal(b.rate) << '\t' << exact_decimal(b.rate_error)
        << '\t' << b.count << '\t' << (fitted.count(b.index) ? 1 : 0) << '\n';
    }
    write_atomic(dir / "lever_rate.tsv", t.str());
  }
  json summary() const override {
    const sim::LeverRateHistogram::WindowRule rule;
    const auto fit = h_.exponent(rule);
    std::ostringstream r;
    r << "bins: usable (count >= " << h_.min_count()
      << ", positive mean) in every leave-one-block-out sample; "
         "lower cut: the smallest j such that the fit over those bins j..last agrees with the fit "
         "from every higher cut q within "
      << rule.z << " sigma of their difference, |n_q - n_j| <= " << rule.z
      << " max(1, sqrt(chi2_q/dof)) sqrt(s_q^2 - s_j^2) (s the unscaled errors), each fit keeping "
         ">= "
      << rule.min_bins
      << " bins; upper end: the last such bin; fit errors scaled by sqrt(chi2/dof) when "
         "chi2/dof > 1";
    // The error: the larger of the χ²-scaled fit error and a jackknife over the time blocks
    // (the window held fixed), which sees the correlation of the rates of one segment that the
    // bins' errors ignore; converged when every leave-one-block-out sample gave an exponent.
    const auto jk = h_.jackknife(fit.window.first_index, fit.window.last_index);
    const bool jk_complete = std::isfinite(jk.error) && jk.used == h_.blocks();
    const double error = std::isfinite(fit.window.error) && jk_complete
                             ? std::max(fit.window.error, jk.error)
                             : fit.window.error;
    json j = {{"mean", number_or_null(fit.window.exponent)},
              {"error", number_or_null(error)},
              {"samples", fit.window.bins},
              {"rates", h_.segments_rates()},
              {"error_converged", std::isfinite(fit.window.exponent) && jk_complete},
              {"error_method", "max(chi2-scaled fit error, jackknife over the error blocks)"},
              {"error_chi2_scaled", number_or_null(fit.window.error)},
              {"error_jackknife", number_or_null(jk.error)},
              {"jackknife_blocks", jk.used},
              {"definition",
               "slope of log<-dL/dgamma> against log L over the usable bins above a lower cut "
               "chosen by a rule (window_rule)"},
              {"window_rule", r.str()},
              {"lever_min", number_or_null(fit.window.lever_min)},
              {"lever_max", number_or_null(fit.window.lever_max)},
              {"bins", fit.window.bins},
              {"candidate_cuts", fit.candidates},
              // False when the window is the last candidate (min_bins bins at the top): no higher
              // cut was compared with it.
              {"drift_tested", std::isfinite(fit.window.exponent) && fit.cut + 1 < fit.candidates},
              {"chi2_dof", number_or_null(fit.window.chi2_dof)},
              {"error_unscaled", number_or_null(fit.window.error_unscaled)},
              {"usable_bins", h_.usable_bins().size()},
              {"robust_bins", h_.robust_bins().size()},
              {"all_bins", fit_json(fit.all_bins)},
              {"cuts", cuts(fit.window.last_index)}};
    if (!fit.reason.empty()) j["reason"] = fit.reason;
    return j;
  }

 private:
  // Every candidate lower cut (the fit from it to the last usable bin, with its jackknife): how
  // much the exponent and its errors move with the cut, for the reader of summary.json.
  json cuts(int last_index) const {
    json out = json::array();
    const auto usable = h_.robust_bins();
    for (std::size_t j = 0; j + 3 <= usable.size(); ++j) {
      const auto f = sim::LeverRateHistogram::fit(usable, j, usable.size() - 1);
      const auto jk = h_.jackknife(usable[j].index, last_index);
      auto row = fit_json(f);
      row["error_jackknife"] = number_or_null(jk.error);
      row["jackknife_blocks"] = jk.used;
      out.push_back(row);
    }
    return out;
  }
  sim::LeverRateHistogram h_;
};

}  // namespace

template <int D>
std::unique_ptr<RunAccumulator<D>> make_accumulator(const std::string& observable, const sim::Scene& scene,
                                                    std::size_t averaged, sim::Engine<D>& engine) {
  if (observable == "velocity_decorrelation_strain") return std::make_unique<DecorrelationStrain<D>>(scene, averaged);
  if (observable == "correlation_length") return std::make_unique<CorrelationLength<D>>(scene, averaged);
  if (observable == "lever_rate_exponent")
    return std::make_unique<LeverRate<D>>(scene, averaged, engine);
  throw std::logic_error("no accumulator for the run-level observable '" + observable + "'");
}

template std::unique_ptr<RunAccumulator<2>> make_accumulator<2>(const std::string&, const sim::Scene&,
                                                                std::size_t, sim::Engine<2>&);
template std::unique_ptr<RunAccumulator<3>> make_accumulator<3>(const std::string&, const sim::Scene&,
                                                                std::size_t, sim::Engine<3>&);

}  // namespace jamscale::simapp
