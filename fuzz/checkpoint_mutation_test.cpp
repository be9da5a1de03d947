// The engines' checkpoint readers against out-of-range counts and indices, systematically: a
// checkpoint of each engine (a jamscale-sim run of its scene in tests/fuzz), then every byte
// offset of its "engine" section overwritten in turn by a few hostile values, the checksums
// recomputed (so that the bytes reach the engine's own reader), and each result read as the fuzz
// target's entry point reads it (one runner set up once, simapp::CheckpointLoader, instead of one
// per input: the setup costs more than the reading). Each must be accepted or refused with the
// reader's own error (RunError): an allocation of a corrupt count (std::length_error,
// std::bad_alloc) or any other exception is a bug of the reader, and so is an index beyond the
// particles read at load (a crash here; a sanitizer report under the asan presets). The fuzzer
// finds such inputs by chance; this tries these values at every offset of the layout in one pass.
// Each state accepted is advanced a few steps (fuzz::advance_accepted), so that an index or an
// array size the loader let through reaches the engine's own loops; a state each of whose values
// is in range but which is inconsistent as a whole is still mostly the fuzzer's to find, and a
// check that only another state exercises (the inertial-hard cell layout, used only in a box at
// least three cells wide) may not be reached by these 16-particle scenes.
#include <unistd.h>

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "entry_points.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/test_support.hpp"
#include "runner.hpp"

namespace fs = std::filesystem;

namespace {

// A finished run's checkpoint of the target's scene (the runner keeps the last one).
std::string checkpoint_of(const std::string& target) {
  const fs::path out = fs::temp_directory_path() /
                       ("jamscale-mutation-" + target + "-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string("'") + JAMSCALE_SIM_EXE + "' run '" +
                          jamscale::fuzz::checkpoint_scene(target).string() + "' --out '" +
                          out.string() + "' --quiet";
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, cmd);
  const std::string bytes = jamscale::testing::slurp(out / "checkpoint");
  fs::remove_all(out);
  return bytes;
}

struct Tally {
  std::size_t inputs = 0, refused = 0;
};

// Overwrites `width` bytes at every offset of the engine section with `value` (little endian, as
// the checkpoint is written) and loads the result.
Tally mutate_engine_section(const std::string& target, jamscale::simapp::CheckpointLoader& loader,
                            const std::string& bytes, std::uint64_t value, std::size_t width) {
  Tally t;
  const auto sections = jamscale::fuzz::checkpoint_sections(bytes);
  const auto engine = std::find_if(sections.begin(), sections.end(),
                                   [](const auto& s) { return s.name == "engine"; });
  BOOST_REQUIRE_MESSAGE(engine != sections.end(),
                        target << ": no engine section in the checkpoint");
  for (std::size_t at = engine->data_at; at + width <= engine->data_at + engine->length; ++at) {
    std::string b = bytes;
    std::memcpy(b.data() + at, &value, width);
    ++t.inputs;
    try {
      loader.load(jamscale::fuzz::with_recomputed_checksums(b));
    } catch (const jamscale::simapp::RunError&) {
      ++t.refused;
      continue;
    } catch (const std::exception& e) {
      BOOST_ERROR(target << ": " << width << " bytes of " << value << " at offset "
                         << (at - engine->data_at)
                         << " of the engine section: not the reader's own error: " << e.what());
      return t;  // one report per value is enough to find the reader
    }
    try {  // what was accepted must run on (or be refused by the engine: EngineError)
      jamscale::fuzz::advance_accepted(loader);
    } catch (const std::exception& e) {
      BOOST_ERROR(target << ": " << width << " bytes of " << value << " at offset "
                         << (at - engine->data_at)
                         << " of the engine section: accepted, then advancing it threw: "
                         << e.what());
      return t;
    }
  }
  return t;
}

// The checkpoint with its configuration's positions one fewer (`more` false) or one more than
// the scene's particles, the rest as written: the engine section laid out as write_configuration
// writes it (tag, int dimension, u64 count, the positions), its length and every checksum
// recomputed. Each of the engine's own arrays keeps the scene's N.
std::string with_positions_changed(const std::string& bytes, bool more) {
  const auto sections = jamscale::fuzz::checkpoint_sections(bytes);
  const auto engine = std::find_if(sections.begin(), sections.end(),
                                   [](const auto& s) { return s.name == "engine"; });
  BOOST_REQUIRE(engine != sections.end());
  std::uint64_t tag_length = 0, count = 0, section_length = 0;
  std::int32_t dimension = 0;
  std::memcpy(&tag_length, bytes.data() + engine->data_at, 8);
  const std::size_t dimension_at = engine->data_at + 8 + tag_length, count_at = dimension_at + 4;
  std::memcpy(&dimension, bytes.data() + dimension_at, 4);
  std::memcpy(&count, bytes.data() + count_at, 8);
  BOOST_REQUIRE(dimension == 2 || dimension == 3);
  BOOST_REQUIRE(count > 1);
  const std::size_t position_bytes = 8 * std::size_t(dimension);
  const std::size_t last_at = count_at + 8 + (count - 1) * position_bytes;
  std::string b = bytes;
  if (more) {
    b.insert(last_at + position_bytes, bytes.substr(last_at, position_bytes));  // the last twice
  } else {
    b.erase(last_at, position_bytes);
  }
  count = more ? count + 1 : count - 1;
  std::memcpy(b.data() + count_at, &count, 8);
  std::memcpy(&section_length, b.data() + engine->checksum_at - 8, 8);
  BOOST_REQUIRE(section_length ==
                engine->length);  // the layout as read: the length before the checksum
  section_length = more ? section_length + position_bytes : section_length - position_bytes;
  std::memcpy(b.data() + engine->checksum_at - 8, &section_length, 8);
  return jamscale::fuzz::with_recomputed_checksums(b);
}

// For each engine's checkpoint target: a checkpoint of its scene, and a loader of that scene that
// accepted it unmodified (what the test does next starts from a valid state).
template <class F>
void for_each_engine(F f) {
  for (const std::string target : {"checkpoint", "checkpoint-overdamped-hard",
                                   "checkpoint-inertial-soft", "checkpoint-inertial-hard"}) {
    BOOST_TEST_CONTEXT(target) {
      const std::string bytes = checkpoint_of(target);
      jamscale::simapp::RunOptions options;
      options.allow_other_build = true;
      jamscale::simapp::CheckpointLoader loader(
          jamscale::sim::load_scene(jamscale::fuzz::checkpoint_scene(target)), options);
      try {
        loader.load(bytes);
        // The advance runs on the valid state without the engine's refusal that advance_accepted
        // lets pass: the mutated states' advances are not all refusals.
        loader.advance(jamscale::fuzz::kAdvanceFraction);
      } catch (const std::exception& e) {
        BOOST_FAIL(target << ": the unmodified checkpoint is refused or does not run: "
                          << e.what());
      }
      f(target, bytes, loader);
    }
  }
}

}  // namespace

// A checkpoint whose positions are of another count than the scene's particles (the diameters,
// velocities and every other array of the scene's count) is refused, not read into arrays of two
// sizes (review r9: inertial-soft took N from the positions, inertial-hard and overdamped-soft
// did not compare them; --resume would have indexed past the shorter ones).
BOOST_AUTO_TEST_CASE(every_engine_refuses_positions_of_another_count_than_the_scene) {
  for_each_engine([](const std::string& target, const std::string& bytes,
                     jamscale::simapp::CheckpointLoader& loader) {
    for (const bool more : {false, true}) {  // the scenes of tests/fuzz hold 16 particles
      const std::string expected =
          std::string("positions of ") + (more ? "17" : "15") + " particles, the scene has 16";
      try {
        loader.load(with_positions_changed(bytes, more));
        BOOST_ERROR(target << ": positions of " << (more ? "17" : "15") << " accepted");
      } catch (const jamscale::simapp::RunError& e) {
        BOOST_TEST(std::string(e.what()).find(expected) != std::string::npos, e.what());
      }
    }
  });
}

BOOST_AUTO_TEST_CASE(every_engine_refuses_out_of_range_counts_and_indices_in_its_state) {
  for_each_engine([](const std::string& target, const std::string& bytes,
                     jamscale::simapp::CheckpointLoader& loader) {
    // A count of 2^40 items (more than any file holds), 2^32 + 1 (past a 32-bit index), a
    // 32-bit index of 1e6 (past the 16 particles) and of 2^32 - 1 (the largest).
    for (const auto& [value, width] : {std::pair<std::uint64_t, std::size_t>{1ull << 40, 8},
                                       {(1ull << 32) + 1, 8},
                                       {1000000, 4},
                                       {0xffffffffull, 4}}) {
      const Tally t = mutate_engine_section(target, loader, bytes, value, width);
      // Some offsets hold doubles, where any value may be a legal state, but a count or an
      // index is at some offset of every engine's state: some inputs must be refused.
      BOOST_TEST(t.refused > 0u,
                 target << ": " << t.inputs << " inputs with " << value << ", none refused");
    }
  });
}
