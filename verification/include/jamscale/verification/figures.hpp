#pragma once
/// \file figures.hpp
/// Figures of the report: data files written here, drawn by the gnuplot scripts in figures/.

#include <filesystem>
#include <vector>

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

/// Writes the theory figures' data into report_dir/figures/data/ and draws
/// report_dir/figures/{theory_exponents,crossover}.png. A figure gnuplot fails to draw is
/// returned with drawn = false and the reason (never silently dropped).
std::vector<Figure> draw_theory_figures(const std::filesystem::path& report_dir, double theta_e);

}  // namespace jamscale::verification
