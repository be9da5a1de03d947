// The engine registry: every engine's keys declared once and documented, the documentation
// generated from the declarations, engine names only in their own folders, and the defects of
// scattered defaults (a default in two places, a rate read from the wrong number) gone.
#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "engines/overdamped_soft/descriptor.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/test_support.hpp"

namespace sim = jamscale::sim;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = JAMSCALE_SOURCE_DIR;

// The lines strictly between the two markers of an engine page ("" if a marker is missing).
std::string between_markers(const std::string& page) {
  const std::string begin = "<!-- keys:begin -->\n", end = "<!-- keys:end -->";
  const auto a = page.find(begin), b = page.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return "";
  return page.substr(a + begin.size(), b - a - begin.size());
}

}  // namespace

BOOST_AUTO_TEST_SUITE(registry)

BOOST_AUTO_TEST_CASE(every_engine_page_shows_the_key_table_its_descriptor_generates) {
  for (const auto& e : sim::engine_registry().all()) {
    const fs::path page = kSource / "docs" / "engines" / (e.name + ".md");
    BOOST_TEST_INFO("page " << page << " (regenerate the table between the markers with "
                            "`jamscale-sim engines " << e.name << " --format markdown`)");
    BOOST_TEST(fs::exists(page));
    const std::string table = between_markers(jamscale::testing::slurp(page));
    BOOST_TEST(table == sim::describe_engine_markdown(e));
  }
}

BOOST_AUTO_TEST_CASE(every_key_of_every_engine_has_a_type_default_range_and_doc) {
  for (const auto& e : sim::engine_registry().all()) {
    const nlohmann::json j = sim::describe_engine_json(e);
    BOOST_TEST(j["name"] == e.name);
    BOOST_TEST(!j["summary"].get<std::string>().empty());
    BOOST_TEST(j["keys"].size() == e.keys.size() + sim::common_keys_for(e).size());
    for (const auto& k : j["keys"]) {
      BOOST_TEST_INFO(e.name << ": " << k.dump());
      for (const char* field : {"key", "type", "default", "range", "doc"}) {
        BOOST_TEST(!k[field].get<std::string>().empty());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(engine_names_are_literals_only_in_their_own_folders) {
  // Outside sim/engines/<name>/ (and tests, which name what they test) code looks engines up.
  std::vector<std::string> offenders;
  for (const char* dir : {"sim/src", "sim/include", "sim/app", "sim/hard_contacts", "sim/minimize",
                          "analysis/src", "analysis/app", "verification/src", "verification/app"}) {
    if (!fs::exists(kSource / dir)) continue;
    for (const auto& f : fs::recursive_directory_iterator(kSource / dir)) {
      if (!f.is_regular_file() || f.path().string().find("/tests/") != std::string::npos) continue;
      const std::string text = jamscale::testing::slurp(f.path());
      for (const auto& e : sim::engine_registry().all()) {
        if (text.find("\"" + e.name + "\"") != std::string::npos) {
          offenders.push_back(fs::relative(f.path(), kSource).string() + ": \"" + e.name + "\"");
        }
      }
    }
  }
  for (const auto& e : sim::engine_registry().all()) {
    std::string folder = e.name;
    std::replace(folder.begin(), folder.end(), '-', '_');
    for (const auto& f : fs::recursive_directory_iterator(kSource / "sim" / "engines")) {
      if (!f.is_regular_file() || f.path().string().find("/tests/") != std::string::npos) continue;
      if (f.path().string().find("/engines/" + folder + "/") != std::string::npos) continue;
      if (jamscale::testing::slurp(f.path()).find("\"" + e.name + "\"") != std::string::npos) {
        offenders.push_back(fs::relative(f.path(), kSource).string() + ": \"" + e.name + "\"");
      }
    }
  }
  for (const auto& o : offenders) BOOST_TEST_MESSAGE("engine name literal: " << o);
  BOOST_TEST(offenders.empty());
}

BOOST_AUTO_TEST_CASE(the_soft_engine_built_in_code_has_the_defaults_of_a_scene) {
  // Its max_overlap default was 0.5 in the engine header and 0.3 in the scene table.
  const auto s = sim::parse_scene(
      "[system]\nparticles = 64\n[model]\nengine = \"overdamped-soft\"\n[drive]\ncontrol = "
      "\"pressure\"\npressure = 1e-3\nviscous_number = 1e-2\nstrain = 1.0\n",
      "soft.toml");
  const sim::OverdampedSoftParams from_scene = sim::overdamped_soft_params(s, 1.2);
  const sim::OverdampedSoftParams in_code{};
  BOOST_TEST(in_code.max_overlap == from_scene.max_overlap);
  BOOST_TEST(in_code.tolerance == from_scene.tolerance);
  BOOST_TEST(in_code.skin == from_scene.skin);
  BOOST_TEST(in_code.stiffness == from_scene.stiffness);
  BOOST_TEST(in_code.drag == from_scene.drag);
  BOOST_TEST(in_code.pressure_relaxation_strain == from_scene.pressure_relaxation_strain);
}

BOOST_AUTO_TEST_CASE(an_inertial_number_gives_the_shear_rate_without_reading_a_viscous_number) {
  // ε̇ = 𝓘 √(p/ρ)/⟨d⟩: 𝓘 = 0.1, p = 4, ρ = 1, ⟨d⟩ = 2 → 0.1. It used to dereference the
  // (absent) viscous number.
  sim::Scene s;
  s.engine = "any";
  s.pressure = 4.0;
  s.inertial_number = 0.1;
  s.values["model.density"] = 1.0;
  BOOST_TEST(s.resolved_shear_rate(2.0) == 0.1, boost::test_tools::tolerance(1e-15));
  s.values["model.drag"] = 2.0;
  s.inertial_number.reset();
  s.viscous_number = 1e-2;  // ε̇ = 𝓙 p ⟨d⟩^{d−2}/ξ = 1e-2 · 4 · 1 / 2 (2D)
  BOOST_TEST(s.resolved_shear_rate(2.0) == 2e-2, boost::test_tools::tolerance(1e-15));
  s.viscous_number.reset();
  BOOST_CHECK_THROW(s.resolved_shear_rate(2.0), std::logic_error);
}

BOOST_AUTO_TEST_CASE(the_engine_list_of_a_scene_error_is_the_registry) {
  try {
    sim::parse_scene("[system]\nparticles = 64\n[model]\nengine = \"overdamped-hadr\"\n[drive]\n"
                     "control = \"volume\"\npacking_fraction = 0.8\nshear_rate = 1e-3\nstrain = 1.0\n",
                     "typo.toml");
    BOOST_FAIL("a misspelt engine was accepted");
  } catch (const sim::SceneError& e) {
    std::string known;
    for (const auto& n : sim::engine_registry().names()) known += (known.empty() ? "" : ", ") + n;
    BOOST_TEST(std::string(e.what()).find("typo.toml") != std::string::npos);
    BOOST_TEST(std::string(e.what()).find("did you mean 'overdamped-hard'?") != std::string::npos);
    BOOST_TEST(std::string(e.what()).find("known: " + known) != std::string::npos);
  }
}

BOOST_AUTO_TEST_SUITE_END()
