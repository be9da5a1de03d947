#include "jamscale/verification/results_page.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli_support.hpp"
#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw VerificationError("--from: cannot read " + file.string());
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw VerificationError("--from: " + file.string() + " is not JSON: " + e.what());
  }
}

std::string generator_of(const json& report) {
  const json g = report.value("generated_by", json::object());
  return g.value("version", std::string("?")) + " (" + g.value("git_commit", std::string("?")) + ")";
}

void require_report(const json& report, const fs::path& file) {
  if (!report.is_object() || !report.contains("tier") || !report.contains("claims") ||
      !report["claims"].is_array()) {
    throw VerificationError("--from: " + file.string() +
                            " is not a verification report (needs \"tier\" and a \"claims\" list)");
  }
}

// The claim-<id>.json files directly in `dir` or one level below (the ctest layout
// verification-ctest/<id>/claim-<id>.json), sorted by path so the merge is reproducible.
std::vector<fs::path> claim_files(const fs::path& dir) {
  std::vector<fs::path> files;
  auto take = [&](const fs::path& d) {
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.rfind("claim-", 0) == 0 && e.path().extension() == ".json") {
        files.push_back(e.path());
      }
    }
  };
  take(dir);
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) take(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Each row carries the build that wrote it, so a merged page can say so row by row.
void stamp_rows(json& report) {
  for (auto& row : report["claims"]) row["generated_by"] = report.value("generated_by", json::object());
}

std::string fmt_number(const json& v, int sig) {
  return v.is_number() ? cli::format_g(v.get<double>(), sig) : std::string("—");
}

std::string predicted_cell(const json& predicted) {
  std::string s;
  if (!predicted.is_object()) return s;
  for (const auto& [k, v] : predicted.items()) {
    s += (s.empty() ? "" : ", ") + k + " = " + fmt_number(v, 4);
  }
  return s;
}

std::string measured_cell(const json& row) {
  const json m = row.value("measured", json(nullptr));
  if (!m.is_number()) return "—";
  const json e = row.value("error", json(nullptr));
  return fmt_number(m, 4) + (e.is_number() ? " ± " + fmt_number(e, 2) : "");
}

std::string commit_of(const json& generated_by) {
  return generated_by.value("git_commit", std::string("?"));
}

// The claim a row belongs to: its id up to the "@label" of a measurement.
std::string claim_of(const std::string& row_id) { return row_id.substr(0, row_id.find('@')); }

}  // namespace

ResultsSource read_results_source(const fs::path& from) {
  ResultsSource src;
  if (fs::is_regular_file(from) || fs::is_regular_file(from / "verification.json")) {
    const fs::path file = fs::is_regular_file(from) ? from : from / "verification.json";
    src.report = read_json_file(file);
    require_report(src.report, file);
    stamp_rows(src.report);
    src.generators = {generator_of(src.report)};
    src.description = "the report " + file.string();
    src.files = 1;
    return src;
  }
  if (!fs::is_directory(from)) {
    throw VerificationError("--from: " + from.string() + " does not exist");
  }
  const auto files = claim_files(from);
  if (files.empty()) {
    throw VerificationError("--from: no verification.json and no claim-<id>.json in " +
                            from.string() + " (run `jamscale-verify --tier quick` or the "
                            "verification ctests first)");
  }
  std::set<std::string> generators;
  for (const auto& file : files) {
    json part = read_json_file(file);
    require_report(part, file);
    stamp_rows(part);
    generators.insert(generator_of(part));
    if (src.report.is_null()) {
      src.report = part;
      continue;
    }
    if (part["tier"] != src.report["tier"] ||
        part.value("theta_e", json(nullptr)) != src.report.value("theta_e", json(nullptr))) {
      throw VerificationError("--from: " + file.string() + " is tier " + part["tier"].dump() +
                              " at θe " + part.value("theta_e", json(nullptr)).dump() +
                              ", the others tier " + src.report["tier"].dump() + " at θe " +
                              src.report.value("theta_e", json(nullptr)).dump() +
                              ": one page shows one tier at one θe");
    }
    for (auto& row : part["claims"]) src.report["claims"].push_back(std::move(row));
  }
  src.report.erase("generated_by");  // per row now: the merged files may come from several builds
  src.generators.assign(generators.begin(), generators.end());
  src.description = std::to_string(files.size()) + " per-claim reports (claim-<id>.json) in " +
                    from.string();
  src.files = files.size();
  return src;
}

std::vector<std::string> tier_claim_ids(const std::vector<Claim>& claims, Tier /*tier*/) {
  std::vector<std::string> ids;
  for (const auto& c : claims) ids.push_back(c.id);
  return ids;
}

void order_rows_by_claims(json& report, const std::vector<std::string>& claim_ids) {
  std::map<std::string, std::size_t> rank;
  for (std::size_t k = 0; k < claim_ids.size(); ++k) rank.emplace(claim_ids[k], k);
  json& rows = report["claims"];
  std::vector<json> sorted(rows.begin(), rows.end());
  std::stable_sort(sorted.begin(), sorted.end(), [&](const json& a, const json& b) {
    auto r = [&](const json& row) {
      const auto it = rank.find(claim_of(row.value("id", std::string())));
      return it == rank.end() ? claim_ids.size() : it->second;
    };
    return r(a) < r(b);
  });
  rows = json(sorted);
}

std::vector<std::string> missing_claims(const json& report, const std::vector<std::string>& claim_ids) {
  std::vector<std::string> missing;
  for (const auto& id : claim_ids) {
    bool found = false;
    for (const auto& row : report.value("claims", json::array())) {
      const std::string rid = row.value("id", std::string());
      found = found || rid == id || rid.rfind(id + "@", 0) == 0;
    }
    if (!found) missing.push_back(id);
  }
  return missing;
}

namespace {
// A number the paper prints, recomputed by the theory (kind "check", check_of "paper"); reports
// of earlier builds called these kind "paper-check".
bool is_paper_check(const json& row) {
  const std::string kind = row.value("kind", std::string());
  return kind == "paper-check" || (kind == "check" && row.value("check_of", std::string()) == "paper");
}

// The prediction at our own measured θe (add_measured_theta_e), "—" when there is none.
std::string ours_cell(const json& row) {
  const json p = row.value("predicted_from_measured_theta_e", json(nullptr));
  if (!p.is_object()) return "—";
  if (p.value("is_the_measurement", false)) return "(the measured θe)";
  const json predicted = row.value("predicted", json::object());
  const std::string key =
      predicted.is_object() && predicted.size() > 1 ? p.value("key", std::string()) + " = " : "";
  return key + fmt_number(p["value"], 4) + " ± " + fmt_number(p["error"], 2);
}

// The cells of a claim row, as both pages print them: claim, kind, relation, paper, predicted,
// prediction from our θe, measured ± error, verdict, rule, σ needed, run time (s), generated by.
std::vector<std::string> claim_cells(const json& row) {
  const json rule = row.value("verdict_rule", json(nullptr));
  const std::string verdict = row.value("verdict", std::string());
  return {row.value("id", std::string()), row.value("kind", std::string()),
          row.value("relation", std::string()), row.value("paper_ref", std::string()),
          predicted_cell(row.value("predicted", json::object())), ours_cell(row),
          measured_cell(row), verdict,
          rule.is_object() ? rule.value("applied", std::string("—")) : std::string("—"),
          rule.is_object() && rule.contains("resolution_sigma_needed")
              ? "≤ " + fmt_number(rule["resolution_sigma_needed"], 2)
              : std::string("—"),
          // a not-run row's runtime_s is only the time to say so
          verdict == "not-run" ? std::string("—") : fmt_number(row.value("runtime_s", json(nullptr)), 4),
          commit_of(row.value("generated_by", json::object()))};
}

// The cells of a paper-check row: check, relation, paper, theory, printed ± tolerance, verdict,
// generated by.
std::vector<std::string> paper_cells(const json& row) {
  return {row.value("id", std::string()), row.value("relation", std::string()),
          row.value("paper_ref", std::string()), predicted_cell(row.value("predicted", json::object())),
          measured_cell(row), row.value("verdict", std::string()),
          commit_of(row.value("generated_by", json::object()))};
}
}  // namespace

std::string results_markdown(const ResultsSource& source, const ResultsPageInfo& info) {
  // Our θe from the rows as they are on the page: a merged report of per-claim files has it only
  // in the packings.theta_e file, so it is found again among all the rows.
  json report = source.report;
  add_measured_theta_e(report);
  const std::string tier = report.value("tier", std::string("?"));
  std::ostringstream md;
  md << "# jamscale verification results (" << tier << " tier)\n\n"
     << "<!-- Generated: do not edit by hand. Regenerate with the command below. -->\n\n"
     << "- **Generated** " << info.generated_on << " by `" << info.command << "` (" << info.writer
     << ").\n"
     << "- **Source**: " << source.description << ".\n"
     << "- **Tier**: " << tier << "; predictions at θe = " << fmt_number(report.value("theta_e", json(nullptr)), 6)
     << ".\n"
     << "- **Report written by**: ";
  for (std::size_t i = 0; i < source.generators.size(); ++i) {
    md << (i ? ", " : "") << "jamscale-verify " << source.generators[i];
  }
  md << ".\n";
  if (const json& m = report["measured_theta_e"]; m.is_object()) {
    md << "- **Our θe** (measured in the packings): " << fmt_number(m["value"], 4) << " ± "
       << fmt_number(m["error"], 2) << " (" << m.value("row", std::string()) << "); *prediction "
       << "from our θe* is each θe-dependent prediction at it (error |d exponent/dθe| σ_θe).\n";
  } else {
    md << "- **Our θe**: none (" << report.value("measured_theta_e_reason", std::string()) << ").\n";
  }
  if (!info.note.empty()) md << "- **Note**: " << info.note << "\n";
  md << "\n"
     << "How to read it (README § Reading the report): *measured ± error* is the fitted exponent "
        "with its 1σ error (fit error ⊕ half the spread over fit windows); the verdict applies the "
        "claim's rule (claims.toml [claim.rule], the *rule* column says which branch): consistent, "
        "tension or inconsistent only when σ is small enough to tell the prediction from the named "
        "alternative (*σ needed*); unresolved when it is not, or when a point's block error did not "
        "converge; undetermined when nothing could be measured; not-run when the claim cannot be "
        "measured at this tier yet. A *check* (an engine identity) passes or fails against its "
        "stated tolerance. *run time* is the simulation time of the claim's "
        "state points in seconds (shared by the claims of one campaign; reused runs report their "
        "original time).\n\n";

  cli::TextTable claims{{"claim", "kind", "relation", "paper", "predicted", "prediction from our θe",
                         "measured ± error", "verdict", "rule", "σ needed", "run time (s)", "tier",
                         "generated by"},
                        {}};
  cli::TextTable paper{{"check", "relation", "paper", "theory", "printed ± tolerance", "verdict",
                        "generated by"},
                       {}};
  for (const auto& row : report.value("claims", json::array())) {
    if (is_paper_check(row)) {
      paper.rows.push_back(paper_cells(row));
    } else {
      std::vector<std::string> cells = claim_cells(row);
      cells.insert(cells.end() - 1, tier);  // the tier column before "generated by"
      claims.rows.push_back(std::move(cells));
    }
  }
  md << "## Claims (Table 1, Appendix C and the relations of the text)\n\n";
  claims.print_markdown(md);
  if (!paper.rows.empty()) {
    md << "\n## The paper's printed numbers against the theory module\n\n"
       << "Pass when the printed number is reproduced, to half a unit of its last digit, at "
          "θe = 0.44 (numerics) or 0.42311 (replica).\n\n";
    paper.print_markdown(md);
  }
  md << "\n## How each verdict was reached\n\n";
  for (const auto& row : report.value("claims", json::array())) {
    if (is_paper_check(row)) continue;
    md << "- **" << row.value("id", std::string()) << "** (" << row.value("verdict", std::string())
       << "): " << row.value("reason", std::string()) << "\n";
  }
  return md.str();
}

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {
std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// An <img> holding the file itself (PNG or SVG) as a data URI.
std::string embedded_image(const fs::path& file, const std::string& alt) {
  const std::string type = file.extension() == ".svg" ? "image/svg+xml" : "image/png";
  return "<img alt=\"" + html_escape(alt) + "\" src=\"data:" + type + ";base64," +
         base64(file_bytes(file)) + "\">";
}

// The page's style and the filters' script (no library, no network).
constexpr const char* kStyle = R"(
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.5em; }
table { border-collapse: collapse; font-size: 12.5px; }
th, td { border: 1px solid #ccc; padding: 2px 5px; vertical-align: top; }
th { background: #f0f0f0; position: sticky; top: 0; }
td.reason { min-width: 28em; color: #444; font-size: 12px; }
.v { font-weight: 600; white-space: nowrap; }
.v-consistent, .v-pass { background: #d8f0d8; } .v-tension { background: #fbe9c0; }
.v-inconsistent, .v-fail { background: #f6cccc; } .v-unresolved { background: #e4e4ee; }
.v-undetermined { background: #eeeeee; } .v-not-run { background: #fff; color: #888; }
#filters { margin: 1em 0; padding: .5em; border: 1px solid #ccc; }
#filters label { margin-right: 1em; white-space: nowrap; }
details { margin: .3em 0; } details img { max-width: 48em; display: block; }
.figures img { max-width: 48em; margin: .5em 0; display: block; }
)";

constexpr const char* kScript = R"(
function jamscaleApply() {
  const on = new Set(Array.from(document.querySelectorAll('#filters input[type=checkbox]'))
                         .filter(c => c.checked).map(c => c.value));
  const q = document.getElementById('q').value.toLowerCase();
  let shown = 0;
  for (const el of document.querySelectorAll('[data-verdict]')) {
    const show = on.has(el.dataset.verdict) && el.dataset.id.toLowerCase().includes(q);
    el.hidden = !show;
    if (show && el.tagName === 'TR') ++shown;
  }
  document.getElementById('shown').textContent = String(shown);
}
function jamscalePreset() {
  const hash = new URLSearchParams(window.location.hash.slice(1));
  if (hash.has('verdict')) {
    const want = new Set(hash.get('verdict').split(','));
    for (const c of document.querySelectorAll('#filters input[type=checkbox]')) c.checked = want.has(c.value);
  }
  if (hash.has('q')) document.getElementById('q').value = hash.get('q');
  jamscaleApply();
}
document.addEventListener('DOMContentLoaded', () => {
  for (const el of document.querySelectorAll('#filters input')) el.addEventListener('input', jamscaleApply);
  jamscalePreset();
});
window.addEventListener('hashchange', jamscalePreset);
// How many embedded figures decoded (read by the browser test): on the body when all have loaded.
window.addEventListener('load', () => {
  document.body.dataset.imagesDecoded =
      String(Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length);
});
)";
}  // namespace

std::string results_html(const ResultsSource& source, const ResultsPageInfo& info,
                         const fs::path& figures_dir) {
  json report = source.report;
  add_measured_theta_e(report);
  const std::string tier = report.value("tier", std::string("?"));
  const json rows = report.value("claims", json::array());
  std::map<std::string, int> verdicts;  // the filters, with counts, in a fixed order below
  for (const auto& row : rows) ++verdicts[row.value("verdict", std::string("?"))];
  const bool have_figures = fs::is_directory(figures_dir);

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>jamscale verification results (" << html_escape(tier) << " tier)</title>\n"
    << "<style>" << kStyle << "</style>\n<script>" << kScript << "</script>\n</head>\n<body>\n"
    << "<!-- Generated: do not edit by hand. -->\n"
    << "<h1>jamscale verification results (" << html_escape(tier) << " tier)</h1>\n<ul>\n"
    << "<li><b>Generated</b> " << html_escape(info.generated_on) << " by <code>"
    << html_escape(info.command) << "</code> (" << html_escape(info.writer) << ").</li>\n"
    << "<li><b>Source</b>: " << html_escape(source.description) << ".</li>\n"
    << "<li><b>Tier</b>: " << html_escape(tier) << "; predictions at θe = "
    << html_escape(fmt_number(report.value("theta_e", json(nullptr)), 6)) << ".</li>\n"
    << "<li><b>Report written by</b>: ";
  for (std::size_t i = 0; i < source.generators.size(); ++i) {
    h << (i ? ", " : "") << "jamscale-verify " << html_escape(source.generators[i]);
  }
  h << ".</li>\n";
  if (const json& m = report["measured_theta_e"]; m.is_object()) {
    h << "<li><b>Our θe</b> (measured in the packings): " << html_escape(fmt_number(m["value"], 4))
      << " ± " << html_escape(fmt_number(m["error"], 2)) << " ("
      << html_escape(m.value("row", std::string())) << ").</li>\n";
  }
  if (!info.note.empty()) h << "<li><b>Note</b>: " << html_escape(info.note) << "</li>\n";
  h << "<li><b>Figures</b>: "
    << (have_figures ? "embedded from " + html_escape(figures_dir.string())
                     : "none (no figures directory " + html_escape(figures_dir.string()) + ")")
    << ".</li>\n</ul>\n"
    << "<p>How to read it: README § Reading the report (the same table as "
       "<code>verification.md</code>). A verdict of consistent, tension or inconsistent needs σ "
       "small enough to tell the prediction from the rule's alternative (σ needed); unresolved "
       "when it is not or when a point's block error did not converge.</p>\n";

  // Filters: the verdicts in the order a reader triages them, then any other.
  h << "<div id=\"filters\">Show: ";
  std::vector<std::string> order{"inconsistent", "fail",         "tension", "consistent",
                                 "pass",         "unresolved",   "undetermined", "not-run"};
  for (const auto& [v, n] : verdicts) {
    if (std::find(order.begin(), order.end(), v) == order.end()) order.push_back(v);
  }
  for (const auto& v : order) {
    const auto it = verdicts.find(v);
    if (it == verdicts.end()) continue;
    h << "<label class=\"v v-" << html_escape(v) << "\"><input type=\"checkbox\" value=\""
      << html_escape(v) << "\" checked> " << html_escape(v) << " (" << it->second << ")</label>";
  }
  h << " <label>id contains <input id=\"q\" type=\"search\" size=\"18\"></label> <span "
       "id=\"shown\">"
    << rows.size() << "</span> of " << rows.size() << " rows shown</div>\n";

  auto verdict_cell = [](const std::string& v) {
    return "<td class=\"v v-" + html_escape(v) + "\">" + html_escape(v) + "</td>";
  };
  auto row_attributes = [](const json& row) {
    return " data-verdict=\"" + html_escape(row.value("verdict", std::string("?"))) +
           "\" data-id=\"" + html_escape(row.value("id", std::string())) + "\"";
  };

  h << "<h2>Claims (Table 1, Appendix C and the relations of the text)</h2>\n<table>\n<thead><tr>";
  for (const char* c : {"claim", "kind", "relation", "paper", "predicted", "prediction from our θe",
                        "measured ± error", "verdict", "rule", "σ needed", "run time (s)",
                        "generated by", "how the verdict was reached"}) {
    h << "<th>" << c << "</th>";
  }
  h << "</tr></thead>\n<tbody>\n";
  std::ostringstream paper;
  // One <tr> of cells (escaped), the verdict's cell coloured; claims link their figure.
  auto print_row = [&](std::ostream& out, const json& row, const std::vector<std::string>& cells,
                       std::size_t verdict_column, bool link) {
    out << "<tr" << row_attributes(row) << ">";
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (k == verdict_column) {
        out << verdict_cell(cells[k]);
      } else if (k == 0 && link) {
        out << "<td><a href=\"#fig-" << html_escape(cells[0]) << "\">" << html_escape(cells[0])
            << "</a></td>";
      } else {
        out << "<td>" << html_escape(cells[k]) << "</td>";
      }
    }
  };
  for (const auto& row : rows) {
    if (is_paper_check(row)) {
      print_row(paper, row, paper_cells(row), 5, false);
      paper << "</tr>\n";
    } else {
      print_row(h, row, claim_cells(row), 7, true);
      h << "<td class=\"reason\">" << html_escape(row.value("reason", std::string())) << "</td></tr>\n";
    }
  }
  h << "</tbody>\n</table>\n";
  if (!paper.str().empty()) {
    h << "<h2>The paper's printed numbers against the theory module</h2>\n<table>\n<thead><tr>"
         "<th>check</th><th>relation</th><th>paper</th><th>theory</th><th>printed ± "
         "tolerance</th><th>verdict</th><th>generated by</th></tr></thead>\n<tbody>\n"
      << paper.str() << "</tbody>\n</table>\n";
  }

  if (have_figures) {
    h << "<h2>Each claim's figure</h2>\n";
    for (const auto& row : rows) {
      if (is_paper_check(row)) continue;
      const std::string id = row.value("id", std::string());
      const fs::path png = figures_dir / ("claim_" + id + ".png");
      if (!fs::is_regular_file(png)) continue;
      h << "<details id=\"fig-" << html_escape(id) << "\"" << row_attributes(row) << "><summary>"
        << html_escape(id) << " (" << html_escape(row.value("verdict", std::string())) << ")</summary>"
        << embedded_image(png, id) << "</details>\n";
    }
    std::vector<fs::path> paper_figures;
    if (fs::is_directory(figures_dir / "paper")) {
      for (const auto& e : fs::directory_iterator(figures_dir / "paper")) {
        if (e.path().extension() == ".svg") paper_figures.push_back(e.path());
      }
    }
    std::sort(paper_figures.begin(), paper_figures.end());
    if (!paper_figures.empty()) {
      h << "<h2>The paper's figures, redrawn from this report</h2>\n<div class=\"figures\">\n";
      for (const auto& f : paper_figures) {
        h << "<figure><figcaption><code>" << html_escape(f.filename().string())
          << "</code> (data: <code>" << html_escape(f.stem().string()) << ".tsv</code>)"
          << "</figcaption>" << embedded_image(f, f.stem().string()) << "</figure>\n";
      }
      h << "</div>\n";
    }
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace jamscale::verification
