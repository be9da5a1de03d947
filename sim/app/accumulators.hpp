#pragma once
/// \file accumulators.hpp
/// The run-level observables (ObservableKind::kRunLevel, observable_registry.hpp) as
/// accumulators the runner drives without knowing which they are: each takes every sample (and
/// uses those after the transient), saves and loads itself as one checkpoint section, writes its
/// tables beside summary.json and gives its summary.json entry. make_accumulator() is the one
/// table from observable name to accumulator.

#include <filesystem>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

template <int D>
class RunAccumulator {
 public:
  virtual ~RunAccumulator() = default;
  /// The observable it gives (its summary.json key and its checkpoint section's name).
  virtual std::string observable() const = 0;
  /// The component name recorded in summary.json.
  virtual std::string component() const = 0;
  /// Every sample, in order; `averaged` after the transient.
  virtual void add(const sim::Snapshot<D>& s, sim::Engine<D>& engine, bool averaged) = 0;
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
  /// Tables written beside summary.json (atomically).
  virtual void write_tables(const std::filesystem::path& dir) const = 0;
  /// The summary.json entry: {mean, error, samples, error_converged, ...}.
  virtual nlohmann::json summary() const = 0;
};

/// The accumulator of a run-level observable; `averaged_samples` is the number of samples after
/// the transient (the accumulators split them into error blocks). Throws std::logic_error for an
/// observable without one.
template <int D>
std::unique_ptr<RunAccumulator<D>> make_accumulator(const std::string& observable, const sim::Scene& scene,
                                                    std::size_t averaged_samples, sim::Engine<D>& engine);

}  // namespace jamscale::simapp
