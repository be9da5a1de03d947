// jamscale-verify: runs the verification claims (Table 1, Appendix C) and the paper checks, and
// writes DIR/verification.md, DIR/verification.json and DIR/figures/ (default DIR build/report).
// --list prints the claim ids of a tier (the verification ctests are made from it), --list-campaigns
// each with the campaigns it runs (each campaign is a ctest fixture of its claims);
// --results-markdown OUT --from DIR writes the results page (docs/results.md) from a report.
// Exit 0 on success; 1 when a claim's or a convergence table's evaluation failed (a run failed, an observable is missing:
// the report is still written and says which); 2 on bad usage; 77 when --only names a claim that
// cannot be run yet (ctest reports it as skipped, never as passed).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <utility>

#include "cli_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/theta.hpp"
#include "jamscale/verification/campaign.hpp"
#include "jamscale/verification/claims.hpp"
#include "jamscale/verification/convergence.hpp"
#include "jamscale/verification/envelopes.hpp"
#include "jamscale/verification/figures.hpp"
#include "jamscale/verification/paper_figures.hpp"
#include "jamscale/verification/report.hpp"
#include "jamscale/verification/results_page.hpp"
#include "jamscale/version.hpp"

namespace fs = std::filesystem;
namespace v = jamscale::verification;
namespace th = jamscale::theory;

namespace {

constexpr int kExitNotRun = 77;

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// The tier of a report read with --from (quick or full; anything else is refused).
v::Tier report_tier(const v::ResultsSource& source) {
  const std::string tier_text = source.report.value("tier", std::string());
  if (tier_text != "quick" && tier_text != "full") {
    throw v::VerificationError("--from: " + source.description + " has tier '" + tier_text +
                               "' (accepted: quick, full)");
  }
  return tier_text == "quick" ? v::Tier::kQuick : v::Tier::kFull;
}

// --results-markdown: the results page from a report (results_page.hpp). Every claim of the
// report's tier must have a row, else nothing is written and the missing ids are named.
// The figures a page made from `from` embeds: FROM/figures (a whole report's --out), else
// FROM/report/figures (the ctests' verification-ctest/, where the paper-figures test draws them).
fs::path figures_of(const fs::path& from) {
  const fs::path dir = fs::is_directory(from) ? from : from.parent_path();
  return fs::is_directory(dir / "figures") ? dir / "figures" : dir / "report" / "figures";
}

int write_results_page(const fs::path& page, const fs::path& from, const fs::path& claims_file,
                       const std::string& note, bool html) {
  v::ResultsSource source = v::read_results_source(from);
  const v::Tier tier = report_tier(source);
  const auto claim_ids = v::tier_claim_ids(v::load_claims(claims_file), tier);
  const auto missing = v::missing_claims(source.report, claim_ids);
  if (!missing.empty()) {
    std::string ids;
    for (const auto& id : missing) ids += (ids.empty() ? "" : ", ") + id;
    throw v::VerificationError("--from: " + source.description + " has no row for " +
                               std::to_string(missing.size()) + " claim(s) of the " + v::tier_name(tier) +
                               " tier in " + claims_file.string() + ": " + ids);
  }
  v::order_rows_by_claims(source.report, claim_ids);
  const v::ResultsPageInfo info{
      utc_now(),
      std::string("jamscale-verify ") + (html ? "--results-html " : "--results-markdown ") + page.string() +
          " --from " + from.string() +
          (note.empty() ? "" : " --note '" + note + "'"),
      "jamscale-verify " + std::string(jamscale::version_string()) + " (" +
          std::string(jamscale::git_commit()) + ")",
      note};
  v::write_atomic(page, html ? v::results_html(source, info, figures_of(from)) : v::results_markdown(source, info));
  std::cout << "results page: " << page.string() << " (" << source.description << ")\n";
  return 0;
}

// --update-envelopes: the envelopes of the report's tier replaced by its rows; the other tier's
// kept. Prints what changed; writes the file atomically.
int update_envelopes(const fs::path& file, const fs::path& from) {
  v::ResultsSource source = v::read_results_source(from);
  const v::Tier tier = report_tier(source);
  const v::Envelopes before = v::load_envelopes(file);
  v::Envelopes after;
  after.n_sigma = before.n_sigma;
  for (const auto& r : before.rows) {
    if (r.tier != tier) after.rows.push_back(r);
  }
  for (auto& r : v::envelopes_from_report(source.report, tier)) after.rows.push_back(std::move(r));
  const std::string diff = v::envelope_diff(before, after);
  std::cout << (diff.empty() ? std::string("no change\n") : diff);
  v::write_atomic(file, v::envelopes_toml(after));
  std::cout << "envelopes: " << file.string() << " (" << source.description << ")\n";
  return 0;
}

// Every figure of a report: the theory's, each claim's, each convergence table's, and the paper's
// (paper_figures.hpp, from the report's JSON form alone).
std::vector<v::Figure> draw_all_figures(const v::Report& report, const nlohmann::json& report_json,
                                        const fs::path& out) {
  std::vector<v::Figure> figures = v::draw_theory_figures(out, report.theta_e);
  const double inverse_gamma_phi = 1.0 / th::find_exponent("gamma_phi")->value(report.theta_e);
  for (const auto& row : report.rows) {
    // A row whose data a figure cannot read is listed as not drawn, with the reason.
    const auto guarded = [&](const std::string& what, const auto& draw) {
      try {
        if (auto f = draw()) figures.push_back(*f);
      } catch (const std::exception& e) {
        figures.push_back({what + "_" + row.id, {}, false, std::string("its data could not be read: ") + e.what()});
      }
    };
    guarded("claim", [&] { return v::draw_claim_figure(out, row); });
    if (row.extra.is_object() && row.extra.value("y", "") == "velocity_decorrelation_strain" &&
        row.extra.value("x", "") == "lever") {
      guarded("collapse", [&] { return v::draw_correlation_collapse_figure(out, row); });
    }
    if (row.extra.is_object() && row.extra.contains("crossover")) {
      guarded("flow_curves", [&] { return v::draw_flow_curve_collapse_figure(out, row, inverse_gamma_phi); });
    }
  }
  for (const auto& table : report.convergence) {
    if (auto f = v::draw_convergence_figure(out, table)) figures.push_back(*f);
  }
  for (auto& f : v::draw_paper_figures(report_json, out)) figures.push_back(std::move(f));
  return figures;
}

void print_figures(const std::vector<v::Figure>& figures, const fs::path& out) {
  for (const auto& f : figures) {
    std::cerr << "figure " << f.name << ": " << (f.drawn ? (out / f.png).string() : "NOT DRAWN: " + f.message)
              << '\n';
  }
}

// --figures-only: every figure redrawn from a report (read_results_source: a verification.json,
// its directory, or the ctests' per-claim reports) into `out`, running nothing. Exit 0 when the
// report was read (figures that could not be drawn are listed, with their reasons).
int redraw_figures(const fs::path& from, const fs::path& out) {
  v::ResultsSource source;
  try {
    source = v::read_results_source(from);
  } catch (const v::VerificationError& e) {
    throw v::VerificationError(std::string(e.what()) +
                               " (--figures-only redraws the figures of a report: make one first with "
                               "`scripts/jamscale verify`, or name one with --from, e.g. "
                               "build/verification-ctest after `scripts/jamscale test`)");
  }
  v::Report report;
  report.tier = report_tier(source);
  report.theta_e = source.report.value("theta_e", 0.0);
  for (const auto& r : source.report.value("claims", nlohmann::json::array())) {
    report.rows.push_back(v::row_from_json(r));
  }
  report.convergence = source.report.value("convergence", nlohmann::json::array());
  fs::create_directories(out / "figures");
  const auto figures = draw_all_figures(report, source.report, out);
  print_figures(figures, out);
  int drawn = 0;
  for (const auto& f : figures) drawn += f.drawn ? 1 : 0;
  std::cout << "figures: " << drawn << " of " << figures.size() << " drawn from " << source.description << " into "
            << (out / "figures").string() << " (the paper's: " << (out / "figures" / "paper" / "index.tsv").string()
            << ")\n";
  return 0;
}

// --campaign ID: one campaign's points run (or reused, or listed under --collect) by the process's
// executor, without a claim: a user's sweep. Prints point, status, strain done, runtime, reused
// and folder as TSV. Exit 0 when every point has finished (or, with --dry-run / --no-wait, was
// printed / submitted: the missing ones are named on stderr); 1 when points are still missing
// under --collect or a run failed (named on stderr); 2 for an unknown campaign or tier.
int run_one_campaign(const std::string& id, v::Tier tier, const fs::path& file, const fs::path& runs,
                     const fs::path& sim_exe) {
  const auto campaigns = v::load_campaigns(file);
  const auto it = campaigns.find(id);
  if (it == campaigns.end()) {
    std::vector<std::string> ids;
    for (const auto& [k, c] : campaigns) ids.push_back(k);
    const std::string near = jamscale::cli::closest_match(id, ids);
    throw v::VerificationError("--campaign: no campaign '" + id + "' in " + file.string() +
                               (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  if (!it->second.tiers.count(tier)) {
    throw v::VerificationError("--campaign: campaign '" + id + "' in " + file.string() + " has no " +
                               v::tier_name(tier) + " tier (give --tier)");
  }
  std::vector<v::PointResult> results;
  try {
    results = v::run_campaign(it->second, tier, runs, sim_exe);
  } catch (const v::CampaignIncomplete& e) {
    std::cerr << "jamscale-verify: " << e.what() << '\n';
    return v::campaign_executor().collect ? 1 : 0;
  } catch (const v::VerificationError& e) {
    std::cerr << "jamscale-verify: error: " << e.what() << '\n';
    return 1;
  }
  std::cout << "point\tstatus\tstrain_done\truntime_s\treused\tdir\n";
  for (const auto& r : results) {
    std::cout << r.id << '\t' << r.summary.value("status", std::string("?")) << '\t'
              << r.summary.value("strain_done", 0.0) << '\t' << r.summary.value("runtime_s", 0.0) << '\t'
              << (r.reused ? "yes" : "no") << '\t' << r.dir.string() << '\n';
  }
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"jamscale-verify: measure the claims of the paper's Table 1 and Appendix C and\n"
               "check every number the paper prints; writes verification.md, verification.json\n"
               "and figures/ into --out.\n\n"
               "Examples:\n"
               "  jamscale-verify --tier quick\n"
               "  jamscale-verify --only viscous.gamma_mu --out /tmp/report\n"
               "  jamscale-verify --figures-only\n"
               "  jamscale-verify --list --tier quick\n"
               "  jamscale-verify --tier full --executor slurm --slurm-partition batch --no-wait\n"
               "  jamscale-verify --tier full --collect\n"
               "  jamscale-verify --results-markdown docs/results.md --from build/report\n"
               "  jamscale-verify --update-envelopes --from build/verification-ctest",
               "jamscale-verify"};
  app.set_version_flag("--version", std::string("jamscale-verify ") +
                                        std::string(jamscale::version_string()) + " (" +
                                        std::string(jamscale::git_commit()) + ")");
  v::Tier tier = v::Tier::kQuick;
  std::string only;
  fs::path out = JAMSCALE_DEFAULT_REPORT_DIR;
  fs::path claims_file = JAMSCALE_CLAIMS_FILE;
  std::string theta_text = "numerics";
  bool figures_only = false;
  fs::path runs = JAMSCALE_DEFAULT_RUNS_DIR;
  bool list = false;
  fs::path results_page;
  fs::path results_from = JAMSCALE_DEFAULT_REPORT_DIR;
  std::string results_note;
  fs::path envelopes_file = JAMSCALE_ENVELOPES_FILE;
  fs::path sim_exe = JAMSCALE_SIM_EXE;
  bool update = false;
  const std::map<std::string, v::Tier> tiers{{"quick", v::Tier::kQuick}, {"full", v::Tier::kFull}};
  app.add_option("--tier", tier, "quick | full")
      ->transform(CLI::CheckedTransformer(tiers))
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--only", only, "run one claim (its id)");
  std::string campaign_only;
  app.add_option("--campaign", campaign_only,
                 "run (or, with --collect, list) one campaign of --claims at --tier through --executor, "
                 "no claim and no report: a sweep of scenes x parameters x seeds written as [[campaign]] "
                 "tables; prints a TSV of its points");
  app.add_option("--out", out, "report directory")->capture_default_str();
  app.add_option("--claims", claims_file, "claims file")->capture_default_str();
  app.add_option("--theta-e", theta_text, "θe of the predictions (number, numerics, replica)")
      ->capture_default_str();
  app.add_flag("--figures-only", figures_only,
               "redraw every figure from the report in --from (default: --out) without running anything: "
               "the paper's figures (figures/paper/), the claims' and the theory's");
  app.add_option("--runs", runs, "where the campaign runs live (finished runs are reused)")
      ->capture_default_str();
  app.add_flag("--list", list, "print the claim ids of --tier, one a line, and exit");
  bool list_campaigns = false;
  app.add_flag("--list-campaigns", list_campaigns,
               "print each claim id of --tier, a tab and the campaigns it runs at --tier (space-separated, "
               "none for a claim the tier does not measure), one claim a line, and exit");
  app.add_option("--results-markdown", results_page,
                 "write the results page (markdown) from the report in --from, and exit");
  fs::path results_html;
  app.add_option("--results-html", results_html,
                 "write the results page as one self-contained HTML file (verdict filters, the figures of "
                 "FROM/figures or FROM/report/figures embedded) from the report in --from, and exit")
      ->excludes("--results-markdown");
  app.add_option("--from", results_from,
                 "with --results-markdown, --results-html, --update-envelopes or --figures-only: a report directory "
                 "(verification.json), a report file, or a directory of per-claim reports (the ctests' "
                 "verification-ctest/)")
      ->capture_default_str();
  app.add_option("--note", results_note,
                 "with --results-markdown or --results-html: one line for the page's header (e.g. how loaded the "
                 "machine was while the runs were made)");
  app.add_option("--sim", sim_exe, "the jamscale-sim that runs the campaigns (e.g. a copy kept while rebuilding)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_option("--envelopes", envelopes_file, "regression envelopes file (envelopes.hpp)")
      ->capture_default_str();
  app.add_flag("--update-envelopes", update,
               "rewrite --envelopes from the report in --from (its tier), print the changes, and exit");
  // Executors (campaign.hpp, docs/executors.md).
  std::string executor = "local";
  bool collect = false;
  bool dry_run = false;
  bool no_wait = false;
  v::SlurmOptions slurm;
  app.add_option("--executor", executor, "how campaign points are run: local (this machine) | slurm (sbatch job arrays)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  app.add_flag("--collect", collect,
               "run nothing: build the report from the runs that have finished; the claims with "
               "missing points are not-run and name them");
  app.add_flag("--dry-run", dry_run, "with --executor slurm: print the job-array scripts, submit nothing, write no report");
  app.add_flag("--no-wait", no_wait, "with --executor slurm: submit and return (collect later with --collect)");
  app.add_option("--slurm-partition", slurm.partition, "with --executor slurm: sbatch --partition");
  app.add_option("--slurm-time", slurm.time,
                 "with --executor slurm: sbatch --time (minutes, or [D-]HH:MM:SS; default: 3 x the "
                 "cost estimate from the campaign's finished points, else 120 minutes)")
      ->check(CLI::Validator(
          [](const std::string& t) {
            static const std::regex form("^([0-9]+-)?[0-9]+(:[0-9]+){0,2}$");
            return std::regex_match(t, form) ? std::string()
                                             : "'" + t + "' is not a Slurm time (accepted: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S)";
          },
          "TIME"));
  app.add_option("--slurm-cpus", slurm.cpus_per_task, "with --executor slurm: sbatch --cpus-per-task")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--sbatch-arg", slurm.sbatch_args,
                 "with --executor slurm: one more sbatch option, e.g. --sbatch-arg=--account=x (repeatable)");
  app.add_option("--slurm-poll", slurm.poll_s, "with --executor slurm: seconds between squeue polls while waiting")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "jamscale-verify: error: " << e.what() << '\n';
    return 2;
  }

  if (executor != "slurm") {
    for (const char* o : {"--dry-run", "--no-wait", "--slurm-partition", "--slurm-time", "--slurm-cpus", "--sbatch-arg",
                          "--slurm-poll"}) {
      if (app.count(o) > 0) {
        std::cerr << "jamscale-verify: error: " << o << " needs --executor slurm (given: --executor " << executor << ")\n";
        return 2;
      }
    }
  }
  if (collect && (dry_run || no_wait)) {
    std::cerr << "jamscale-verify: error: --collect runs nothing: it takes neither --dry-run nor --no-wait\n";
    return 2;
  }

  if (list) {
    for (const auto& id : v::tier_claim_ids(v::load_claims(claims_file), tier)) std::cout << id << '\n';
    return 0;
  }
  if (list_campaigns) {
    const auto claims = v::load_claims(claims_file);
    for (const auto& id : v::tier_claim_ids(claims, tier)) {
      const auto c = std::find_if(claims.begin(), claims.end(), [&](const v::Claim& x) { return x.id == id; });
      std::set<std::string> campaigns;
      if (const auto t = c->tiers.find(tier); t != c->tiers.end()) {
        for (const auto& spec : t->second) {
          if (!spec.campaign.empty()) campaigns.insert(spec.campaign);
        }
      }
      std::cout << id << '\t';
      const char* sep = "";
      for (const auto& k : campaigns) std::cout << std::exchange(sep, " ") << k;
      std::cout << '\n';
    }
    return 0;
  }
  if (!results_page.empty()) return write_results_page(results_page, results_from, claims_file, results_note, false);
  if (!results_html.empty()) return write_results_page(results_html, results_from, claims_file, results_note, true);
  if (update) return update_envelopes(envelopes_file, results_from);
  if (figures_only) return redraw_figures(app.count("--from") > 0 ? results_from : out, out);

  v::Report report;
  report.tier = tier;
  report.theta_e = th::parse_theta_e(theta_text);
  v::ExecutorOptions executor_options;
  executor_options.kind = executor == "slurm" ? v::ExecutorKind::kSlurm : v::ExecutorKind::kLocal;
  executor_options.collect = collect;
  executor_options.dry_run = dry_run;
  executor_options.wait = !no_wait;
  executor_options.slurm = slurm;
  executor_options.script_out = &std::cout;
  v::set_campaign_executor(executor_options);
  if (!campaign_only.empty()) return run_one_campaign(campaign_only, tier, claims_file, runs, sim_exe);
  const auto claims = v::load_claims(claims_file);
  const v::VerifyContext ctx{v::load_campaigns(claims_file), runs, sim_exe};

  if (!only.empty()) {
    std::vector<std::string> ids;
    for (const auto& c : claims) ids.push_back(c.id);
    const auto it = std::find(ids.begin(), ids.end(), only);
    if (it == ids.end()) {
      const std::string near = jamscale::cli::closest_match(only, ids);
      throw v::VerificationError("--only: no claim '" + only + "' in " + claims_file.string() +
                                 (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  }

  if (!dry_run) fs::create_directories(out / "figures");
  bool convergence_failed = false;
  {
    for (const auto& c : claims) {
      if (!only.empty() && c.id != only) continue;
      for (auto& r : v::evaluate_claim(c, tier, report.theta_e, ctx)) report.rows.push_back(std::move(r));
      // The full tier also reports the quick-tier measurement of the same claim (error against
      // run time across tiers); its runs are reused when they exist.
      if (tier == v::Tier::kFull && c.tiers.count(v::Tier::kFull) && c.tiers.count(v::Tier::kQuick)) {
        for (auto& r : v::evaluate_claim(c, v::Tier::kQuick, report.theta_e, ctx)) {
          report.other_tier_rows.push_back(std::move(r));
        }
      }
    }
    if (only.empty()) {
      for (auto& r : v::paper_check_rows(report.theta_e)) report.rows.push_back(std::move(r));
      for (const auto& c : v::load_convergence(claims_file)) {
        if (c.tier != tier && tier != v::Tier::kFull) continue;  // the full report shows both
        try {
          report.convergence.push_back(v::evaluate_convergence(c, ctx));
        } catch (const v::CampaignIncomplete& e) {
          // --collect or --no-wait: its runs are not all in yet; listed, not a failure.
          report.convergence.push_back(
              {{"id", c.id}, {"description", c.description}, {"error", std::string("not run: ") + e.what()}});
        } catch (const std::exception& e) {
          // Reported in the table, and the exit code says an evaluation failed (as for claims).
          report.convergence.push_back({{"id", c.id}, {"description", c.description}, {"error", e.what()}});
          convergence_failed = true;
        }
      }
    }
  }
  if (dry_run) return 0;  // the scripts are printed; nothing ran, so no report
  // Figures belong to the whole report; a single claim (--only, as ctest runs it) draws none.
  if (only.empty()) {
    report.figures = draw_all_figures(report, v::to_json(report), out);
    print_figures(report.figures, out);
  }

  const nlohmann::json report_json = v::to_json(report);
  if (only.empty()) {
    v::write_atomic(out / "verification.json", report_json.dump(2) + "\n");
    v::write_atomic(out / "verification.md", v::to_markdown(report));
    // The same report as one HTML file with its figures (results_page.hpp).
    const v::ResultsSource self = v::read_results_source(out / "verification.json");
    const v::ResultsPageInfo info{utc_now(), "jamscale-verify (this run, beside verification.md)",
                                  "jamscale-verify " + self.generators.front(), ""};
    v::write_atomic(out / "verification.html", v::results_html(self, info, out / "figures"));
  } else {
    // One claim: its own files, so that a ctest run does not overwrite the full report.
    v::write_atomic(out / ("claim-" + only + ".json"), report_json.dump(2) + "\n");
  }
  std::cout << v::to_text(report);
  // Regression envelopes: a claim row that moved out of its recorded envelope, and a check that
  // failed, fail the run (and so the claim's ctest).
  const v::Envelopes envelopes = v::load_envelopes(envelopes_file);
  const nlohmann::json& rows_json = report_json["claims"];
  bool tier_recorded = false;
  for (const auto& e : envelopes.rows) tier_recorded = tier_recorded || e.tier == tier;
  bool regressed = false;
  if (tier_recorded) {
    for (const auto& why : v::envelope_violations(envelopes, tier, rows_json)) {
      std::cout << "ENVELOPE " << why << '\n';
      regressed = true;
    }
  } else {
    std::cout << "note: " << envelopes_file.string() << " records no envelope for the " << v::tier_name(tier)
              << " tier: nothing to compare\n";
  }
  for (const auto& row : report.rows) {
    if (row.kind == "check" && row.verdict == v::Verdict::kFail && row.extra.value("check_of", "") == "engine") {
      std::cout << "CHECK FAILED " << row.id << ": " << row.reason << '\n';
      regressed = true;
    }
  }
  bool failed = convergence_failed;
  for (const auto& row : report.rows) failed = failed || row.extra.value("evaluation_failed", false);
  if (only.empty()) std::cout << "report: " << (out / "verification.md").string() << '\n';
  if (failed || regressed) return 1;
  if (!only.empty() && report.rows.front().verdict == v::Verdict::kNotRun) return kExitNotRun;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const v::VerificationError& e) {
    std::cerr << "jamscale-verify: error: " << e.what() << '\n';
    return 2;
  } catch (const th::TheoryError& e) {
    std::cerr << "jamscale-verify: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "jamscale-verify: internal error: " << e.what() << '\n';
    return 1;
  }
}
