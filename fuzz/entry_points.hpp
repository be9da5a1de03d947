#pragma once
/// \file entry_points.hpp
/// The readers of outside input, each behind one entry point that takes the bytes of a file: the
/// libFuzzer targets (fuzz/target.cpp, CMake option JAMSCALE_FUZZ, scripts/fuzz) call them, and so
/// does the corpus replay test of the normal build (fuzz/corpus_replay_test.cpp), which feeds every
/// file of tests/corpus/<target>/. An entry point returns normally when the reader accepted the
/// input or refused it with its documented error (SceneError, SnapshotError, AnalysisError, a
/// refused checkpoint's RunError); anything else (another exception, a crash, a hang, a sanitizer
/// report) is a bug of the reader.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace jamscale::simapp {
class CheckpointLoader;
}

namespace jamscale::fuzz {

/// What an entry point did with an input: accepted, or refused with the reader's error.
enum class Outcome { kAccepted, kRefused };

/// A scene file's text through parse_scene (scene.hpp).
Outcome scene(std::string_view bytes);
/// An extended-XYZ snapshot through read_xyz<2> and read_xyz<3> (snapshot_io.hpp).
Outcome xyz(std::string_view bytes);
/// A TSV table through TsvTable::parse (analysis/tsv_table.hpp).
Outcome tsv(std::string_view bytes);
/// Checkpoint bytes through the runner's loader (runner.hpp, CheckpointLoader: one per process and
/// target, set up at the first input) for the scene
/// tests/fuzz/checkpoint-scene.toml (overdamped-soft), twice: as they are, and with every
/// section's checksum recomputed, so that mutations reach the sections' own readers (the engine's
/// state, the series, the accumulators) instead of stopping at the checksum. Each reading that
/// was accepted is then advanced (advance_accepted), as --resume would go on from it. Refused:
/// kRefused even if the second reading accepted.
Outcome checkpoint(std::string_view bytes);
/// The same for the other engines' states: entry_point("checkpoint-<engine>"), each with its
/// scene tests/fuzz/checkpoint-scene-<engine>.toml (the held contacts of overdamped-hard, the
/// contact list of inertial-soft, the lists, cells and event heap of inertial-hard).

/// How far a checkpoint target advances a state its loader accepted: a hundredth of the scene's
/// sample interval (a strain of 1e-4 in the scenes of tests/fuzz): a few steps of the stepping
/// engines' 16 particles; for inertial-hard the events in it and the sample's pass over every
/// particle and listed pair.
inline constexpr double kAdvanceFraction = 0.01;
/// The state the loader last accepted, advanced by kAdvanceFraction of a sample interval
/// (CheckpointLoader::advance); an engine's loud refusal (sim::EngineError) is an outcome, any
/// other exception escapes (a bug of the loader, which accepted a state the engine cannot run).
void advance_accepted(simapp::CheckpointLoader& loader);

/// The entry point of a target name ("scene", "xyz", "tsv", "checkpoint",
/// "checkpoint-overdamped-hard", "checkpoint-inertial-soft", "checkpoint-inertial-hard");
/// nullptr if unknown.
using EntryPoint = Outcome (*)(std::string_view);
EntryPoint entry_point(std::string_view target);
/// The target names, in the order above.
const std::vector<std::string>& targets();
/// The scene a checkpoint target loads its bytes for (empty for the other targets).
std::filesystem::path checkpoint_scene(std::string_view target);

/// One section of a sectioned checkpoint (state_io.hpp): its name, where its checksum and its
/// bytes sit in the file, and the bytes' length.
struct SectionSpan {
  std::string name;
  std::size_t checksum_at = 0, data_at = 0, length = 0;
};
/// The sections of a checkpoint laid out as CheckpointWriter writes them, in file order, as far
/// as the layout holds (empty when the bytes are not a sectioned checkpoint).
std::vector<SectionSpan> checkpoint_sections(const std::string& bytes);
/// `bytes` with every section's checksum of a sectioned checkpoint recomputed; the bytes as they
/// are when they are not laid out as one (state_io.hpp).
std::string with_recomputed_checksums(const std::string& bytes);

}  // namespace jamscale::fuzz
