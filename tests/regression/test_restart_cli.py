#!/usr/bin/python3
"""Long runs that survive (docs/cli.md): SIGKILL leaves a readable H5MD file; --resume from the
last checkpoint gives observables and final state bit-identical to an uninterrupted run (with
the tails histogram's tallies between samples, which change no other observable); SIGTERM
writes a checkpoint and exits 1; bad checkpoints and changed physics are refused with exit 2.

Usage: test_restart_cli.py ENGINE SOURCE_DIR. Prints 'N passed, N failed'.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

engine, source = sys.argv[1], sys.argv[2]
name = os.path.basename(engine)
scene = os.path.join(source, "studies", "scenes", "default.toml")
tmp = tempfile.mkdtemp(prefix=f"gg_restart_{name}_")
check = Checks()
if name == "edmd":
    sets = ["--set", "contact.friction=0.1", "--set", "run.duration=3e7", "--set", "particles.count=4000"]
    every = "1e3"  # simulated seconds (the run spans 1e-6 .. 3e7 s)
else:
    sets = ["--set", "run.duration=0.08", "--set", "particles.count=1000"]
    every = "0.004"



def run(*args, **kw):
    return subprocess.run([engine, "run", *args], capture_output=True, text=True, timeout=600, **kw)


def content(path):
    """Every observable and the last snapshot, as arrays."""
    out = {}
    with h5py.File(path, "r") as f:
        for k, g in f["observables"].items():
            if isinstance(g, h5py.Group):
                out[k] = (g["time"][:], g["value"][:])
        out["position"] = f["particles/all/position/value"][-1]
        out["velocity"] = f["particles/all/velocity/value"][-1]
    return out


def start_and_stop(out, ckpt, sig, extra=()):
    """Starts a run, waits for its first checkpoint, then sends `sig`."""
    p = subprocess.Popen([engine, "run", scene, *sets, *extra, "--output", out, "--checkpoint", ckpt,
                          "--checkpoint-every", every, "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.time() + 300
    while not os.path.exists(ckpt) and p.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    time.sleep(0.05)
    finished_early = p.poll() is not None
    if not finished_early:
        p.send_signal(sig)
    _, err = p.communicate(timeout=300)
    return p.returncode, err, finished_early


# The reference: uninterrupted (with checkpoints, which must not change anything) and without.
ref = os.path.join(tmp, "ref.h5")
r = run(scene, *sets, "--output", ref, "--quiet")
check("reference run", r.returncode == 0, r.stderr)
ref_ck = os.path.join(tmp, "ref_ck.h5")
r = run(scene, *sets, "--output", ref_ck, "--checkpoint-every", every, "--quiet")
check("checkpointing run", r.returncode == 0, r.stderr)
a = content(ref)
b = content(ref_ck)
check("checkpoints change nothing", all(np.array_equal(a[k][0], b[k][0]) and np.array_equal(a[k][1], b[k][1])
                                         if isinstance(a[k], tuple) else np.array_equal(a[k], b[k]) for k in a))

# The tails histogram's tallies between samples (observers.tallies_per_sample) see the state and
# leave the trajectory and the sample intervals (the virial of the pressure) alone: every other
# observable stays bit-identical. Samples at t = 0 and at each of the S - 1 later sample times
# tally once, and each interval 2 more times.
tails = ["--set", "observers.velocity_tails=true", "--set", "observers.tallies_per_sample=3"]
tallied = os.path.join(tmp, "tallied.h5")
r = run(scene, *sets, *tails, "--output", tallied, "--quiet")
check("tallied run", r.returncode == 0, r.stderr)
a_tails = content(tallied)
check("tallies change no other observable",
      all(np.array_equal(a[k][0], a_tails[k][0]) and np.array_equal(a[k][1], a_tails[k][1])
          if isinstance(a[k], tuple) else np.array_equal(a[k], a_tails[k]) for k in a))
samples = len(a["kinetic_energy_translational"][0])
check("tallies between samples", a_tails["tail_tallies"][1][-1] == 3 * (samples - 1) + 1,
      f"{a_tails['tail_tallies'][1][-1]} tallies over {samples} samples")

# SIGKILL: readable file up to the last sample; resume gives the same result bit for bit, tallies
# and the tails histogram included.
out, ckpt = os.path.join(tmp, "killed.h5"), os.path.join(tmp, "killed.ckpt")
code, err, early = start_and_stop(out, ckpt, signal.SIGKILL, tails)
check("killed run was killed", early or code == -signal.SIGKILL, f"rc={code} {err}")
with h5py.File(out, "r") as f:
    t = f["observables/kinetic_energy_translational/time"][:]
    check("killed file readable and monotone", len(t) > 1 and np.all(np.diff(t) > 0), str(t[:5]))
    check("killed file is a prefix of the reference", np.array_equal(t, a["kinetic_energy_translational"][0][:len(t)]))
check("no torn checkpoint", not os.path.exists(ckpt + ".tmp") or os.path.exists(ckpt))
r = run("--resume", ckpt, "--quiet")
check("resume after SIGKILL", r.returncode == 0, r.stderr)
c = content(out)
for k in a_tails:
    same = (np.array_equal(a_tails[k][0], c[k][0]) and np.array_equal(a_tails[k][1], c[k][1])) \
        if isinstance(a_tails[k], tuple) else np.array_equal(a_tails[k], c[k])
    check(f"resumed {k} identical", same)

# SIGTERM: a checkpoint, status 'interrupted', exit 1; resuming finishes identically.
out, ckpt = os.path.join(tmp, "term.h5"), os.path.join(tmp, "term.ckpt")
code, err, early = start_and_stop(out, ckpt, signal.SIGTERM)
if not early:
    check("SIGTERM exit 1", code == 1 and "checkpoint written" in err, f"rc={code} {err}")
    with h5py.File(out, "r") as f:
        check("status interrupted", f["parameters/status"][()].decode().startswith("interrupted"))
r = run("--resume", ckpt, "--quiet")
check("resume after SIGTERM", r.returncode == 0, r.stderr)
c = content(out)
check("SIGTERM resume identical", np.array_equal(a["kinetic_energy_total"][1], c["kinetic_energy_total"][1])
      and np.array_equal(a["position"], c["position"]))

# A resume that follows the printed hint ("continue with: ENGINE run --resume CKPT") writes the summary
# the stopped run was given (the checkpoint keeps its path), and the file stores it too (issue 33).
out, ckpt = os.path.join(tmp, "hint.h5"), os.path.join(tmp, "hint.ckpt")
summary = os.path.join(tmp, "hint.json")
code, err, early = start_and_stop(out, ckpt, signal.SIGTERM, ["--summary", summary])
if not early:
    check("stopped run's summary says interrupted", json.load(open(summary))["status"] == "interrupted")
    hint = [ln for ln in err.splitlines() if "continue with:" in ln]
    check("the hint names the summary", hint and summary in hint[0], err)
r = run("--resume", ckpt, "--quiet")
check("resume as the hint says", r.returncode == 0, r.stderr)
check("the resume rewrote the run's summary", json.load(open(summary))["status"] == "ok", open(summary).read()[:300])
with h5py.File(out, "r") as f:
    stored = f["parameters/summary"][()]
check("the output stores the final summary", json.loads(stored.decode() if isinstance(stored, bytes) else stored)["status"]
      == "ok")

# Uniform shear flow (docs/theory.md 12): a sheared run killed after a checkpoint resumes bit for bit
# (slides, y-crossings, the stress tally and the boundary work in the checkpoint), and a resume with
# another shear rate is refused.
sheared = ["--set", "shear.rate=400", "--set", "contact.restitution=0.9", "--set", "output.sampling=linear",
           "--set", "output.energy_samples=100", "--set", "softdem.dt=6e-8"]
sheared += ["--set", "run.duration=0.05"] if name == "edmd" else ["--set", "run.duration=0.02"]
shear_ref = os.path.join(tmp, "shear_ref.h5")
r = subprocess.run([engine, "run", scene, *sheared, "--output", shear_ref, "--quiet"], capture_output=True, text=True,
                   timeout=600)
check("sheared reference run", r.returncode == 0, r.stderr)
sh_out, sh_ckpt = os.path.join(tmp, "shear_killed.h5"), os.path.join(tmp, "shear_killed.ckpt")
p = subprocess.Popen([engine, "run", scene, *sheared, "--output", sh_out, "--checkpoint", sh_ckpt, "--checkpoint-every", "0.004",
                      "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
deadline = time.time() + 300
while not os.path.exists(sh_ckpt) and p.poll() is None and time.time() < deadline:
    time.sleep(0.002)
time.sleep(0.05)
if p.poll() is None:
    p.send_signal(signal.SIGKILL)
p.communicate(timeout=300)
r = run("--resume", sh_ckpt, "--quiet")
check("sheared resume after SIGKILL", r.returncode == 0, r.stderr)
a_sh, c_sh = content(shear_ref), content(sh_out)
check("sheared resume identical", set(a_sh) == set(c_sh) and all(
    (np.array_equal(a_sh[k][0], c_sh[k][0]) and np.array_equal(a_sh[k][1], c_sh[k][1], equal_nan=True))
    if isinstance(a_sh[k], tuple) else np.array_equal(a_sh[k], c_sh[k]) for k in a_sh),
      str([k for k in a_sh if isinstance(a_sh[k], tuple) and not np.array_equal(a_sh[k][1], c_sh.get(k, (0, 0))[1],
                                                                                 equal_nan=True)]))
r = run(scene, *sheared, "--set", "shear.rate=500", "--resume", sh_ckpt)
check("changed shear rate exit 2", r.returncode == 2 and "shear.rate" in r.stderr, r.stderr)

# Refusals: changed physics, another engine's checkpoint, a corrupt file.
r = run(scene, *sets, "--set", "contact.restitution=0.5", "--resume", ckpt)
check("changed physics exit 2", r.returncode == 2 and "contact.restitution" in r.stderr, r.stderr)
other = os.path.join(tmp, "other.ckpt")
with open(ckpt, "rb") as f:
    data = f.read()
with open(other, "wb") as f:
    f.write(data[: len(data) // 2])
r = run("--resume", other)
check("truncated checkpoint exit 2", r.returncode == 2 and "corrupt" in r.stderr, r.stderr)
with open(other, "wb") as f:
    f.write(b"garbage")
r = run("--resume", other)
check("garbage checkpoint exit 2", r.returncode == 2 and "not a granular-gas checkpoint" in r.stderr, r.stderr)
peer = os.path.join(os.path.dirname(engine), "..", "softdem" if name == "edmd" else "edmd",
                    "softdem" if name == "edmd" else "edmd")
if os.path.exists(peer):
    r = subprocess.run([peer, "run", "--resume", ckpt], capture_output=True, text=True)
    check("other engine's checkpoint exit 2", r.returncode == 2 and "was written by" in r.stderr, r.stderr)
# Extending run.duration is allowed.
longer = "6e7" if name == "edmd" else "0.1"
r = run("--resume", ckpt, "--set", f"run.duration={longer}", "--quiet", "--summary", "-")
try:
    t_end = json.loads(r.stdout)["t_end"]
except (json.JSONDecodeError, KeyError):
    t_end = None
check("extend duration on resume", r.returncode == 0 and t_end == float(longer), f"{r.stderr} t_end={t_end}")
# The extension is sampled as densely as the run before it (log spacing carried on), not by one
# sample at its end: compare samples per decade of time before and after the old horizon.
with h5py.File(out, "r") as f:
    t = f["observables/kinetic_energy_translational/time"][:]
old_end = 3e7 if name == "edmd" else 0.08
before = t[(t > old_end / 10) & (t <= old_end)]
after = t[t > old_end]
per_decade_after = len(after) / np.log10(float(longer) / old_end)
check("extension sampled like the run", len(after) >= 3 and np.all(np.diff(t) > 0)
      and 0.7 * len(before) <= per_decade_after <= 1.5 * len(before) + 1,
      f"{len(before)} samples in the last decade before, {len(after)} after ({per_decade_after:.1f} per decade)")
# A duration that ends before the checkpoint is refused, not run with a wrong t_end.
r = run("--resume", ckpt, "--set", f"run.duration={old_end * 1e-12}", "--quiet")
check("shorter duration on resume refused", r.returncode == 2 and "ends before checkpoint" in r.stderr, r.stderr)

# Mixtures (edmd): SIGKILL and resume continue bit for bit, the per-pair collision counts and the
# species' temperatures included (the engine's renumbering of 4000 spheres is below its threshold;
# tests/unit/test_mixture.cpp covers that).
# Rough mixtures too (spins, each sphere's inertia, temperature_rotational_species).
for label, contact in (("mixture", ""), ("rough mixture", "friction = 0.3\n")):
    if name != "edmd":
        break
    mix = os.path.join(tmp, "mix.toml")
    with open(mix, "w") as fh:
        fh.write("[box]\nsolid_fraction = 0.1\n[contact]\nrestitution = 0.9\n" + contact +
                 "[run]\ncollisions_per_particle = 600\n[output]\nenergy_samples = 200\n"
                 "[[species]]\nname = \"small\"\ncount = 3000\ndiameter = 1e-3\ndensity = 2500\n"
                 "[[species]]\nname = \"large\"\ncount = 1000\ndiameter = 2e-3\ndensity = 2500\n")
    mref = os.path.join(tmp, "mix_ref.h5")
    r = run(mix, "--output", mref, "--quiet", "--overwrite")
    check(f"{label} reference run", r.returncode == 0, r.stderr)
    out, ckpt = os.path.join(tmp, "mix_killed.h5"), os.path.join(tmp, "mix_killed.ckpt")
    for stale in (out, ckpt):
        if os.path.exists(stale):
            os.remove(stale)
    p = subprocess.Popen([engine, "run", mix, "--output", out, "--checkpoint", ckpt, "--checkpoint-every", "1e-3",
                          "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while not os.path.exists(ckpt) and p.poll() is None and time.time() < deadline:
        time.sleep(0.002)
    early = p.poll() is not None
    if not early:
        p.send_signal(signal.SIGKILL)
    p.communicate(timeout=300)
    check(f"{label} run killed after a checkpoint", not early and os.path.exists(ckpt))
    r = run("--resume", ckpt, "--quiet")
    check(f"{label} resume", r.returncode == 0, r.stderr)
    a, c = content(mref), content(out)
    expected = "collisions_species_pairs" in a and (not contact or "temperature_rotational_species" in a)
    check(f"{label} resumed identically", all(
        (np.array_equal(a[k][0], c[k][0]) and np.array_equal(a[k][1], c[k][1])) if isinstance(a[k], tuple)
        else np.array_equal(a[k], c[k]) for k in a) and expected,
          str([k for k in a if not (np.array_equal(a[k][0], c[k][0]) if isinstance(a[k], tuple) else True)]))

check.finish()
