#pragma once
/// \file engines_command.hpp
/// `jamscale-sim engines [NAME] [--format text|json|markdown]` (INTERFACE.md § Engines).

#include <string>

namespace jamscale::simapp {

/// Prints the engine list (no name) or one engine's keys; returns the exit code (2 for an
/// unknown name, with the known ones on stderr).
int print_engines(const std::string& name, const std::string& format);

}  // namespace jamscale::simapp
