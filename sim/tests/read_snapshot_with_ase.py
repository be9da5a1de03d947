"""Reads one extended-XYZ snapshot with ASE (ase.io.read) and prints what ASE understood as JSON:
the cell (rows are the cell vectors), pbc, positions, symbols and the per-particle arrays ASE kept
(radius, size_class, velo). Used by sim_snapshot_ase_test; exit code 1 with ASE's error on stderr
when ASE refuses the file."""
import json
import sys

import ase
import ase.io

atoms = ase.io.read(sys.argv[1], format="extxyz")
out = {
    "ase_version": ase.__version__,
    "cell": atoms.cell.array.tolist(),
    "pbc": [bool(b) for b in atoms.pbc],
    "positions": atoms.positions.tolist(),
    "symbols": atoms.get_chemical_symbols(),
    "info": {k: v for k, v in atoms.info.items() if isinstance(v, (int, float, str))},
}
for name in ("radius", "size_class", "velo"):
    if name in atoms.arrays:
        out[name] = atoms.arrays[name].tolist()
json.dump(out, sys.stdout)
