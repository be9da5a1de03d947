#pragma once
/// \file scene_problems.hpp
/// For the tests of scene validation (core scenes, the toy engine, each engine's refusals): the
/// problems a scene text is refused with, and whether one of them says what a test expects.

#include <boost/test/unit_test.hpp>
#include <string>
#include <vector>

#include "jamscale/sim/scene.hpp"

namespace jamscale::testing {

/// The problems of a scene text (validated as the file `file`), or {} when it is valid.
inline std::vector<std::string> scene_problems(const std::string& text, const std::string& file = "scene.toml") {
  try {
    jamscale::sim::parse_scene(text, file);
  } catch (const jamscale::sim::SceneError& e) {
    return e.problems();
  }
  return {};
}

/// Whether one of the problems contains `needle`; when none does, the test log lists them.
inline bool mentions(const std::vector<std::string>& problems, const std::string& needle) {
  for (const auto& p : problems) {
    if (p.find(needle) != std::string::npos) return true;
  }
  BOOST_TEST_MESSAGE("problems do not mention '" << needle << "':");
  for (const auto& p : problems) BOOST_TEST_MESSAGE("  " << p);
  return false;
}

}  // namespace jamscale::testing
