#!/usr/bin/python3
"""The Python module granular_gas (docs/python.md): in-process runs give the command line's bits,
errors surface as exceptions with the command line's messages, Ctrl-C stops a run with a
checkpoint and KeyboardInterrupt, and the reader returns the file's data.
Usage: test_python.py BUILD_DIR SOURCE_DIR. Prints 'N passed, N failed'."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

build, source = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(build, "python"))
import granular_gas as gg  # noqa: E402

check = Checks()
work = tempfile.mkdtemp(prefix="gg_python_")
scene = os.path.join(source, "studies", "scenes", "default.toml")
small = {"particles.count": 200, "run.duration": 0.005}


def datasets(path):
    """Every dataset under /observables and /particles, as bytes."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name.split("/")[0] in ("observables", "particles"):
                out[name] = obj[()].tobytes()
        f.visititems(visit)
    return out


# 1. The same scene through the module and through the command line: the same bits.
for engine in gg.ENGINES:
    a, b = os.path.join(work, f"{engine}_py.h5"), os.path.join(work, f"{engine}_cli.h5")
    run = gg.run(scene, engine=engine, set=small, output=a)
    exe = os.path.join(build, engine, engine)
    r = subprocess.run([exe, "run", scene, "--quiet", "--output", b] + [f"--set={k}={v}" for k, v in small.items()],
                       capture_output=True, text=True)
    check(f"{engine}: command line ran", r.returncode == 0, r.stderr)
    da, db = datasets(a), datasets(b)
    check(f"{engine}: module output has the command line's datasets", sorted(da) == sorted(db),
          f"{sorted(set(da) ^ set(db))}")
    diff = [k for k in da if da[k] != db.get(k)]
    check(f"{engine}: module and command line bit-identical ({len(da)} datasets)", not diff, f"{diff[:5]}")
    check(f"{engine}: summary status ok", run.summary["status"] == "ok", str(run.summary.get("message")))
    check(f"{engine}: summary output path", os.path.samefile(run.summary["output"], a), run.summary["output"])
    check(f"{engine}: Run.parameters is a dict (docs/python.md)", isinstance(run.parameters, dict)
          and "scene_resolved" in run.parameters, type(run.parameters).__name__)
    stored = gg.read(a).summary  # the run's summary, stored in its file (issue 33)
    check(f"{engine}: read(path).summary is the run's summary", stored is not None and
          {k: v for k, v in stored.items() if k != "output"} == {k: v for k, v in run.summary.items() if k != "output"},
          str(stored)[:200])
    e = run.observables["kinetic_energy_translational"]
    check(f"{engine}: observable as numpy arrays", isinstance(e.value, np.ndarray) and len(e.time) == len(e.value)
          and e.unit == "J" and e.time[0] == 0.0, repr(e))
    s = run.snapshots
    check(f"{engine}: snapshots", s.position.shape == (2, 200, 3) and s.velocity.shape == (2, 200, 3)
          and s.radius.shape == (200,) and np.all(s.radius == 0.5e-3) and s.box.shape == (2,)
          and np.all(s.position >= 0) and np.all(s.position <= s.box[0]), repr(s))
    check(f"{engine}: parameters", run.parameters["engine"] == engine and "count" in run.parameters["scene_verbatim"]
          and run.status == "ok", str({k: str(v)[:40] for k, v in run.parameters.items()}))

    # The theory helper is the run's own theory: its energies at the sample times are the file's
    # theory series bit for bit, and its collisions to t_end are the summary's.
    th = gg.theory(scene, times=e.time, set=small)
    th_file = run.observables["theory_kinetic_energy_translational"].value
    check(f"{engine}: gg.theory energies are the run's theory series", np.array_equal(th["kinetic_energy_translational"],
                                                                                      th_file), th["name"])
    c_end = gg.theory(scene, times=[run.summary["t_end"]], set=small)["collisions_per_particle"][0]
    check(f"{engine}: gg.theory collisions are the summary's", c_end == run.summary["collisions_per_particle_theory"],
          f"{c_end} {run.summary['collisions_per_particle_theory']}")

# The theory helper for a viscoelastic scene: e(v) rises to 1 as v -> 0, the late law's time scale,
# bad times refused.
ve = gg.theory(scene, times=[0.0, 0.1], speeds=[1e-3, 1.0, 10.0],
               set={"contact.model": "viscoelastic", "contact.friction": 0})
check("gg.theory: viscoelastic e(v) falls with speed", 1 > ve["restitution"][0] > ve["restitution"][1] > ve["restitution"][2] > 0,
      str(ve["restitution"]))
check("gg.theory: tau_viscoelastic", ve["tau_viscoelastic"] > 0 and ve["collisions_per_particle"][0] == 0, str(ve))
# Driven and tail theory values: those the summary and check print (docs/theory.md 10).
dr = gg.theory(scene, set={"contact.friction": 0, "contact.restitution": 0.3, "thermostat.kind": "white_noise"})
check("gg.theory: driven steady state and tail", abs(dr["temperature_steady"] / 1.308e-6 - 1) < 1e-9
      and abs(dr["a2_steady"] - 16 * 0.7 * 0.82 / (241 - 177 * 0.3 + 30 * 0.09 * 0.7)) < 1e-12
      and dr["tail_power"] == 1.5 and abs(dr["tail_coefficient"] - 1.908) < 5e-4, str(dr))
# Sheared scenes (docs/theory.md 12.4): the three theories, in the units the summary uses.
sh = gg.theory(scene, set={"contact.friction": 0, "contact.restitution": 0.9, "shear.rate": 400})["shear"]
g = sh["enskog_grad"]
check("gg.theory: shear theories named", g["theory"] == "Enskog-Grad (theory.md 12.4)"
      and sh["navier_stokes"]["theory"].startswith("Enskog Navier-Stokes") and "Grad" in sh["grad_dilute"]["theory"], str(sh))
check("gg.theory: shear SI from the scaled values", abs(g["temperature"] / (g["temperature_scaled"] * 1.308e-6 * 1e-6 * 400 ** 2) - 1)
      < 1e-12 and abs(g["viscosity"] / (g["viscosity_scaled"] * 1.308e-6 * 400 / 1e-3) - 1) < 1e-12, str(g))
check("gg.theory: no shear theory for rough spheres",
      gg.theory(scene, set={"shear.rate": 400})["shear"] is None and "shear" not in gg.theory(scene))
check("gg.theory: no tail theory for rough spheres", gg.theory(scene)["tail_power"] is None
      and "temperature_steady" not in gg.theory(scene))
try:
    gg.theory(scene, times=[1.0, 0.5])
    check("gg.theory refuses descending times", False)
except gg.ConfigError as err:
    check("gg.theory refuses descending times", "ascending" in str(err), str(err))

# 2. A scene as a dict, and the reader on its own.
out = os.path.join(work, "dict.h5")
run = gg.run({"particles": {"count": 200}, "box": {"solid_fraction": 0.2}, "contact": {"restitution": 0.9},
              "run": {"duration": 0.002}, "output": {"file": out}}, engine="edmd")
check("dict scene runs", run.summary["status"] == "ok" and run.summary["solid_fraction"] == 0.2
      and run.summary["restitution"] == 0.9, str(run.summary)[:300])
again = gg.read(out)
check("read() gives the same observables", np.array_equal(again.observables["collisions"].value,
                                                          run.observables["collisions"].value))
check("scene_toml round trip", gg.check({"particles": {"count": 200}, "run": {"duration": 0.002}})["resolved"]
      .count("count = 200") == 1)
checked = gg.check(scene, engine="softdem", set={"softdem.dt": 4e-7})
check("check(): warnings of the under-resolved step", any("steps" in w for w in checked["warnings"]),
      str(checked["warnings"]))

# 3. Bad input: ConfigError with the command line's message, nothing written.
bad = os.path.join(work, "bad.h5")
for engine in gg.ENGINES:
    try:
        gg.run(scene, engine=engine, set={"contact.restitution": 1.5}, output=bad)
        check(f"{engine}: bad restitution refused", False, "no exception")
    except gg.ConfigError as err:
        r = subprocess.run([os.path.join(build, engine, engine), "run", scene, "--set", "contact.restitution=1.5",
                            "--output", bad], capture_output=True, text=True)
        cli = r.stderr.strip().split(": error: ", 1)[-1]
        check(f"{engine}: ConfigError has the command line's message", str(err) == cli and r.returncode == 2,
              f"{err!s} | {cli}")
        check(f"{engine}: ConfigError is a ValueError", isinstance(err, ValueError))
    check(f"{engine}: nothing written on bad input", not os.path.exists(bad))
try:
    gg.run(scene, set={"particles.cuont": 10})
    check("unknown key refused", False, "no exception")
except gg.ConfigError as err:
    check("unknown key: did you mean", "particles.count" in str(err), str(err))
try:
    gg.run(scene, engine="lammps")
    check("unknown engine refused", False, "no exception")
except gg.ConfigError as err:
    check("unknown engine refused", "edmd" in str(err), str(err))
existing = os.path.join(work, "edmd_py.h5")
try:
    gg.run(scene, set=small, output=existing)
    check("existing output refused", False, "no exception")
except gg.ConfigError as err:
    check("existing output refused without overwrite", "exists" in str(err), str(err))
check("overwrite=True replaces it", gg.run(scene, set=small, output=existing, overwrite=True).status == "ok")

# 4. A physical failure: PhysicsError, the output kept up to it.
collapse = os.path.join(work, "collapse.h5")
try:
    gg.run(scene, set={"contact.restitution": 0.1, "box.solid_fraction": 0.4, "contact.friction": 0,
                       "run.duration": 1.2}, output=collapse)
    check("inelastic collapse raises PhysicsError", False, "no exception")
except gg.PhysicsError as err:
    check("PhysicsError names the failure", "collapse" in str(err), str(err))
    check("PhysicsError carries the run, output readable", err.run.status.startswith("failed")
          and len(err.run.observables["kinetic_energy_translational"]) > 1, err.run.status)

# 5. Python's own SIGINT handler is back after a run.
check("SIGINT handler restored", signal.getsignal(signal.SIGINT) is signal.default_int_handler,
      str(signal.getsignal(signal.SIGINT)))

# 6. Ctrl-C: a run in a child interpreter stops with a checkpoint and KeyboardInterrupt; resume= ends it.
longrun = os.path.join(work, "long.h5")
child = f"""
import sys; sys.path.insert(0, {os.path.join(build, 'python')!r})
import granular_gas as gg
try:
    gg.run({scene!r}, set={{"particles.count": 20000, "contact.friction": 0, "run.duration": 100.0}}, output={longrun!r})
    print("FINISHED")
except KeyboardInterrupt as err:
    print("INTERRUPTED", err.run.summary["t_end"], err.checkpoint)
"""
p = subprocess.Popen(["/usr/bin/python3", "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
deadline = time.time() + 60
while time.time() < deadline and not (os.path.exists(longrun) and os.path.getsize(longrun) > 0):
    time.sleep(0.2)
time.sleep(1.0)
p.send_signal(signal.SIGINT)
so, se = p.communicate(timeout=120)
check("Ctrl-C: KeyboardInterrupt in Python", "INTERRUPTED" in so and p.returncode == 0, so + se[-500:])
check("Ctrl-C: checkpoint written", os.path.exists(longrun + ".ckpt"), str(os.listdir(work)))
if os.path.exists(longrun + ".ckpt") and "INTERRUPTED" in so:
    t_stop = float(so.split("INTERRUPTED", 1)[1].split()[0])
    check("KeyboardInterrupt names the checkpoint", so.strip().endswith(longrun + ".ckpt"), so)
    resumed = gg.run(None, resume=longrun + ".ckpt", set={"run.duration": 1.5 * t_stop})
    check("resume= continues it to its new end", resumed.status == "ok"
          and abs(resumed.summary["t_end"] - 1.5 * t_stop) < 1e-9 * t_stop, f"{resumed.status} {resumed.summary['t_end']}")

# 7. The example script (docs/python.md) keeps working.
ex = os.path.join(work, "example")
r = subprocess.run(["/usr/bin/python3", os.path.join(source, "studies", "python_example.py"), ex], capture_output=True,
                   text=True, timeout=300, env=dict(os.environ, PYTHONPATH=os.path.join(build, "python"), MPLBACKEND="Agg"))
check("studies/python_example.py runs", r.returncode == 0 and os.path.exists(os.path.join(ex, "python_example.png"))
      and r.stdout.count("n = ") == 2, r.stdout + r.stderr[-500:])

# The wrapper's own arguments are checked with their Python names (issue 34).
for kw in ({"threads": -1}, {"threads": 0}, {"checkpoint_every": -1}, {"checkpoint_wall": float("nan")}):
    try:
        gg.run(scene, set=small, output=os.path.join(work, "badarg.h5"), **kw)
        check(f"run({kw}) refused", False)
    except gg.ConfigError as err:
        check(f"run({kw}) refused naming it", list(kw)[0] in str(err), str(err))

# Runs that overlap in threads (issue 34): the handlers are shared, so after both Ctrl-C reaches
# Python again and the next run is not stopped by a stale request. A starts first and ends first,
# B starts while A runs: per-run save and restore left the engine's handler installed here.
import threading  # noqa: E402
results = {}


def one(tag, duration, delay):
    time.sleep(delay)
    results[tag] = gg.run(scene, set={"run.duration": duration, "contact.friction": 0},
                          output=os.path.join(work, f"thread_{tag}.h5"))


threads = [threading.Thread(target=one, args=("a", 0.4, 0.0)), threading.Thread(target=one, args=("b", 3.0, 0.05))]
for t in threads:
    t.start()
for t in threads:
    t.join()
check("overlapping runs in threads both finish", all(results[k].summary["status"] == "ok" for k in "ab"),
      str({k: results[k].summary["status"] for k in results}))
interrupted = False
try:
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.5)
except KeyboardInterrupt:
    interrupted = True
check("Ctrl-C reaches Python after threaded runs", interrupted)
after = gg.run(scene, set=small, output=os.path.join(work, "after_threads.h5"))
check("the next run is not stopped by a stale request", after.summary["status"] == "ok", str(after.summary.get("message")))

shutil.rmtree(work, ignore_errors=True)
check.finish()
