#!/usr/bin/env python3
"""The table of scripts/bench-lammps: per case, the median particle-steps per second of jamscale
(`jamscale-sim bench`, column pstep/s) and of LAMMPS (N x steps / "Loop time") over the
alternated runs 1..R, their ratio, the same per CPU second (jamscale: its "# cpu:" line, the
process CPU time of the timed advance; LAMMPS: "Loop time" x its "% CPU use"), which does not
depend on how loaded the machine was, and the physics check of run 0 (both from the same state
over the same strain: mean pressure and shear stress, standard errors from 10 blocks).

usage: bench-lammps-table.py OUT_DIR 2:1000 2:8000 ...
"""
import glob
import math
import os
import re
import statistics
import sys


def jamscale_run(path):
    rate = stress = cpu = None
    with open(path) as f:
        for line in f:
            w = line.split()
            if w and w[0] == "inertial-soft":
                rate = float(w[6])
            m = re.search(r"# cpu: .*: (\S+) particle-steps per CPU second", line)
            if m:
                cpu = float(m.group(1))
            m = re.search(r"pressure ([^\s,]+) \+- ([^\s,]+), shear_stress ([^\s,]+) \+- ([^\s,]+)", line)
            if m:
                stress = tuple(float(x) for x in m.groups())
    return rate, stress, cpu


def block(x, blocks=10):
    mean = sum(x) / len(x)
    per = len(x) // blocks
    if per == 0:
        return mean, float("nan")
    b = [sum(x[k * per:(k + 1) * per]) / per for k in range(blocks)]
    return mean, statistics.stdev(b) / math.sqrt(blocks)


def lammps_run(path):
    rate = cpu = None
    rows = []
    thermo = False
    with open(path) as f:
        for line in f:
            m = re.match(r"Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms", line)
            if m:
                rate = int(m.group(2)) * int(m.group(3)) / float(m.group(1))
                thermo = False
            m = re.match(r"(\S+)% CPU use", line)
            if m and rate:
                cpu = rate / (float(m.group(1)) / 100)
            w = line.split()
            if w[:4] == ["Step", "Time", "v_pressure", "v_shear_stress"]:
                thermo = True
                continue
            if thermo and len(w) == 4:
                try:
                    step, _, p, s = (float(x) for x in w)
                except ValueError:
                    continue
                if step > 0:
                    rows.append((p, s))
    stress = None
    if rows:
        pm, pe = block([r[0] for r in rows])
        sm, se = block([r[1] for r in rows])
        stress = (pm, pe, sm, se)
    return rate, stress, cpu


def main():
    out, cases = sys.argv[1], sys.argv[2:]
    print("| case | jamscale particle-steps/s | LAMMPS particle-steps/s | ratio | "
          "jamscale per CPU s | LAMMPS per CPU s | ratio (CPU) | runs: jamscale; LAMMPS (wall) |")
    print("|---|---|---|---|---|---|---|---|")
    checks = []
    med = lambda x: statistics.median(x) if x else float("nan")
    for c in cases:
        dim, n = c.split(":")
        d = os.path.join(out, f"{dim}d-{n}")
        j = [jamscale_run(p) for p in sorted(glob.glob(os.path.join(d, "jamscale-*.txt")))]
        lm = [lammps_run(p) for p in sorted(glob.glob(os.path.join(d, "lammps-*.log")))]
        timed_j, timed_l = (j[1:] or j), (lm[1:] or lm)
        jr = [r[0] for r in timed_j if r[0]]
        lr = [r[0] for r in timed_l if r[0]]
        jc = [r[2] for r in timed_j if r[2]]
        lc = [r[2] for r in timed_l if r[2]]
        if not jr or not lr:
            print(f"| {dim}D N = {n} | {jr} | {lr} | - | | | | incomplete |")
            continue
        jm, lmed, jcm, lcm = med(jr), med(lr), med(jc), med(lc)
        print(f"| {dim}D N = {n} | {jm:.3g} | {lmed:.3g} | {jm / lmed:.2f} | {jcm:.3g} | "
              f"{lcm:.3g} | {jcm / lcm:.2f} | "
              f"{', '.join(f'{x:.3g}' for x in jr)}; {', '.join(f'{x:.3g}' for x in lr)} |")
        if j and lm and j[0][1] and lm[0][1]:
            checks.append((c, j[0][1], lm[0][1]))
    print()
    print("| case | pressure jamscale | pressure LAMMPS | shear stress jamscale | "
          "shear stress LAMMPS | mu jamscale | mu LAMMPS |")
    print("|---|---|---|---|---|---|---|")
    for c, a, b in checks:
        dim, n = c.split(":")
        print(f"| {dim}D N = {n} | {a[0]:.4g} ± {a[1]:.2g} | {b[0]:.4g} ± {b[1]:.2g} | "
              f"{a[2]:.4g} ± {a[3]:.2g} | {b[2]:.4g} ± {b[3]:.2g} | {a[2] / a[0]:.4f} | "
              f"{b[2] / b[0]:.4f} |")


if __name__ == "__main__":
    main()
