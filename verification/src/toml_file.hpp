#pragma once
// Internal: reads a TOML file, turning a syntax error into a VerificationError with file:line.
#include <filesystem>
#include <string>
#include <toml++/toml.h>

#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

inline toml::table read_toml(const std::filesystem::path& file) {
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw VerificationError(file.string() + ":" + std::to_string(e.source().begin.line) + ": " +
                            std::string(e.description()));
  }
}

}  // namespace jamscale::verification
