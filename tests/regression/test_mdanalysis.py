#!/usr/bin/python3
"""MDAnalysis 2.4 (Debian's python3-mdanalysis) opens an engine's H5MD file with its H5MD reader:
frames, times, box and positions right (docs/output.md, "MDAnalysis"); output.mdanalysis = false
leaves the extra group out. Usage: test_mdanalysis.py ENGINE SOURCE_DIR. Prints 'N passed, N failed'."""
import os
import shutil
import subprocess
import sys
import tempfile
import warnings

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

exe, source = sys.argv[1], sys.argv[2]
check = Checks()
try:
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
except ImportError as err:
    check("MDAnalysis importable (apt-get install python3-mdanalysis)", False, str(err))
    check.finish()
work = tempfile.mkdtemp(prefix="gg_mda_")
scene = os.path.join(source, "studies", "scenes", "default.toml")
out = os.path.join(work, "run.h5")
r = subprocess.run([exe, "run", scene, "--quiet", "--output", out, "--set", "particles.count=300", "--set",
                    "run.duration=0.01", "--set", "output.snapshots=3"], capture_output=True, text=True)
check("run", r.returncode == 0, r.stderr)
with h5py.File(out, "r") as f:
    x = f["particles/all/position/value"][()]
    v = f["particles/all/velocity/value"][()]
    t = f["particles/all/position/time"][()]
    L = f["particles/all/box/edges/value"][()]
    author = f["h5md/author"].attrs["name"]
check("author is not a placeholder", author not in (b"granular-gas user", "granular-gas user") and len(author) > 0,
      str(author))
for convert, length, time, speed in ((True, 1e10, 1e12, 1e-2), (False, 1e9, 1.0, 1.0)):
    u = mda.Universe.empty(x.shape[1], trajectory=True)
    u.load_new(out, format="H5MD", convert_units=convert)
    check(f"convert_units={convert}: frames", u.trajectory.n_frames == 3, str(u.trajectory.n_frames))
    for k, ts in enumerate(u.trajectory):
        # MDAnalysis keeps float32 coordinates: agreement to a few parts in 1e7 of the box.
        tol = 1e-6 * L[k][0] * length
        check(f"convert_units={convert} frame {k}: box", ts.dimensions is not None
              and np.allclose(ts.dimensions[:3], L[k] * length, rtol=1e-6) and np.allclose(ts.dimensions[3:], 90),
              str(ts.dimensions))
        check(f"convert_units={convert} frame {k}: positions", np.max(np.abs(ts.positions - x[k] * length)) < tol,
              f"{np.max(np.abs(ts.positions - x[k] * length))} vs {tol}")
        check(f"convert_units={convert} frame {k}: time", abs(ts.time - t[k] * time) <= 1e-9 * max(1.0, t[-1] * time),
              f"{ts.time} vs {t[k] * time}")
        if ts.has_velocities:
            check(f"convert_units={convert} frame {k}: velocities",
                  np.allclose(ts.velocities, v[k] * speed, rtol=1e-5, atol=1e-6 * np.abs(v[k] * speed).max()))
        else:
            check(f"convert_units={convert} frame {k}: velocities read", False)
off = os.path.join(work, "off.h5")
r = subprocess.run([exe, "run", scene, "--quiet", "--output", off, "--set", "particles.count=300", "--set",
                    "run.duration=0.01", "--set", "output.mdanalysis=false"], capture_output=True, text=True)
with h5py.File(off, "r") as f:
    check("output.mdanalysis = false: no extra group", r.returncode == 0 and list(f["particles"]) == ["all"],
          str(list(f["particles"])) + r.stderr)
shutil.rmtree(work, ignore_errors=True)
check.finish()
