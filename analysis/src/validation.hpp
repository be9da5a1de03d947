#pragma once
// Input checks shared by the analysis functions; each throws AnalysisError naming the array, the
// element and the value.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace jamscale::analysis::detail {

/// "1.5", "nan", "-inf": a value as messages show it (17 significant digits when needed).
std::string show(double x);

/// Every element finite; otherwise AnalysisError "<name>[i] = <value> is not finite" with element
/// i.
void require_finite(std::span<const double> values, std::string_view name);

/// At least `minimum` samples; otherwise AnalysisError "<what>: <n> samples, needs at least <m>".
void require_samples(std::size_t n, std::size_t minimum, std::string_view what);

}  // namespace jamscale::analysis::detail
