#pragma once
/// \file snapshot_io.hpp
/// Extended XYZ snapshots (INTERFACE.md § Scene files): written by the runner every
/// `snapshot_every` of strain, and read back as a scene's `initial` state.
///
/// What is written (readable by ASE's `ase.io.read` and by OVITO):
///   N
///   Lattice="Lx 0 0  δ Ly 0  0 0 Lz"
///       Properties=species:S:1:pos:R:3:radius:R:1:size_class:I:1[:velo:R:3]
///       Strain=γ Time=t pbc="T T T"                       (all on the one comment line)
///   He x y z r 1 [vx vy vz]
/// The cell is the Lees–Edwards cell, δ the image offset (the tilt of the second cell vector).
/// `species` is H for size class 0 and He for class 1: real element symbols only because ASE
/// accepts nothing else; the size is `radius`. `size_class` is 0 below the midpoint of the smallest
/// and largest diameter and 1 above (bidisperse: small, large). `velo` is written when the snapshot
/// carries velocities. A 2D snapshot has z = 0, a third cell vector (0, 0, 2 d_max) and
/// pbc="T T F": a slab two large diameters thick, not periodic across, so that readers that need
/// a 3D cell (ASE, OVITO) get one.
///
/// Reading needs `pos` and `radius` (or `diameter`) in Properties; `velo` is read when present;
/// other columns (species, size_class) are skipped, so files of earlier builds (species A/B, no
/// size_class, pbc="T T T" also in 2D) still read.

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
/// cell, a pbc that is not periodic along the first D axes, a 2D read of a file with z ≠ 0, or a
/// non-positive or non-finite value.
template <int D>
SnapshotState<D> read_xyz(const std::filesystem::path& file);

}  // namespace jamscale::sim
