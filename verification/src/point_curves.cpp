#include "jamscale/verification/point_curves.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace jamscale::verification {

namespace fs = std::filesystem;
using json = nlohmann::json;

json lever_rate_curve(const fs::path& run_dir, const std::string& point) {
  std::ifstream in(run_dir / "lever_rate.tsv");
  if (!in) return nullptr;
  json rows = json::array();
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("lever", 0) == 0) continue;
    std::istringstream ls(line);
    double l, r, e, c, fitted = -1;
    if (!(ls >> l >> r >> e >> c) || !(r > 0)) continue;
    if (!(ls >> fitted)) fitted = c >= 20 ? 1 : 0;
    if (fitted != 1) continue;
    rows.push_back({l, r, e, c});
  }
  if (rows.empty()) return nullptr;
  return {{"point", point}, {"columns", {"lever", "rate", "rate_error", "count"}}, {"rows", rows}};
}

json velocity_correlation_curve(const fs::path& run_dir, const std::string& point,
                                const json& summary) {
  std::ifstream in(run_dir / "velocity_correlation.tsv");
  if (!in || !summary.is_object() || !summary.contains("observables")) return nullptr;
  const json& obs = summary["observables"];
  if (!obs.contains("lever") || !obs["lever"].is_object()) return nullptr;
  const double lever = obs["lever"].value("mean", 0.0);
  if (!(lever > 0)) return nullptr;
  json rows = json::array();
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("lag", 0) == 0) continue;
    std::istringstream ls(line);
    double lag, c;
    if (!(ls >> lag >> c)) continue;
    rows.push_back({lag, c});
  }
  if (rows.empty()) return nullptr;
  json curve{{"point", point}, {"columns", {"lag_strain", "C"}}, {"rows", rows}, {"lever", lever}};
  const json& ev = obs.value("velocity_decorrelation_strain", json(nullptr));
  curve["decorrelation_strain"] = ev.is_object() ? ev.value("mean", json(nullptr)) : json(nullptr);
  double fraction = std::exp(-1.0);
  if (summary.contains("scene") && summary["scene"].contains("measure")) {
    fraction = summary["scene"]["measure"].value("decorrelation_fraction", fraction);
  }
  curve["decorrelation_fraction"] = fraction;
  return curve;
}

}  // namespace jamscale::verification
