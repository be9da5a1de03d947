#pragma once
/// \file figures.hpp
/// Figures of the report: data files written here, drawn by the gnuplot scripts in figures/.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

/// Writes the theory figures' data into report_dir/figures/data/ and draws
/// report_dir/figures/{theory_exponents,crossover}.png. A figure gnuplot fails to draw is
/// returned with drawn = false and the reason (never silently dropped).
std::vector<Figure> draw_theory_figures(const std::filesystem::path& report_dir, double theta_e);

/// For a measured claim (a row with points and a converged fit): writes
/// figures/data/claim_<id>.tsv and draws figures/claim_<id>.png (claim_fit.gp): the points with
/// error bars, the fit over its window and the theory exponent. Rows without a fit get none.
std::optional<Figure> draw_claim_figure(const std::filesystem::path& report_dir, const ReportRow& row);

/// For a claim on ε_v against 𝓛 (y = velocity_decorrelation_strain, x = lever) with two or more
/// state points: figures/collapse_<id>.png, C(Δγ) against Δγ and against Δγ 𝓛² (paper Fig. 6c,d)
/// from each point's C(Δγ) and rms lever in extra.curves (point_curves.hpp; correlation_collapse.gp).
std::optional<Figure> draw_correlation_collapse_figure(const std::filesystem::path& report_dir, const ReportRow& row);

/// For a crossover row (extra.crossover, crossover.hpp) with a critical fit: figures/flow_curves_<id>.png,
/// the ladders' σ/ε̇ against ε̇ and their collapse against ε̇/ε̇_{v→i} (flow_curve_collapse.gp).
std::optional<Figure> draw_flow_curve_collapse_figure(const std::filesystem::path& report_dir,
                                                      const ReportRow& row, double inverse_gamma_phi);

/// The error-against-run-time figure of one hard-limit convergence table (convergence.hpp).
std::optional<Figure> draw_convergence_figure(const std::filesystem::path& report_dir,
                                              const nlohmann::json& table);

}  // namespace jamscale::verification
