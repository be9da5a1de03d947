// jamscale-analyze fit: power laws with optional critical point, window scan and bootstrap.

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "column_set.hpp"
#include "commands.hpp"
#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/fit_uncertainty.hpp"
#include "output.hpp"

namespace jamscale::analyze {
namespace {

namespace an = analysis;
using nlohmann::json;

constexpr std::size_t kMinResamples = 10, kMaxResamples = 1000000;

an::PowerLawModel model_from(const FitOptions& o) {
  if (o.critical.empty()) {
    if (o.critical_guess) throw UsageError("--critical-guess: needs --critical free");
    return {};
  }
  if (o.critical == "free") return {an::CriticalPoint::kFree, o.critical_guess};
  if (o.critical_guess) throw UsageError("--critical-guess: needs --critical free");
  double v = 0;
  const char* end = o.critical.data() + o.critical.size();
  const auto [ptr, ec] = std::from_chars(o.critical.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
    throw UsageError("--critical: '" + o.critical + "' must be 'free' or a finite number");
  }
  return {an::CriticalPoint::kFixed, v};
}

an::FitWindow window_from(const FitOptions& o) {
  an::FitWindow w;
  if (o.xmin) w.xmin = *o.xmin;
  if (o.xmax) w.xmax = *o.xmax;
  if (std::isnan(w.xmin) || std::isnan(w.xmax) || !(w.xmin < w.xmax)) {
    throw UsageError("--xmin/--xmax: [" + cli::format_g(w.xmin) + ", " + cli::format_g(w.xmax) +
                     "] must satisfy xmin < xmax");
  }
  return w;
}

void validate(const FitOptions& o) {
  if (o.bootstrap && (*o.bootstrap < kMinResamples || *o.bootstrap > kMaxResamples)) {
    throw UsageError("--bootstrap: " + std::to_string(*o.bootstrap) + " resamples, accepted [" +
                     std::to_string(kMinResamples) + ", " + std::to_string(kMaxResamples) + "]");
  }
  if (o.scan_min_points && !o.scan) throw UsageError("--scan-min-points: needs --scan");
}

std::string form_of(an::CriticalPoint c) {
  return c == an::CriticalPoint::kNone ? "y = A x^b" : "y = A |x - x_c|^b";
}

std::string model_key(an::CriticalPoint c) {
  switch (c) {
    case an::CriticalPoint::kNone:
      return "power_law";
    case an::CriticalPoint::kFixed:
      return "critical_fixed";
    case an::CriticalPoint::kFree:
      return "critical_free";
  }
  return "";
}

// The fit's own numbers, as JSON (flat; the top level of the output repeats them).
json fit_json(const an::PowerLawFit& f) {
  return {{"amplitude", number(f.amplitude)},
          {"amplitude_error", number(f.amplitude_error)},
          {"log_amplitude", number(f.log_amplitude)},
          {"log_amplitude_error", number(f.log_amplitude_error)},
          {"exponent", number(f.exponent)},
          {"exponent_error", number(f.exponent_error)},
          {"x_c", number(f.x_c)},
          {"x_c_error", number(f.x_c_error)},
          {"exponent_x_c_correlation", number(f.exponent_x_c_correlation)},
          {"chi2", number(f.chi2)},
          {"dof", f.dof},
          {"chi2_per_dof", number(f.chi2_per_dof())},
          {"error_scale", number(f.error_scale)},
          {"error_model", f.error_model == an::ErrorModel::kScatter ? "scatter" : "given_sigma"},
          {"window", {{"xmin", number(f.window.xmin)}, {"xmax", number(f.window.xmax)}}},
          {"x_first", f.x_first},
          {"x_last", f.x_last},
          {"points", f.points},
          {"status", std::string(an::to_string(f.status))},
          {"iterations", f.iterations}};
}

std::vector<std::string> fit_row(const char* kind, const an::PowerLawFit& f) {
  using cli::format_g;
  return {kind,
          format_g(f.x_first, 10),
          format_g(f.x_last, 10),
          std::to_string(f.points),
          format_g(f.amplitude, 10),
          format_g(f.amplitude_error, 4),
          format_g(f.exponent, 10),
          format_g(f.exponent_error, 4),
          format_g(f.x_c, 10),
          format_g(f.x_c_error, 4),
          format_g(f.chi2, 6),
          std::to_string(f.dof),
          std::string(an::to_string(f.status))};
}

cli::TextTable fit_table(const an::PowerLawFit& main, const std::optional<an::WindowScan>& scan) {
  cli::TextTable t{{"kind", "x_first", "x_last", "points", "amplitude", "amplitude_error",
                    "exponent", "exponent_error", "x_c", "x_c_error", "chi2", "dof", "status"},
                   {fit_row("main", main)}};
  if (scan) {
    for (const auto& f : scan->fits) t.rows.push_back(fit_row("scan", f));
  }
  return t;
}

struct FitReport {
  const FitOptions& o;
  an::PowerLawFit main;
  std::optional<an::WindowScan> scan;
  std::optional<an::FitBootstrap> boot;
};

json report_json(const FitReport& r) {
  json j{{"command", "fit"},
         {"files", r.o.files},
         {"x", r.o.x},
         {"y", r.o.y},
         {"yerr", r.o.yerr.empty() ? json(nullptr) : json(r.o.yerr)},
         {"model", model_key(r.main.critical)},
         {"form", form_of(r.main.critical)}};
  j.update(fit_json(r.main));
  if (r.scan) {
    json fits = json::array();
    for (const auto& f : r.scan->fits) fits.push_back(fit_json(f));
    j["scan"] = {{"min_points", r.scan->min_points},
                 {"windows", r.scan->fits.size()},
                 {"failed", r.scan->failed},
                 {"exponent_min", r.scan->exponent_min},
                 {"exponent_max", r.scan->exponent_max},
                 {"spread", r.scan->spread},
                 {"exponent_std", r.scan->exponent_std},
                 {"systematic_error", r.scan->systematic_error},
                 {"median_window_error", r.scan->median_window_error},
                 {"fits", fits}};
  }
  if (r.boot) {
    j["bootstrap"] = {{"resamples", r.boot->resamples},
                      {"seed", r.boot->seed},
                      {"failed", r.boot->failed},
                      {"exponent_mean", r.boot->exponent_mean},
                      {"exponent_std", r.boot->exponent_std},
                      {"amplitude_mean", r.boot->amplitude_mean},
                      {"amplitude_std", r.boot->amplitude_std},
                      {"x_c_mean", number(r.boot->x_c_mean)},
                      {"x_c_std", number(r.boot->x_c_std)}};
  }
  return j;
}

std::string window_text(const an::FitWindow& w) {
  if (std::isinf(w.xmin) && std::isinf(w.xmax)) return "all";
  return "[" + cli::format_g(w.xmin) + ", " + cli::format_g(w.xmax) + "]";
}

// The header and the main fit's parameters, χ² and status.
void text_main_fit(std::ostream& out, const FitReport& r) {
  using cli::format_g;
  const auto& f = r.main;
  out << form_of(f.critical) << " fitted to " << r.o.y
      << (r.o.yerr.empty() ? " (no errors given: from the scatter)" : " ± " + r.o.yerr)
      << " against " << r.o.x << "; " << f.points << " points of";
  for (const auto& file : r.o.files) out << ' ' << file;
  out << "\n  window     " << r.o.x << " ∈ [" << format_g(f.x_first) << ", " << format_g(f.x_last)
      << "]  (requested: " << window_text(f.window) << ")\n"
      << "  exponent   b   = " << format_g(f.exponent) << " ± " << format_g(f.exponent_error, 3)
      << "  (1σ)\n"
      << "  amplitude  A   = " << format_g(f.amplitude) << " ± " << format_g(f.amplitude_error, 3)
      << '\n';
  if (f.critical == an::CriticalPoint::kFixed) {
    out << "  critical   x_c = " << format_g(f.x_c, 10) << "  (fixed)\n";
  } else if (f.critical == an::CriticalPoint::kFree) {
    out << "  critical   x_c = " << format_g(f.x_c, 8) << " ± " << format_g(f.x_c_error, 3)
        << "  (free; correlation(b, x_c) = " << format_g(f.exponent_x_c_correlation, 3) << ")\n";
  }
  out << "  χ²/dof     " << format_g(f.chi2, 4) << "/" << f.dof << " = "
      << format_g(f.chi2_per_dof(), 3) << "  (errors scaled by "
      << (f.error_model == an::ErrorModel::kScatter ? "√(χ²/dof), from the scatter"
                                                    : "max(1, √(χ²/dof))")
      << " = " << format_g(f.error_scale, 3) << ")\n";
  if (f.critical == an::CriticalPoint::kFree) {
    out << "  status     " << an::to_string(f.status) << " after " << f.iterations
        << " iterations\n";
  }
}

// The bootstrap and window-scan lines.
void text_uncertainties(std::ostream& out, const FitReport& r) {
  using cli::format_g;
  if (r.boot) {
    out << "  bootstrap  σ(b) = " << format_g(r.boot->exponent_std, 3)
        << ", σ(A) = " << format_g(r.boot->amplitude_std, 3);
    if (r.main.critical == an::CriticalPoint::kFree) {
      out << ", σ(x_c) = " << format_g(r.boot->x_c_std, 3);
    }
    out << "  (" << r.boot->resamples << " resamples of the " << r.main.points << " points, seed "
        << r.boot->seed << ", " << r.boot->failed << " failed)\n";
  }
  if (r.scan) {
    out << "  windows    b ∈ [" << format_g(r.scan->exponent_min) << ", "
        << format_g(r.scan->exponent_max) << "] over " << r.scan->fits.size() - r.scan->failed
        << " windows of ≥ " << r.scan->min_points << " points (" << r.scan->failed
        << " failed): systematic ± " << format_g(r.scan->systematic_error, 3)
        << " (half the spread; median error of a window "
        << format_g(r.scan->median_window_error, 3) << ")\n";
  }
}

// "b = … ± … (stat) ± … (sys)", the line to quote.
void text_summary(std::ostream& out, const FitReport& r) {
  using cli::format_g;
  out << "\n  b = " << format_g(r.main.exponent) << " ± " << format_g(r.main.exponent_error, 2)
      << " (stat";
  if (r.boot) out << "; bootstrap " << format_g(r.boot->exponent_std, 2);
  out << ")";
  if (r.scan) out << " ± " << format_g(r.scan->systematic_error, 2) << " (sys, window)";
  out << '\n';
}

std::string report_text(const FitReport& r) {
  std::ostringstream out;
  text_main_fit(out, r);
  text_uncertainties(out, r);
  text_summary(out, r);
  if (r.scan) {
    out << '\n';
    fit_table(r.main, r.scan).print_text(out);
  }
  return out.str();
}

std::string report_tsv(const FitReport& r) {
  std::ostringstream out;
  const json j = report_json(r);
  out << "# jamscale-analyze fit: " << form_of(r.main.critical) << "; x = " << r.o.x
      << ", y = " << r.o.y << ", yerr = " << (r.o.yerr.empty() ? "none" : r.o.yerr) << '\n';
  for (const char* key : {"exponent", "exponent_error", "amplitude", "amplitude_error", "x_c",
                          "x_c_error", "chi2", "dof", "error_scale", "status"}) {
    out << "# " << key << " = " << j[key].dump() << '\n';
  }
  if (r.boot) out << "# bootstrap_exponent_std = " << j["bootstrap"]["exponent_std"].dump() << '\n';
  if (r.scan) {
    out << "# scan_systematic_error = " << j["scan"]["systematic_error"].dump()
        << "\n# scan_spread = " << j["scan"]["spread"].dump() << '\n';
  }
  fit_table(r.main, r.scan).print_tsv(out);
  return out.str();
}

[[noreturn]] void fail_unconverged(const FitOptions& o, const an::PowerLawFit& f) {
  throw UsageError("fit of " + o.y + " against " + o.x +
                   " with x_c free: " + std::string(an::to_string(f.status)) + " after " +
                   std::to_string(f.iterations) + " iterations (x_c = " + cli::format_g(f.x_c) +
                   " ± " + cli::format_g(f.x_c_error, 3) + ", b = " + cli::format_g(f.exponent) +
                   "); try --critical-guess, a narrower --xmin/--xmax, or a fixed --critical");
}

}  // namespace

std::string run_fit(const FitOptions& o) {
  validate(o);
  const an::PowerLawModel model = model_from(o);
  const an::FitWindow window = window_from(o);
  const ColumnSet data(o.files, {o.x, o.y, o.yerr});
  const an::FitData d{data.column(o.x), data.column(o.y), data.column(o.yerr), o.x, o.y, o.yerr};
  FitReport r{o, {}, {}, {}};
  try {
    r.main = an::fit_power_law_model(d, model, window);
    if (!r.main.converged()) fail_unconverged(o, r.main);
    if (o.scan) {
      an::PowerLawModel start = model;
      if (model.critical == an::CriticalPoint::kFree) start.x_c = r.main.x_c;
      an::ScanOptions so;
      so.min_points = o.scan_min_points.value_or(0);
      r.scan = an::scan_fit_windows(d, start, window, so);
    }
    if (o.bootstrap) r.boot = an::bootstrap_power_law(d, model, window, {*o.bootstrap, o.seed});
  } catch (const an::AnalysisError& e) {
    data.rethrow(e, "fit");
  }
  switch (o.format) {
    case cli::Format::kJson:
      return report_json(r).dump(2) + "\n";
    case cli::Format::kTsv:
      return report_tsv(r);
    case cli::Format::kText:
      break;
  }
  return report_text(r);
}

}  // namespace jamscale::analyze
