#pragma once
/// \file observable_registry.hpp
/// The observables a scene may ask for (INTERFACE.md § observable names), each declared once:
/// whether it is a value of every sample (a column of timeseries.tsv, block-averaged in
/// summary.json) or a result accumulated over the run (from a correlation function or a
/// histogram, with its own checkpoint section), and the snapshot fields it needs. The runner
/// builds what the requested observables declare, and asks the engine for the union of their
/// fields; the registry refuses an engine that lists an observable whose fields it cannot fill.

#include <string>
#include <vector>

#include "jamscale/sim/engine.hpp"

namespace jamscale::sim {

enum class ObservableKind {
  kPerSample,  ///< a value of each sample (instantaneous_observables), block-averaged
  kRunLevel,   ///< accumulated over the run after the transient, saved in the checkpoint
};

struct ObservableSpec {
  std::string name;
  ObservableKind kind = ObservableKind::kPerSample;
  unsigned needs = 0;  ///< SnapshotField bits
  std::string doc;
  /// A dimensionless number of the state point (𝓙, 𝓘): summary.json repeats its mean under
  /// `dimensionless`.
  bool dimensionless = false;
};

/// A name a scene may give for several observables. `if_supplied` members join only when the
/// engine supplies them (the stress group's dimensionless number); the others must be supplied.
struct ObservableGroup {
  std::string name;
  std::vector<std::string> members;
  std::vector<std::string> if_supplied;
};

const std::vector<ObservableSpec>& observable_specs();
const ObservableSpec* find_observable(const std::string& name);
const std::vector<ObservableGroup>& observable_groups();
/// Observable names, then group names (for "did you mean" hints).
std::vector<std::string> observable_and_group_names();

}  // namespace jamscale::sim
