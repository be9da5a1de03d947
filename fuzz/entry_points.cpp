#include "entry_points.hpp"

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/tsv_table.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/sim/snapshot_io.hpp"
#include "jamscale/sim/state_io.hpp"
#include "runner.hpp"

#ifndef JAMSCALE_FUZZ_SCENE_DIR
#error "JAMSCALE_FUZZ_SCENE_DIR: the path of tests/fuzz (the checkpoint targets' scenes)"
#endif

namespace jamscale::fuzz {
namespace fs = std::filesystem;

Outcome scene(std::string_view bytes) {
  try {
    (void)sim::parse_scene(std::string(bytes), "fuzz.toml");
    return Outcome::kAccepted;
  } catch (const sim::SceneError&) {
    return Outcome::kRefused;
  }
}

namespace {

// read_xyz reads a file: the bytes go to one per process, rewritten for every input.
const fs::path& xyz_file() {
  static const fs::path p =
      fs::temp_directory_path() / ("jamscale-fuzz-" + std::to_string(::getpid()) + ".xyz");
  return p;
}

template <int D>
Outcome xyz_in(const fs::path& file) {
  try {
    (void)sim::read_xyz<D>(file);
    return Outcome::kAccepted;
  } catch (const sim::SnapshotError&) {
    return Outcome::kRefused;
  }
}

}  // namespace

Outcome xyz(std::string_view bytes) {
  {
    std::ofstream out(xyz_file(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const Outcome two = xyz_in<2>(xyz_file());
  const Outcome three = xyz_in<3>(xyz_file());
  return two == Outcome::kAccepted || three == Outcome::kAccepted ? Outcome::kAccepted
                                                                  : Outcome::kRefused;
}

Outcome tsv(std::string_view bytes) {
  std::istringstream in{std::string(bytes)};
  try {
    (void)analysis::TsvTable::parse(in, "fuzz.tsv");
    return Outcome::kAccepted;
  } catch (const analysis::AnalysisError&) {
    return Outcome::kRefused;
  }
}

std::vector<SectionSpan> checkpoint_sections(const std::string& bytes) {
  // The layout of CheckpointWriter: tag(magic), u32 format, then per section tag(name), u32
  // version, u64 length, u64 checksum, bytes; a tag is a u64 length and its characters.
  std::vector<SectionSpan> out;
  std::size_t at = 0;
  auto u64 = [&](std::uint64_t& x) {
    if (at + 8 > bytes.size()) return false;
    std::memcpy(&x, bytes.data() + at, 8);
    at += 8;
    return true;
  };
  std::uint64_t n = 0;
  if (!u64(n) || n > 256 || at + n + 4 > bytes.size()) return out;
  at += n + 4;
  for (;;) {
    if (!u64(n) || n > 256 || at + n > bytes.size()) return out;
    SectionSpan s;
    s.name = bytes.substr(at, n);
    at += n;
    if (s.name == "end") return out;
    at += 4;
    std::uint64_t length = 0, checksum = 0;
    if (!u64(length)) return out;
    s.checksum_at = at;
    if (!u64(checksum) || length > bytes.size() - at) return out;
    s.data_at = at;
    s.length = length;
    out.push_back(s);
    at += length;
  }
}

std::string with_recomputed_checksums(const std::string& bytes) {
  std::string out = bytes;
  for (const SectionSpan& s : checkpoint_sections(bytes)) {
    const std::uint64_t checksum = sim::fnv1a64(out.substr(s.data_at, s.length));
    std::memcpy(out.data() + s.checksum_at, &checksum, 8);
  }
  return out;
}

void advance_accepted(simapp::CheckpointLoader& loader) {
  try {
    loader.advance(kAdvanceFraction);
  } catch (const sim::EngineError&) {
    // The engine refused the state it was given loudly (a jammed, overlapping or unstable state).
  }
}

namespace {

// The bytes, as they are and with their sections' checksums recomputed, through the loader of a
// run of the target's scene. The loader (its runner, its initial state) is set up once per process
// and target: set up per input, checkpoint-overdamped-hard ran 36 executions/s (nice 19 on a
// loaded machine), with one loader 4975/s (a free core). Every load reads every field anew
// (runner.hpp), so a finding replays alone from a fresh process (`fuzz_<target> FILE`); one that
// needed the state a refused load left behind would not, and would itself show a field that a
// load does not read anew. fuzz_corpus_replay_test replays the corpus through one loader too.
Outcome checkpoint_for(simapp::CheckpointLoader& loader, std::string_view bytes) {
  const std::string raw(bytes);
  Outcome outcome = Outcome::kAccepted;
  for (const std::string& b : {raw, with_recomputed_checksums(raw)}) {
    try {
      loader.load(b);
    } catch (const simapp::RunError&) {
      outcome = Outcome::kRefused;
      continue;
    }
    advance_accepted(loader);
  }
  return outcome;
}

simapp::RunOptions seed_options() {
  // The seeds come from the release build's jamscale-sim: another build than this one.
  simapp::RunOptions options;
  options.allow_other_build = true;
  return options;
}

// The checkpoint target named `Target`: its scene read and its loader set up once per process.
template <const char* Target>
Outcome checkpoint_target(std::string_view bytes) {
  static const sim::Scene s = sim::load_scene(checkpoint_scene(Target));
  static simapp::CheckpointLoader loader(s, seed_options());
  return checkpoint_for(loader, bytes);
}
constexpr char kCheckpoint[] = "checkpoint";
constexpr char kOverdampedHard[] = "checkpoint-overdamped-hard";
constexpr char kInertialSoft[] = "checkpoint-inertial-soft";
constexpr char kInertialHard[] = "checkpoint-inertial-hard";

}  // namespace

Outcome checkpoint(std::string_view bytes) {
  return checkpoint_target<kCheckpoint>(bytes);
}

fs::path checkpoint_scene(std::string_view target) {
  const fs::path dir = JAMSCALE_FUZZ_SCENE_DIR;
  if (target == "checkpoint") return dir / "checkpoint-scene.toml";
  if (target.substr(0, 11) == "checkpoint-") {
    return dir / ("checkpoint-scene-" + std::string(target.substr(11)) + ".toml");
  }
  return {};
}

EntryPoint entry_point(std::string_view target) {
  if (target == "scene") return &scene;
  if (target == "xyz") return &xyz;
  if (target == "tsv") return &tsv;
  if (target == "checkpoint") return &checkpoint;
  if (target == kOverdampedHard) return &checkpoint_target<kOverdampedHard>;
  if (target == kInertialSoft) return &checkpoint_target<kInertialSoft>;
  if (target == kInertialHard) return &checkpoint_target<kInertialHard>;
  return nullptr;
}

const std::vector<std::string>& targets() {
  static const std::vector<std::string> t{"scene",
                                          "xyz",
                                          "tsv",
                                          "checkpoint",
                                          "checkpoint-overdamped-hard",
                                          "checkpoint-inertial-soft",
                                          "checkpoint-inertial-hard"};
  return t;
}

}  // namespace jamscale::fuzz
