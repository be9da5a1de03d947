#include "engines_command.hpp"

#include <iostream>

#include "cli_support.hpp"
#include "jamscale/sim/registry.hpp"
#include "runner.hpp"

namespace jamscale::simapp {

namespace {

std::string dims(const sim::EngineDescriptor& e) {
  std::string s;
  for (int d : e.dimensions) s += (s.empty() ? "" : ",") + std::to_string(d) + "D";
  return s;
}

}  // namespace

int print_engines(const std::string& name, const std::string& format) {
  const auto& registry = sim::engine_registry();
  if (name.empty()) {
    if (format == "json") {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& e : registry.all()) {
        list.push_back({{"name", e.name}, {"dimensions", e.dimensions}, {"summary", e.summary}});
      }
      std::cout << list.dump(2) << '\n';
      return kExitCompleted;
    }
    cli::TextTable t;
    t.header = {"engine", "dimensions", "summary"};
    for (const auto& e : registry.all()) t.rows.push_back({e.name, dims(e), e.summary});
    if (format == "markdown") t.print_markdown(std::cout);
    else t.print_text(std::cout);
    return kExitCompleted;
  }
  const sim::EngineDescriptor* e = registry.find(name);
  if (!e) {
    std::string known;
    for (const auto& n : registry.names()) known += (known.empty() ? "" : ", ") + n;
    std::cerr << "jamscale-sim: error: engines: '" << name << "' is not an engine of this version; known: "
              << known << '\n';
    return kExitBadInput;
  }
  if (format == "json") std::cout << sim::describe_engine_json(*e).dump(2) << '\n';
  else if (format == "markdown") std::cout << sim::describe_engine_markdown(*e);
  else std::cout << sim::describe_engine_text(*e);
  return kExitCompleted;
}

}  // namespace jamscale::simapp
