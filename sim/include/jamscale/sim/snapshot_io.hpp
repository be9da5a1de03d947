#pragma once
/// \file snapshot_io.hpp
/// Extended XYZ snapshots (INTERFACE.md § Scene files): written by the runner every
/// `snapshot_every` of strain, and read back as a scene's `initial` state.
///
/// The cell is the Lees–Edwards cell: Lattice="Lx 0 0  δ Ly 0  0 0 Lz" with δ the image offset
/// (a 2D snapshot carries a dummy Lz and z = 0). Reading needs `pos` and `radius` (or `diameter`)
/// in Properties; `velo` is read when present; other columns are skipped.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// A malformed or unusable snapshot: the message starts with "FILE:LINE:" where it can.
class SnapshotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A state read from a snapshot. `box` has strain 0 and the snapshot's image offset as its offset
/// origin, so a run continues in the same periodic cell and counts its strain from 0.
template <int D>
struct SnapshotState {
  LeesEdwardsBox<D> box;
  VecArray<D> position;
  VecArray<D> velocity;  ///< zeros when the file has no velo column
  std::vector<double> diameter;
  double strain = 0.0;  ///< the Strain= of the comment line (0 when absent): for the record only
};

/// Writes the snapshot text (an atomic write is the caller's).
template <int D>
std::string xyz_text(const Snapshot<D>& s);

/// Reads a snapshot. Throws SnapshotError on a malformed file, a cell that is not a Lees–Edwards
/// cell, a 2D read of a file with z ≠ 0, or a non-positive or non-finite value.
template <int D>
SnapshotState<D> read_xyz(const std::filesystem::path& file);

}  // namespace jamscale::sim
