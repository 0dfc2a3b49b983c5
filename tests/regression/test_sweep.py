#!/usr/bin/python3
"""The sweep runner (studies/lib/sweep.py): local parallel runs, resume, manifest, Slurm script,
and the MPI task farm with `mpirun -np 2` where mpirun and mpi4py are installed (otherwise that
part is reported as skipped). Usage: test_sweep.py SOURCE_DIR BUILD_DIR. Prints 'N passed, N failed'.
"""
import csv
import glob
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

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
sys.argv = sys.argv[:-1] + ["--out", sys.argv[-1]]
sweep.main(st, __file__, lambda rows, outdir: print("ANALYSED", sum(r.get("status") == "ok" for r in rows)))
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
check("slurm analysis job waits for the array", "--dependency=afterany:" in r.stdout and "--analyse-only" in r.stdout,
      r.stdout)

# Bad arguments: a message and exit 2, no traceback, nothing run.
for args, words in ((["--only", "9999"], "out of range"), (["--jobs", "0"], "at least 1")):
    r = run(args, out)
    check(f"{args} refused", r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr, r.stderr)

# A manifest never degrades to "missing": analysing a folder that has the manifest but not the
# runs (a fresh clone of a study) keeps every row.
bare = os.path.join(tmp, "bare")
os.makedirs(bare)
shutil.copy(os.path.join(out, "manifest.json"), bare)
r = run(["--analyse-only"], bare)
with open(os.path.join(bare, "manifest.csv")) as f:
    rows = list(csv.DictReader(f))
check("manifest kept without runs", r.returncode == 0 and len(rows) == 4 and all(x["status"] == "ok" for x in rows),
      str(rows)[:300] + r.stderr)

# A runner owns its folder: a second runner is refused; a killed runner's engines die with it,
# and the next runner resumes the interrupted points from their checkpoints.
slow = os.path.join(tmp, "slow.py")
with open(slow, "w") as f:
    f.write(f"""import sys
sys.path.insert(0, {os.path.join(source, 'studies', 'lib')!r})
import sweep
pts = [{{"engine": "edmd", "particles.count": 4000, "contact.friction": 0, "run.energy_ratio": 1e-200,
        "initial.seed": s}} for s in range(1, 3)]
st = sweep.Sweep("slow", {os.path.join(source, 'studies', 'scenes', 'default.toml')!r}, pts, sys.argv[-1])
sys.argv = sys.argv[:-1] + ["--out", sys.argv[-1]]
sweep.main(st, __file__, lambda rows, outdir: print("ANALYSED", sum(r.get("status") == "ok" for r in rows)))
""")
busy = os.path.join(tmp, "busy")
first = subprocess.Popen(["/usr/bin/python3", slow, "--jobs", "2", busy], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
deadline = time.time() + 60
while time.time() < deadline and len(glob.glob(os.path.join(busy, "runs", "edmd", "*", "run.h5"))) < 2:
    time.sleep(0.05)
time.sleep(0.5)
r = subprocess.run(["/usr/bin/python3", slow, busy], capture_output=True, text=True, env=env, timeout=60)
check("second runner refused", r.returncode == 2 and "in use by another sweep runner" in r.stderr, r.stderr)


def engines_in(folder):
    ps = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in ps.splitlines() if folder in line and "/edmd " in line]


check("runner's engines running", len(engines_in(busy)) == 2, "\n".join(engines_in(busy)))
first.kill()
first.communicate()
deadline = time.time() + 30
while engines_in(busy) and time.time() < deadline:
    time.sleep(0.1)
check("killed runner leaves no orphan engines", not engines_in(busy), "\n".join(engines_in(busy)))
ckpts = glob.glob(os.path.join(busy, "runs", "edmd", "*", "run.h5.ckpt"))
check("orphaned points wrote checkpoints", len(ckpts) == 2, str(ckpts))
check("no interrupted point counts as done", not glob.glob(os.path.join(busy, "runs", "edmd", "*", "summary.json")))
second = subprocess.Popen(["/usr/bin/python3", slow, "--jobs", "2", busy], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, env=env)
time.sleep(1.0)
second.send_signal(signal.SIGTERM)
_, err = second.communicate(timeout=120)
logs = "".join(open(g).read() for g in glob.glob(os.path.join(busy, "runs", "edmd", "*", "log.txt")))
check("next runner resumes from the checkpoints", "--resume" in logs, logs[-500:])
check("SIGTERM stops the runner and its engines", second.returncode == 1 and not engines_in(busy),
      f"rc={second.returncode} {err}")
# A refusal of the moment is no result (issue 34): a point whose output another process holds (its
# lock) is refused with exit 2, but `check` accepts its scene, so it stays to do, the runner exits 1,
# and the next call runs it; a point whose scene is refused is a result ("refused", done).
import fcntl  # noqa: E402
out = os.path.join(tmp, "transient")
sys.path.insert(0, os.path.join(source, "studies", "lib"))
import sweep as sweep_lib  # noqa: E402
pts = [{"engine": "edmd", "particles.count": 100, "run.duration": 0.005, "initial.seed": s} for s in range(1, 5)]
held = os.path.join(out, "runs", "edmd", sweep_lib.point_id(pts[0]))
os.makedirs(held, exist_ok=True)
lock = open(os.path.join(held, "run.h5.lock"), "w")
fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
r = run(["--jobs", "2"], out)
check("a point refused for the moment is not done", r.returncode == 1 and "ANALYSED 3" in r.stdout
      and not os.path.exists(os.path.join(held, "summary.json")), r.stdout + r.stderr[-800:])
fcntl.flock(lock, fcntl.LOCK_UN)
lock.close()
r = run(["--jobs", "2"], out)
check("the next call runs it", r.returncode == 0 and "ANALYSED 4" in r.stdout and "3 already done" in r.stderr,
      r.stdout + r.stderr[-800:])
bad_study = os.path.join(tmp, "bad_study.py")
with open(bad_study, "w") as f:
    f.write(open(study).read().replace('"initial.seed": s}', '"initial.seed": s, "contact.restitution": 1.5 if s == 1 else 0.9}'))
r = subprocess.run(["/usr/bin/python3", bad_study, "--jobs", "2", os.path.join(tmp, "bad")], capture_output=True, text=True,
                   env=env, timeout=300)
refused = glob.glob(os.path.join(tmp, "bad", "runs", "edmd", "*", "summary.json"))
check("a refused scene is a result", r.returncode == 0 and len(refused) == 4 and "ANALYSED 3" in r.stdout,
      r.stdout + r.stderr[-800:])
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
