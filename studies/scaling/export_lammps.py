#!/usr/bin/python3
"""Writes the initial state of a run (frame 0 of an H5MD file) as a LAMMPS data file
(atom_style sphere, SI units), so that LAMMPS and LIGGGHTS start from the same configuration.

Usage: /usr/bin/python3 export_lammps.py RUN.h5 OUT.data
"""
import sys

import h5py
import numpy as np

src, dst = sys.argv[1], sys.argv[2]
with h5py.File(src, "r") as f:
    x = f["particles/all/position/value"][0]
    v = f["particles/all/velocity/value"][0]
    L = f["particles/all/box/edges/value"][0][0]
    r = f["particles/all/radius"][:]
    m = f["particles/all/mass"][:]
n = len(x)
density = m / (4.0 / 3.0 * np.pi * r ** 3)
with open(dst, "w") as out:
    out.write(f"granular-gas initial state from {src}\n\n{n} atoms\n1 atom types\n\n")
    out.write(f"0 {L:.17g} xlo xhi\n0 {L:.17g} ylo yhi\n0 {L:.17g} zlo zhi\n\nAtoms # sphere\n\n")
    for i in range(n):
        out.write(f"{i + 1} 1 {2 * r[i]:.17g} {density[i]:.17g} {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}\n")
    out.write("\nVelocities\n\n")
    for i in range(n):
        out.write(f"{i + 1} {v[i, 0]:.17g} {v[i, 1]:.17g} {v[i, 2]:.17g} 0 0 0\n")
print(dst)
