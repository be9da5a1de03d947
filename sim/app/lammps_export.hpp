#pragma once
/// \file lammps_export.hpp
/// `jamscale-sim export --to lammps SCENE --out DIR`: an inertial-soft scene as a LAMMPS run
/// (DIR/in.lammps, DIR/data.lammps, DIR/jamscale-export.json) whose dumps `jamscale-analyze
/// lammps DIR` reads back: the scene's initial state (positions, velocities, diameters, masses,
/// the cell), its k, e (one dashpot per pair of atom types, so that every pair has the scene's
/// e), step, shear rate and strain, dumped at the scene's sampling interval. A scene the input
/// cannot express the same way (pressure control, a drag, friction, a Hertz law, more than 8
/// diameters, no shear) is refused with RunError before anything is written.
/// docs/engines/inertial-soft.md § Beyond one machine: LAMMPS.

#include <filesystem>
#include <string>

namespace jamscale::simapp {

/// The file beside in.lammps that tells jamscale-analyze lammps how the run was sampled.
inline constexpr const char* kLammpsExportMeta = "jamscale-export.json";

/// Writes the three files into `out` (created; each file atomically); returns the exit code.
/// Throws RunError for a format other than "lammps" or a scene the input cannot express.
int run_export(const std::string& format, const std::filesystem::path& scene_file,
               const std::filesystem::path& out);

}  // namespace jamscale::simapp
