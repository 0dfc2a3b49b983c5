#!/usr/bin/python3
"""The same scene driven by edmd and softdem: identical sample times and observable layout, the
same initial state, and cooling curves that agree where the soft contacts are short (t_c w_E ~ 5e-3).

Usage: test_engines.py EDMD SOFTDEM SOURCE_DIR. Prints 'N passed, N failed'.
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

edmd, softdem, source = sys.argv[1:4]
scene = os.path.join(source, "studies", "scenes", "default.toml")
tmp = tempfile.mkdtemp(prefix="gg_engines_")
check = Checks()



files = {}
for exe in (edmd, softdem):
    out = os.path.join(tmp, os.path.basename(exe) + ".h5")
    r = subprocess.run([exe, "run", scene, "--set", "run.duration=0.02", "--set", "particles.count=400",
                        "--set", "softdem.dt=1e-7", "--output", out, "--quiet"], capture_output=True, text=True)
    check(f"{exe} exit 0", r.returncode == 0, r.stderr)
    files[exe] = out

with h5py.File(files[edmd], "r") as a, h5py.File(files[softdem], "r") as b:
    check("same observables", sorted(a["observables"].keys()) == sorted(b["observables"].keys()),
          f"{sorted(a['observables'].keys())} vs {sorted(b['observables'].keys())}")
    for name in a["observables"]:
        if isinstance(a["observables"][name], h5py.Group):
            ta, tb = a[f"observables/{name}/time"][:], b[f"observables/{name}/time"][:]
            check(f"{name} same times", ta.shape == tb.shape and np.array_equal(ta, tb), f"{ta[:3]} {tb[:3]}")
            check(f"{name} same shape", a[f"observables/{name}/value"].shape == b[f"observables/{name}/value"].shape)
    pa, pb = a["particles/all/position/value"][0], b["particles/all/position/value"][0]
    check("same initial positions", np.array_equal(pa, pb))
    ea = a["observables/kinetic_energy_translational/value"][:]
    eb = b["observables/kinetic_energy_translational/value"][:]
    # Both engines see the same physics to O(t_c w_E) ~ 0.5 %; a 400-sphere run's own
    # fluctuations of E are ~ sqrt(2/(3N)) = 4 %, but the trajectories only separate after a few
    # collisions per particle, so at the end (about 12 collisions per particle) we allow 10 %.
    check("energies agree", abs(eb[-1] / ea[-1] - 1) < 0.10, f"{eb[-1] / ea[-1]}")

# The one-page plot of a run (studies/plot_run.py) renders from either engine's file.
for exe in (edmd, softdem):
    png = files[exe][:-3] + ".png"
    r = subprocess.run(["/usr/bin/python3", os.path.join(source, "studies", "plot_run.py"), files[exe], png],
                       capture_output=True, text=True)
    check(f"plot_run.py on {os.path.basename(exe)}", r.returncode == 0 and os.path.getsize(png) > 10000, r.stderr)

check.finish()
