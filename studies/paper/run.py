#!/usr/bin/python3
"""The seed paper's study, both engines: E(t)/E0 (Fig. 4), n against solid fraction (Fig. 5),
velocity distributions and g(r) (Figs. 1-3), and the same data analysed properly (n_eff against
t/tau, Haff fit against theory, ln E against collisions, shear-mode growth against L/L_c).

Usage: /usr/bin/python3 studies/paper/run.py [--jobs N | --mpi | --slurm | --analyse-only] [--out DIR | --update-reference]
Writes {runs/, manifest.csv, *.png, *.csv, report.md} to out/paper/ (--out DIR), or with --update-reference
to studies/paper/, the committed reference results.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
sys.path.insert(0, HERE)
import sweep  # noqa: E402
from points import points  # noqa: E402

if __name__ == "__main__":
    from analyse import analyse  # noqa: E402

    study = sweep.Sweep("paper", os.path.join(sweep.ROOT, "studies", "scenes", "default.toml"), points(), HERE)
    sweep.main(study, __file__, analyse)
