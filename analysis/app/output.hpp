#pragma once
// Output helpers shared by the subcommands.

#include <cmath>
#include <nlohmann/json.hpp>

namespace jamscale::analyze {

/// JSON has no NaN or infinity: such a value is written as null.
inline nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace jamscale::analyze
