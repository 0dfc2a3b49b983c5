#!/usr/bin/python3
"""The sweep runner (studies/lib/sweep.py): local parallel runs, resume, manifest, Slurm script,
and the MPI task farm with `mpirun -np 2` where mpirun and mpi4py are installed (otherwise that
part is reported as skipped). Usage: test_sweep.py SOURCE_DIR BUILD_DIR. Prints 'N passed, N failed'.
"""
import csv
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

source, build = sys.argv[1], sys.argv[2]
check = Checks()
tmp = tempfile.mkdtemp(prefix="gg_sweep_")
study = os.path.join(tmp, "study.py")
with open(study, "w") as f:
    f.write(f"""import sys
sys.path.insert(0, {os.path.join(source, 'studies', 'lib')!r})
import sweep
pts = [{{"engine": "edmd", "particles.count": 100, "run.duration": 0.005, "initial.seed": s}} for s in range(1, 5)]
st = sweep.Sweep("t", {os.path.join(source, 'studies', 'scenes', 'default.toml')!r}, pts, sys.argv[-1])
sys.argv = sys.argv[:-1]
sweep.main(st, __file__, lambda rows: print("ANALYSED", sum(r.get("status") == "ok" for r in rows)))
""")
env = dict(os.environ, GG_BUILD=build)


def run(args, outdir, launcher=()):
    return subprocess.run([*launcher, "/usr/bin/python3", study, *args, outdir], capture_output=True, text=True,
                          env=env, timeout=300)


out = os.path.join(tmp, "local")
r = run(["--jobs", "2"], out)
check("local sweep", r.returncode == 0 and "ANALYSED 4" in r.stdout, r.stdout + r.stderr)
with open(os.path.join(out, "manifest.csv")) as f:
    rows = list(csv.DictReader(f))
check("manifest rows", len(rows) == 4 and all(x["status"] == "ok" for x in rows), str(rows)[:300])
r = run([], out)
check("resume skips done points", "4 already done" in r.stderr, r.stderr)
r = run(["--slurm"], out)
check("slurm script", "#SBATCH --array=0-3" in r.stdout and "--only $SLURM_ARRAY_TASK_ID" in r.stdout, r.stdout)
mpi_ok = shutil.which("mpirun") and subprocess.run(["/usr/bin/python3", "-c", "import mpi4py"]).returncode == 0
if mpi_ok:
    mpi_env = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    env.update(mpi_env)
    out = os.path.join(tmp, "mpi")
    r = run(["--mpi"], out, ("mpirun", "--oversubscribe", "-np", "2"))
    check("mpi task farm", r.returncode == 0 and "ANALYSED 4" in r.stdout, r.stdout + r.stderr)
else:
    print("skipped: mpirun or mpi4py not installed (apt-get install openmpi-bin python3-mpi4py)")
check.finish()
