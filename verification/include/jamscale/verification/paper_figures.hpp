#pragma once
/// \file paper_figures.hpp
/// The paper's figures regenerated from a report (verification.json form) alone: Fig. 5 (a) μ,
/// (b) φ, (c) δz against 𝓙; Fig. 6 (a) 𝓛 against 𝓙, (b) −d𝓛/dγ against 𝓛, (c, d) C(Δγ) and its
/// collapse against Δγ𝓛²; Fig. 7 the crossover collapse of Eq. (vis) and η against δφ; Table 1
/// as a chart and the error against run time of every claim; P(f) and δμ_N(N) from the packings.
///
/// Each figure is REPORT/figures/paper/<name>.{png,svg} with its data <name>.tsv (gnuplot-ready
/// blocks, each headed by the report row it comes from) and the script <name>.gp that drew it
/// (`cd figures/paper && gnuplot <name>.gp` redraws it). Names start with the paper's figure
/// number (fig5a…, fig6c…, fig7…, table1…; appC… for the Appendix C packings). index.tsv lists
/// every figure: drawn or not, the rows it was drawn from, its caption or why it was not drawn.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

/// The names of every paper figure draw_paper_figures makes (one per row for Fig. 6c, d: these
/// are the base names, a row's label is appended after an underscore).
const std::vector<std::string>& paper_figure_names();

/// Draws the paper's figures from `report` (verification.json form: tier, theta_e, claims, ...)
/// into report_dir/figures/paper/. A figure without the rows it needs is returned with drawn =
/// false and the reason (never silently dropped); a gnuplot failure likewise. Files are written
/// atomically (a figure is either whole or absent).
std::vector<Figure> draw_paper_figures(const nlohmann::json& report,
                                       const std::filesystem::path& report_dir);

}  // namespace jamscale::verification
