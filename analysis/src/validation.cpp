#include "validation.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis::detail {

std::string show(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  // The shortest of %.6g and %.17g that reads back as x, so messages show the value as written.
  std::snprintf(buf, sizeof buf, "%.6g", x);
  if (std::strtod(buf, nullptr) != x) std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

void require_finite(std::span<const double> values, std::string_view name) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw AnalysisError(
          std::string(name) + "[" + std::to_string(i) + "] = " + show(values[i]) + " is not finite",
          i);
    }
  }
}

void require_samples(std::size_t n, std::size_t minimum, std::string_view what) {
  if (n < minimum) {
    throw AnalysisError(std::string(what) + ": " + std::to_string(n) + " samples, needs at least " +
                        std::to_string(minimum));
  }
}

}  // namespace jamscale::analysis::detail
