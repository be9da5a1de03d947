#pragma once
/// \file engine_error.hpp
/// The error an engine stops with (engine.hpp), on its own so that the box (box.hpp) can throw it.

#include <stdexcept>
#include <string>

namespace jamscale::sim {

/// Why an engine stopped: it never drifts past its limits, it throws this.
class EngineError : public std::runtime_error {
 public:
  /// kCollapse: inelastic collapse, collisions per unit time diverging (event-driven engines
  /// without the TC model); the message names the particles and the strain.
  enum class Kind { kUnstable, kOverlap, kJammed, kInvalid, kCollapse };
  EngineError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

}  // namespace jamscale::sim
