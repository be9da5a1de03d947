// The parts of a validated Scene that engines read (in jamscale_sim_core, so that engine
// libraries need no TOML parser); parsing and validation are in scene.cpp.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

namespace {

const KeyValue& lookup(const Scene& s, const std::string& section, const std::string& key) {
  const auto it = s.values.find(section + "." + key);
  if (it == s.values.end()) {
    throw std::out_of_range("scene: engine '" + s.engine + "' has no value for [" + section + "] " + key);
  }
  return it->second;
}

}  // namespace

bool Scene::wants(const std::string& observable) const {
  return std::find(observables.begin(), observables.end(), observable) != observables.end();
}

bool Scene::has(const std::string& section, const std::string& key) const {
  return values.count(section + "." + key) > 0;
}

double Scene::number(const std::string& section, const std::string& key) const {
  return std::get<double>(lookup(*this, section, key));
}

std::int64_t Scene::integer(const std::string& section, const std::string& key) const {
  return std::get<std::int64_t>(lookup(*this, section, key));
}

const std::string& Scene::text(const std::string& section, const std::string& key) const {
  return std::get<std::string>(lookup(*this, section, key));
}

double Scene::resolved_shear_rate(double mean_diameter) const {
  if (shear_rate) return *shear_rate;
  if ((viscous_number || inertial_number) && !pressure) {
    throw std::logic_error("scene: a viscous or inertial number needs the target pressure");
  }
  if (viscous_number) {
    return *viscous_number * *pressure * std::pow(mean_diameter, dimension - 2) / number("model", "drag");
  }
  if (inertial_number) {
    return *inertial_number * std::sqrt(*pressure / number("model", "density")) / mean_diameter;
  }
  throw std::logic_error("scene: no shear_rate, viscous_number or inertial_number");
}

}  // namespace jamscale::sim
