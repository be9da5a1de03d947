#include "jamscale/verification/paper_figures.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "cli_support.hpp"
#include "jamscale/theory/exponents.hpp"

namespace jamscale::verification {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// One data block of a figure: the report row (and point) it comes from, and its numbers.
struct Block {
  std::string title;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> labels;  // a string column after the numbers (table charts), or empty
};

// A figure as data, axes and gnuplot plot clauses; `plots` name blocks by index ("{data}" is
// replaced by the data file's name).
struct Plot {
  Plot(std::string n, std::string t, std::string xl, std::string yl)
      : name(std::move(n)), title(std::move(t)), xlabel(std::move(xl)), ylabel(std::move(yl)) {}
  std::string name;
  std::string title;
  std::string xlabel, ylabel;
  bool logx = true, logy = true;
  std::string columns;  // the data columns, for the TSV header
  std::vector<Block> blocks;
  std::vector<std::string> plots;
  std::string settings;              // extra gnuplot commands before `plot`
  std::vector<std::string> sources;  // the report rows drawn from
  std::string caption;
  std::string key = "inside top left box opaque";
  int width = 1000, height = 700;
};

// A gnuplot single-quoted string ('' stands for ').
std::string q(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string num(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}

std::string fmt(double x, int digits) {
  return cli::format_g(x, digits);
}

bool is_number(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number();
}

// The report's rows (a reference into it: the pointers below stay valid).
const json& claims_of(const json& report) {
  static const json empty = json::array();
  return report.contains("claims") && report["claims"].is_array() ? report["claims"] : empty;
}

// The rows of claim `id` and of its labelled variants (id@label) whose x and y are the given ones.
std::vector<const json*> rows_of(const json& report, const std::string& id,
                                 const std::string& x = "", const std::string& y = "") {
  std::vector<const json*> out;
  for (const auto& r : claims_of(report)) {
    const std::string rid = r.value("id", std::string());
    if (rid != id && !rid.starts_with(id + "@")) continue;
    if (!x.empty() && r.value("x", std::string()) != x) continue;
    if (!y.empty() && r.value("y", std::string()) != y) continue;
    out.push_back(&r);
  }
  return out;
}

std::string label_of(const std::string& id) {
  const auto at = id.find('@');
  return at == std::string::npos ? std::string() : id.substr(at + 1);
}

std::string row_title(const json& r) {
  std::string t = r.value("id", std::string()) + " (" + r.value("verdict", std::string());
  if (is_number(r, "measured")) {
    t += ": " + fmt(r["measured"].get<double>(), 3);
    if (is_number(r, "error")) t += " ± " + fmt(r["error"].get<double>(), 2);
  }
  return t + ")";
}

// Writes <name>.tsv and <name>.gp into dir and runs gnuplot there; PNG and SVG are drawn under
// temporary names and renamed when both are complete.
Figure draw(const Plot& p, const fs::path& report_dir) {
  const fs::path dir = report_dir / "figures" / "paper";
  fs::create_directories(dir);
  Figure f{p.name, fs::path("figures") / "paper" / (p.name + ".png"), false, p.caption};
  std::ostringstream t;
  t.precision(12);
  t << "# " << p.name << ": " << p.title << "\n# drawn from the report rows:";
  for (const auto& s : p.sources) t << ' ' << s;
  t << "\n# columns: " << p.columns
    << "\n# blocks (gnuplot index 0, 1, ...), each headed by its source\n";
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    t << "# block " << k << ": " << p.blocks[k].title << "\n";
    for (std::size_t i = 0; i < p.blocks[k].rows.size(); ++i) {
      const auto& row = p.blocks[k].rows[i];
      for (std::size_t c = 0; c < row.size(); ++c) t << (c ? "\t" : "") << row[c];
      if (!p.blocks[k].labels.empty()) t << '\t' << p.blocks[k].labels[i];
      t << '\n';
    }
    t << "\n\n";
  }
  const std::string data = p.name + ".tsv";
  std::ostringstream g;
  g << "# " << p.name << ": " << p.title << "\n# Drawn by jamscale-verify from " << data
    << " (beside this script); redraw with: gnuplot " << p.name << ".gp\n"
    << "if (!exists('pngout')) pngout = '" << p.name << ".png'\n"
    << "if (!exists('svgout')) svgout = '" << p.name << ".svg'\n"
    << "set encoding utf8\nset termoption noenhanced\n"
    << "set terminal pngcairo size " << p.width << "," << p.height
    << " noenhanced font 'DejaVu Sans,11'\n"
    << "set output pngout\n"
    << "set title " << q(p.title) << "\nset xlabel " << q(p.xlabel) << "\nset ylabel "
    << q(p.ylabel) << "\n"
    << (p.logx ? "set logscale x\n" : "") << (p.logy ? "set logscale y\n" : "")
    << "set grid\nset key " << p.key << " font ',9'\nset bars small\nset datafile separator tab\n"
    << p.settings << "plot \\\n";
  for (std::size_t k = 0; k < p.plots.size(); ++k) {
    std::string clause = p.plots[k];
    for (std::size_t at; (at = clause.find("{data}")) != std::string::npos;)
      clause.replace(at, 6, q(data));
    g << "  " << clause << (k + 1 < p.plots.size() ? ", \\\n" : "\n");
  }
  g << "set terminal svg size " << p.width << "," << p.height
    << " dynamic noenhanced font 'DejaVu Sans,11'\n"
    << "set output svgout\nreplot\nset output\n";
  write_atomic(dir / data, t.str());
  write_atomic(dir / (p.name + ".gp"), g.str());
  const std::string png_tmp = "." + p.name + ".tmp.png", svg_tmp = "." + p.name + ".tmp.svg";
  const std::string cmd = "cd '" + dir.string() + "' && '" + JAMSCALE_GNUPLOT + "' -e \"pngout='" +
                          png_tmp + "'; svgout='" + svg_tmp + "'\" '" + p.name + ".gp' 2> '" +
                          p.name + ".log'";
  const int status = std::system(cmd.c_str());
  std::error_code ec;
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(dir / png_tmp) &&
                  fs::file_size(dir / png_tmp, ec) > 0 && fs::exists(dir / svg_tmp) &&
                  fs::file_size(dir / svg_tmp, ec) > 0;
  if (!ok) {
    fs::remove(dir / png_tmp, ec);
    fs::remove(dir / svg_tmp, ec);
    f.message = "gnuplot failed on " + (dir / (p.name + ".gp")).string() + " (see " +
                (dir / (p.name + ".log")).string() + ")";
    return f;
  }
  fs::rename(dir / png_tmp, dir / (p.name + ".png"));
  fs::rename(dir / svg_tmp, dir / (p.name + ".svg"));
  fs::remove(dir / (p.name + ".log"), ec);
  f.drawn = true;
  return f;
}

Figure not_drawn(const std::string& name, const std::string& why) {
  return {name, fs::path("figures") / "paper" / (name + ".png"), false, why};
}

// A theory line of slope s through (xm, ym), drawn over [x1, x2].
std::string slope_line(double s, double xm, double ym, double x1, double x2,
                       const std::string& title, const std::string& style) {
  return "(x >= " + num(x1) + " && x <= " + num(x2) + ") ? " + num(ym) + " * (x / " + num(xm) +
         ")**(" + num(s) + ") : 1/0 with lines " + style + " title " + q(title);
}

// A scaling figure of Fig. 5/6a/7/Appendix C: each row's points (u, y) with u = |x − x_c| for a
// critical fit, shown as (u, y) or, with `swap`, as (y, u) (Fig. 5 puts 𝓙 across); the fit over
// its window and the theory exponent through the geometric centre of the row's points.
struct ScalingSpec {
  std::string name, claim, x, y;
  bool swap = false;
  std::string title, hlabel, vlabel, caption;
};

Figure scaling_figure(const json& report, const fs::path& report_dir, const ScalingSpec& s) {
  Plot p{s.name, s.title, s.hlabel, s.vlabel};
  p.columns = "horizontal, vertical, horizontal_error, vertical_error (1 sigma)";
  p.caption = s.caption;
  std::vector<std::string> left_out;
  for (const json* rp : rows_of(report, s.claim, s.x, s.y)) {
    const json& r = *rp;
    const std::string id = r["id"].get<std::string>();
    const json& points = r.value("points", json::array());
    if (points.empty()) {
      left_out.push_back(id + " (no points: " + r.value("verdict", std::string()) + ")");
      continue;
    }
    const bool critical = r.value("model", std::string()) == "critical-free";
    const json& fit = r.value("fit", json::object());
    if (critical && !is_number(fit, "x_c")) {
      left_out.push_back(id + " (no critical value " + s.x +
                         "_c: " + r.value("verdict", std::string()) + ")");
      continue;
    }
    const double xc = critical ? fit["x_c"].get<double>() : 0.0;
    Block b{row_title(r) + (critical ? ", " + s.x + "_c = " + fmt(xc, 6) : std::string()), {}, {}};
    double lh = 0, lv = 0, hmin = INFINITY, hmax = 0;
    int positive = 0, non_positive = 0;
    for (const auto& pt : points) {
      const double u = critical ? std::abs(pt[s.x].get<double>() - xc) : pt[s.x].get<double>();
      const double y = pt[s.y].get<double>();
      const double eu = pt.value(s.x + "_error", 0.0), ey = pt.value(s.y + "_error", 0.0);
      const double h = s.swap ? y : u, v = s.swap ? u : y, eh = s.swap ? ey : eu,
                   ev = s.swap ? eu : ey;
      b.rows.push_back({h, v, eh, ev});
      if (!(h > 0 && v > 0)) {
        ++non_positive;  // in the data file, but not on log axes
        continue;
      }
      lh += std::log(h);
      lv += std::log(v);
      hmin = std::min(hmin, h);
      hmax = std::max(hmax, h);
      ++positive;
    }
    if (non_positive > 0) {
      left_out.push_back(std::to_string(non_positive) + " point(s) of " + id +
                         " with a non-positive value (not on log axes)");
    }
    const std::size_t k = p.blocks.size();
    p.plots.push_back("{data} index " + std::to_string(k) +
                      " using 1:2:3:4 with xyerrorbars pt 7 ps 1.2 lc " + std::to_string(k + 1) +
                      " title " + q(b.title));
    p.sources.push_back(id);
    // The fit over its window (converged fits only).
    if (is_number(r, "measured") && fit.value("status", std::string()) == "converged" &&
        is_number(fit, "amplitude") && r.contains("fit_window") &&
        is_number(r["fit_window"], "x_first")) {
      const double a = fit["amplitude"].get<double>(), e = fit["exponent"].get<double>();
      double u1 = std::abs(r["fit_window"]["x_first"].get<double>() - xc);
      double u2 = std::abs(r["fit_window"]["x_last"].get<double>() - xc);
      if (u1 > u2) std::swap(u1, u2);
      std::string expr;
      if (!s.swap) {
        expr = "(x >= " + num(u1) + " && x <= " + num(u2) + ") ? " + num(a) + " * x**(" + num(e) +
               ") : 1/0";
      } else {
        double h1 = a * std::pow(u1, e), h2 = a * std::pow(u2, e);
        if (h1 > h2) std::swap(h1, h2);
        expr = "(x >= " + num(h1) + " && x <= " + num(h2) + ") ? (x / " + num(a) + ")**(" +
               num(1.0 / e) + ") : 1/0";
      }
      p.plots.push_back(expr + " with lines lw 2 lc " + std::to_string(k + 1) +
                        " title 'fit, its window'");
    }
    // The theory exponent, as the row compares it (measure and exponent map undone).
    if (r.contains("compared_with") && is_number(r["compared_with"], "value")) {
      double c = r["compared_with"]["value"].get<double>();
      if (r.contains("exponent_map") && is_number(r["exponent_map"], "scale")) {
        c = (c - r["exponent_map"].value("offset", 0.0)) / r["exponent_map"]["scale"].get<double>();
      }
      const bool inverse = r.value("measure", std::string()) == "inverse-exponent";
      if (!(inverse && c == 0.0) && positive > 0) {
        const double raw = inverse ? 1.0 / c : c;
        const double slope = s.swap ? 1.0 / raw : raw;
        const double n = double(positive);
        p.plots.push_back(slope_line(slope, std::exp(lh / n), std::exp(lv / n), hmin, hmax,
                                     "theory slope " + fmt(slope, 3),
                                     "dt 2 lw 2 lc " + std::to_string(k + 1)));
      }
    }
    p.blocks.push_back(std::move(b));
  }
  if (!left_out.empty()) {
    std::string l;
    for (const auto& s2 : left_out) l += (l.empty() ? "" : "; ") + s2;
    p.caption += " Left out: " + l + ".";
  }
  if (p.blocks.empty()) {
    return not_drawn(s.name,
                     "no row of " + s.claim + " with points" +
                         (left_out.empty() ? std::string(" in the report") : ": " + p.caption));
  }
  return draw(p, report_dir);
}

// Fig. 6b: the binned −d𝓛/dγ of each point (extra.curves of general.dlever_dgamma).
Figure lever_rate_figure(const json& report, const fs::path& report_dir) {
  Plot p{"fig6b_dlever_dgamma_vs_lever", "Fig. 6b: relaxation of the lever between collisions",
         "lever L (dimensionless)", "-dL/dgamma (dimensionless, per unit strain)"};
  p.columns = "lever, rate, rate_error (1 sigma), count";
  p.caption =
      "−d𝓛/dγ of collision-free segments against 𝓛 (the bins each run fitted), per state point; "
      "theory: d𝓛/dγ ∼ −𝓛³ (dashed, through each row's bins).";
  for (const json* rp : rows_of(report, "general.dlever_dgamma")) {
    const json& r = *rp;
    if (!r.contains("curves")) continue;
    double lx = 0, ly = 0, x1 = INFINITY, x2 = 0;
    int n = 0;
    const std::size_t first = p.blocks.size();
    for (const auto& c : r["curves"]) {
      Block b{r["id"].get<std::string>() + " " + c["point"].get<std::string>(), {}, {}};
      for (const auto& row : c["rows"]) {
        std::vector<double> v;
        for (const auto& e : row) v.push_back(e.get<double>());
        lx += std::log(v[0]);
        ly += std::log(v[1]);
        x1 = std::min(x1, v[0]);
        x2 = std::max(x2, v[0]);
        ++n;
        b.rows.push_back(std::move(v));
      }
      p.plots.push_back("{data} index " + std::to_string(p.blocks.size()) +
                        " using 1:2:3 with yerrorbars pt 7 title " + q(b.title));
      p.blocks.push_back(std::move(b));
    }
    if (n == 0) continue;
    p.sources.push_back(r["id"].get<std::string>());
    p.plots.push_back(slope_line(3.0, std::exp(lx / n), std::exp(ly / n), x1, x2,
                                 "theory slope 3 (" + row_title(r) + ")",
                                 "dt 2 lw 2 lc " + std::to_string(first + 1)));
  }
  if (p.blocks.empty())
    return not_drawn(p.name, "no row of general.dlever_dgamma carries its binned rates (curves)");
  return draw(p, report_dir);
}

// Fig. 6c, d for one row of general.eps_v (ε_v against 𝓛): C against Δγ and against Δγ𝓛².
std::vector<Figure> correlation_figures(const json& report, const fs::path& report_dir) {
  std::vector<Figure> out;
  bool any = false;
  for (const json* rp :
       rows_of(report, "general.eps_v", "lever", "velocity_decorrelation_strain")) {
    const json& r = *rp;
    if (!r.contains("curves") || r["curves"].size() < 2) continue;
    any = true;
    const std::string label = label_of(r["id"].get<std::string>());
    const std::string suffix = label.empty() ? "" : "_" + label;
    for (const bool collapse : {false, true}) {
      Plot p{collapse ? "fig6d_velocity_correlation_collapse" + suffix
                      : "fig6c_velocity_correlation" + suffix,
             std::string(collapse ? "Fig. 6d: C against strain lag x L^2, "
                                  : "Fig. 6c: C against strain lag, ") +
                 row_title(r),
             collapse ? "strain lag x L^2 (dimensionless)" : "strain lag (dimensionless)",
             "C = <V_r(0).V_r(lag)>/<V_r^2> (dimensionless)"};
      p.logy = false;
      p.columns = "lag_strain, C, lag_strain * L^2 (L: the point's rms lever)";
      p.caption =
          collapse
              ? "the relative-velocity autocorrelation against Δγ𝓛², per state point: the theory "
                "predicts a collapse (ε_v ∼ 𝓛⁻²)"
              : "the relative-velocity autocorrelation C(Δγ) of contacting pairs, per state point";
      p.sources.push_back(r["id"].get<std::string>());
      double fraction = std::exp(-1.0);
      for (const auto& c : r["curves"]) {
        const double lever = c["lever"].get<double>();
        fraction = c.value("decorrelation_fraction", fraction);
        Block b{c["point"].get<std::string>() + ", L = " + fmt(lever, 4), {}, {}};
        for (const auto& row : c["rows"]) {
          const double lag = row[0].get<double>();
          if (!(lag > 0)) continue;  // the log axis: the lag-0 value is 1 by definition
          b.rows.push_back({lag, row[1].get<double>(), lag * lever * lever});
        }
        p.plots.push_back("{data} index " + std::to_string(p.blocks.size()) + " using " +
                          (collapse ? "3" : "1") + ":2 with linespoints pt 7 ps 0.6 title " +
                          q(b.title));
        p.blocks.push_back(std::move(b));
      }
      p.plots.push_back(num(fraction) + " with lines dt 3 lc 'black' title 'C = " +
                        fmt(fraction, 3) + " (defines eps_v)'");
      out.push_back(draw(p, report_dir));
    }
  }
  if (!any) {
    out.push_back(not_drawn("fig6c_velocity_correlation",
                            "no row of general.eps_v carries two or more C(lag) curves"));
    out.push_back(not_drawn("fig6d_velocity_correlation_collapse",
                            "no row of general.eps_v carries two or more C(lag) curves"));
  }
  return out;
}

// Fig. 7 analog: the crossover collapse (σ/ε̇) δφ^{1/γ_φ} against ε̇/ε̇_{v→i} (Eq. (vis)).
Figure crossover_figure(const json& report, const fs::path& report_dir, double inverse_gamma_phi) {
  Plot p{"fig7_crossover_collapse",
         "Fig. 7 analog: viscous to inertial crossover collapse (Eq. vis)",
         "strain rate / crossover rate (dimensionless)",
         "(sigma / strain rate) x dphi^(1/gamma_phi) (units of eta0)"};
  p.columns = "rate/crossover_rate, (sigma/rate) dphi^(1/gamma_phi), rate, sigma/rate";
  std::vector<double> ratios;
  for (const auto& r : claims_of(report)) {
    if (!r.contains("crossover") || !r.contains("fit") || !is_number(r["fit"], "x_c")) continue;
    const double xc = r["fit"]["x_c"].get<double>();
    const std::string xname = r.value("x", std::string("packing_fraction"));
    bool used = false;
    for (const auto& g : r["crossover"]) {
      if (!g.contains("crossover") || !g["crossover"].is_object() || !is_number(g, xname.c_str()))
        continue;
      const double x = g[xname].get<double>(), c = g["crossover"]["rate"].get<double>(),
                   dphi = xc - x;
      if (!(dphi > 0)) continue;
      Block b{r["id"].get<std::string>() + " " + xname + " = " + fmt(x, 4), {}, {}};
      for (const auto& rung : g["rungs"]) {
        const double rate = rung["rate"].get<double>(), eta = rung["stress"].get<double>() / rate;
        const double h = rate / c, v = eta * std::pow(dphi, inverse_gamma_phi);
        b.rows.push_back({h, v, rate, eta});
        ratios.push_back(v / (1.0 + h));
      }
      p.plots.push_back("{data} index " + std::to_string(p.blocks.size()) +
                        " using 1:2 with linespoints pt 7 title " + q(b.title));
      p.blocks.push_back(std::move(b));
      used = true;
    }
    if (used) p.sources.push_back(r["id"].get<std::string>());
  }
  if (p.blocks.empty()) {
    return not_drawn(p.name,
                     "no crossover row with a fitted critical packing fraction in the report");
  }
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    const double amplitude = ratios[ratios.size() / 2];
    p.plots.push_back(num(amplitude) +
                      " * (1 + x) with lines dt 2 lw 2 lc 'black' title 'power balance: C (1 + x), "
                      "C the median of the data over (1 + x)'");
  }
  p.caption =
      "flow curves collapsed with φ_c from the row's fit and 1/γ_φ = " + fmt(inverse_gamma_phi, 3) +
      " (theory at the report's θe); the power balance's crossover f(x) = 1 + x (dashed).";
  return draw(p, report_dir);
}

// Table 1 as a chart: measured − predicted per claim row, with the literature values.
Figure table_figure(const json& report, const fs::path& report_dir) {
  Plot p{"table1_exponents",
         "Table 1 and Appendix C: measured minus predicted exponent (theta_e = " +
             fmt(report.value("theta_e", 0.0), 4) + ")",
         "claim row of the report", "measured - predicted (exponent units)"};
  p.logx = p.logy = false;
  p.columns = "row index, value - predicted, error (1 sigma; 0 when none), label";
  p.width = 1400;
  p.height = 800;
  p.key = "outside right top box";
  Block ours{"this report: measured ± 1 sigma", {}, {}},
      lit{"literature (Table 1's sources)", {}, {}};
  std::string tics;
  int k = 0;
  for (const auto& r : claims_of(report)) {
    if (r.value("kind", std::string()) != "claim" || !is_number(r, "measured") ||
        !r.contains("compared_with") || !is_number(r["compared_with"], "value")) {
      continue;
    }
    const double pred = r["compared_with"]["value"].get<double>();
    const std::string id = r["id"].get<std::string>();
    ours.rows.push_back({double(k), r["measured"].get<double>() - pred, r.value("error", 0.0)});
    ours.labels.push_back(r.value("verdict", std::string()));
    for (const auto& l : r.value("literature", json::array())) {
      if (!is_number(l, "value") ||
          l.value("key", std::string()) != r["compared_with"].value("key", std::string())) {
        continue;
      }
      lit.rows.push_back({double(k), l["value"].get<double>() - pred,
                          l.value("error", json(0.0)).is_number() ? l.value("error", 0.0) : 0.0});
      lit.labels.push_back(l.value("source", std::string()));
    }
    tics += (tics.empty() ? "" : ", ") + q(id) + " " + std::to_string(k);
    p.sources.push_back(id);
    ++k;
  }
  if (k == 0)
    return not_drawn(p.name, "no measured claim row with a compared prediction in the report");
  p.settings = "set xtics (" + tics +
               ") rotate by 60 right font ',8'\nset xrange [-1:" + std::to_string(k) +
               "]\nset bmargin 14\n";
  p.blocks.push_back(std::move(ours));
  p.blocks.push_back(std::move(lit));
  p.plots = {
      "0 with lines lc 'black' title 'prediction (theory at theta_e)'",
      "{data} index 0 using 1:2:3 with yerrorbars pt 7 ps 1.3 lc 1 title 'this report (1 sigma)'",
      "{data} index 1 using 1:2 with points pt 6 ps 1.3 lc 2 title 'literature'"};
  p.caption =
      "each claim row's measured exponent minus the theory's, with its 1σ error, and the "
      "literature values of Table 1 for the same exponent (minus the same prediction).";
  return draw(p, report_dir);
}

// Error against run time for every claim row: within the tier (the first 25 %, 50 %, 100 % of
// each run) and the other tier's measurement of the same claim.
Figure runtime_figure(const json& report, const fs::path& report_dir) {
  Plot p{"table1_error_vs_runtime",
         "Error against run time, every claim row (" + report.value("tier", std::string("?")) +
             " tier and the other tier)",
         "run time of the row's campaign points (CPU s)", "1 sigma error of the measured exponent"};
  p.columns = "runtime_s, error, fraction of the run (or -1: the other tier's row), label";
  p.width = 1300;
  p.height = 800;
  // One block per row (its 25 %, 50 %, 100 % points, joined), then one block of the other tier's
  // rows.
  Block other{"the other tier's row of the same claim", {}, {}};
  for (const auto& r : claims_of(report)) {
    const json& ev = r.value("error_vs_runtime", json(nullptr));
    if (!ev.is_array()) continue;
    Block b{r["id"].get<std::string>() + ": the first 25 %, 50 %, 100 % of each run", {}, {}};
    for (const auto& e : ev) {
      if (!is_number(e, "error_fit") || !is_number(e, "runtime_s") ||
          !(e["error_fit"].get<double>() > 0))
        continue;
      b.rows.push_back(
          {e["runtime_s"].get<double>(), e["error_fit"].get<double>(), e.value("fraction", 1.0)});
      b.labels.push_back(e.value("fraction", 1.0) == 1.0 ? r["id"].get<std::string>()
                                                         : std::string(""));
    }
    if (b.rows.empty()) continue;
    p.sources.push_back(r["id"].get<std::string>());
    p.blocks.push_back(std::move(b));
  }
  for (const auto& o : report.value("other_tier", json::array())) {
    if (!is_number(o, "error") || !is_number(o, "runtime_s") || !(o["error"].get<double>() > 0))
      continue;
    other.rows.push_back({o["runtime_s"].get<double>(), o["error"].get<double>(), -1.0});
    other.labels.push_back(o.value("id", std::string()));
    p.sources.push_back(o.value("id", std::string()) + "(other tier)");
  }
  if (p.blocks.empty() && other.rows.empty()) {
    return not_drawn(p.name, "no claim row of the report carries its error against run time");
  }
  const std::string rows = std::to_string(p.blocks.size());
  if (!p.blocks.empty()) {
    const std::string range = "index 0:" + std::to_string(p.blocks.size() - 1);
    p.plots = {"{data} " + range +
                   " using 1:2 with linespoints pt 7 lc 1 title 'this tier: each row at 25, 50, "
                   "100 % of its runs'",
               "{data} " + range + " using 1:2:4 with labels left offset 0.5,0 font ',7' notitle"};
  }
  if (!other.rows.empty()) {
    p.plots.push_back("{data} index " + rows +
                      " using 1:2 with points pt 5 lc 2 title 'the other tier'");
    p.plots.push_back("{data} index " + rows +
                      " using 1:2:4 with labels left offset 0.5,0 font ',7' tc lt 2 notitle");
  }
  p.blocks.push_back(std::move(other));
  p.caption =
      "the 1σ error of every claim row against the CPU time its points took, for the first "
      "quarter, half and the whole of each run, and the other tier's row of the same claim "
      "(full reports).";
  return draw(p, report_dir);
}

// P(f) of the packings as its cumulative (a packings.theta_e row's extra.force_cumulative).
Figure force_figure(const json& report, const fs::path& report_dir) {
  const json* pick = nullptr;
  for (const json* rp : rows_of(report, "packings.theta_e")) {
    if (!rp->contains("force_cumulative")) continue;
    if (!pick || label_of((*rp)["id"].get<std::string>()) == "buckler") pick = rp;
  }
  if (!pick)
    return not_drawn("appC_force_distribution",
                     "no packings.theta_e row carries its force cumulative");
  const json& r = *pick;
  const json& c = r["force_cumulative"];
  Plot p{"appC_force_distribution",
         "P(f) as its cumulative, " + row_title(r) + ", point " + c.value("point", std::string()),
         "f / <f> (dimensionless)", "cumulative C(f/<f>) (dimensionless)"};
  p.columns = "f_over_mean, cumulative";
  p.sources.push_back(r["id"].get<std::string>());
  const double te = c["theory"].value("theta_e", 0.44), tl = c["theory"].value("theta_ell", 0.18);
  for (const char* cls : {"extended", "localized"}) {
    Block b{std::string(cls) + " contacts (" + c.value("rule", std::string()) + " rule)", {}, {}};
    for (const auto& pt : c["curves"][cls])
      b.rows.push_back({pt[0].get<double>(), pt[1].get<double>()});
    const std::size_t k = p.blocks.size();
    p.plots.push_back("{data} index " + std::to_string(k) +
                      " using 1:2 with points pt 7 ps 0.5 lc " + std::to_string(k + 1) + " title " +
                      q(b.title));
    const json& fit = c["fits"][cls];
    if (is_number(fit, "theta") && fit["window"].is_array() && !b.rows.empty()) {
      const double th = fit["theta"].get<double>(), x2 = fit["window"][1].get<double>();
      double cx = 0;
      for (const auto& row : b.rows) {
        if (row[0] <= x2) cx = row[1];
      }
      if (cx > 0) {
        const double x1 = fit["window"][0].get<double>();
        p.plots.push_back(slope_line(1.0 + th, x2, cx, x1, x2, "fit: theta = " + fmt(th, 3),
                                     "lw 2 lc " + std::to_string(k + 1)));
        const double theory = std::string(cls) == "extended" ? te : tl;
        p.plots.push_back(slope_line(1.0 + theory, x2, cx, x1 / 10, x2,
                                     "theory: theta = " + fmt(theory, 3), "dt 3 lw 2 lc 'black'"));
      }
    }
    p.blocks.push_back(std::move(b));
  }
  p.caption =
      "the cumulative distribution of contact forces of the extended and the localized contacts, "
      "with their fitted power laws C ∝ (f/<f>)^{1+θ} and the theory's θe, θ_ℓ (dotted).";
  return draw(p, report_dir);
}

}  // namespace

const std::vector<std::string>& paper_figure_names() {
  static const std::vector<std::string> names{"fig5a_mu_vs_J",
                                              "fig5b_phi_vs_J",
                                              "fig5c_dz_vs_J",
                                              "fig6a_lever_vs_J",
                                              "fig6b_dlever_dgamma_vs_lever",
                                              "fig6c_velocity_correlation",
                                              "fig6d_velocity_correlation_collapse",
                                              "fig7_crossover_collapse",
                                              "fig7_viscosity_vs_dphi",
                                              "table1_exponents",
                                              "table1_error_vs_runtime",
                                              "appC_force_distribution",
                                              "appC_delta_mu_N"};
  return names;
}

std::vector<Figure> draw_paper_figures(const json& report, const fs::path& report_dir) {
  const double theta_e = report.value("theta_e", 0.44);
  const double inverse_gamma_phi = 1.0 / theory::find_exponent("gamma_phi")->value(theta_e);
  const std::string jl = "viscous number J (dimensionless)";
  std::vector<Figure> out;
  const auto add = [&](Figure f) { out.push_back(std::move(f)); };
  // A figure whose rows cannot be read (a report of another version) is listed, not drawn.
  const auto guarded = [&](const std::string& name, const auto& draw) {
    try {
      add(draw());
    } catch (const json::exception& e) {
      add(not_drawn(name, std::string("the report's rows could not be read: ") + e.what()));
    }
  };
  const std::vector<ScalingSpec> scaling{
      {"fig5a_mu_vs_J", "viscous.gamma_mu", "mu", "viscous_number", true,
       "Fig. 5a: stress anisotropy against viscous number", jl, "mu - mu_c (dimensionless)",
       "δμ = μ − μ_c (μ_c from each row's critical fit) against 𝓙, the fit and the theory "
       "slope γ_μ."},
      {"fig5b_phi_vs_J", "viscous.gamma_phi", "packing_fraction", "viscous_number", true,
       "Fig. 5b: packing fraction against viscous number", jl, "phi_c - phi (dimensionless)",
       "δφ = φ_c − φ (φ_c from each row's critical fit) against 𝓙, the fit and the theory "
       "slope γ_φ."},
      {"fig5c_dz_vs_J", "viscous.gamma_z", "viscous_number", "coordination_deficit", false,
       "Fig. 5c: coordination deficit against viscous number", jl,
       "coordination deficit dz = z_c - z (dimensionless)",
       "δz against 𝓙, the fit and the theory slope (1 + θe)/(4 + 2θe)."},
      {"fig6a_lever_vs_J", "viscous.lever_vs_J", "viscous_number", "lever", false,
       "Fig. 6a: lever amplitude against viscous number", jl, "lever L (rms, dimensionless)",
       "𝓛 = √⟨𝓛²⟩ against 𝓙, the fit and the theory slope −1/2."},
      {"fig7_viscosity_vs_dphi", "viscous.viscosity_vs_dphi", "packing_fraction", "viscosity",
       false, "Fig. 7: viscosity against distance to jamming", "phi_c - phi (dimensionless)",
       "eta / eta0 (dimensionless)",
       "η/η0 against δφ = φ_c − φ (φ_c from each row's fit), the fit and the theory slope "
       "−1/γ_φ (the paper's Fig. 7 compares it with experiments)."},
      {"appC_delta_mu_N", "inertial.alpha_N", "particles", "delta_mu_N", false,
       "Appendix C: stress increment that opens the first contact against N", "particles N",
       "delta mu_N (dimensionless)",
       "δμ_N against N from the shear-jammed packings, the fit and the theory slope −α_N."}};
  const auto scaled = [&](const std::string& name) {
    for (const auto& spec : scaling) {
      if (spec.name == name)
        guarded(name, [&] { return scaling_figure(report, report_dir, spec); });
    }
  };
  for (const char* name : {"fig5a_mu_vs_J", "fig5b_phi_vs_J", "fig5c_dz_vs_J", "fig6a_lever_vs_J"})
    scaled(name);
  guarded("fig6b_dlever_dgamma_vs_lever", [&] { return lever_rate_figure(report, report_dir); });
  try {
    for (auto& f : correlation_figures(report, report_dir)) add(std::move(f));
  } catch (const json::exception& e) {
    add(not_drawn("fig6c_velocity_correlation",
                  std::string("the report's rows could not be read: ") + e.what()));
  }
  guarded("fig7_crossover_collapse",
          [&] { return crossover_figure(report, report_dir, inverse_gamma_phi); });
  scaled("fig7_viscosity_vs_dphi");
  guarded("table1_exponents", [&] { return table_figure(report, report_dir); });
  guarded("table1_error_vs_runtime", [&] { return runtime_figure(report, report_dir); });
  guarded("appC_force_distribution", [&] { return force_figure(report, report_dir); });
  scaled("appC_delta_mu_N");
  // The index: every figure, drawn or not, with its caption or the reason.
  std::ostringstream idx;
  idx << "# the paper's figures of this report "
         "(paper_figures.hpp)\nname\tdrawn\tpng\tcaption_or_reason\n";
  for (const auto& f : out) {
    idx << f.name << '\t' << (f.drawn ? "yes" : "no") << '\t' << f.png.string() << '\t' << f.message
        << '\n';
  }
  fs::create_directories(report_dir / "figures" / "paper");
  write_atomic(report_dir / "figures" / "paper" / "index.tsv", idx.str());
  return out;
}

}  // namespace jamscale::verification
