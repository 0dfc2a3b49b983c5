#!/usr/bin/python3
"""No hang, no destroyed file (docs/cli.md, "Files"): one test per class of the robustness issue.

- a second run on a live output is refused and leaves the first's file readable and resumable;
- an existing output is never replaced without --overwrite, and a failed start (bad key, an
  unplaceable solid fraction) leaves it byte for byte as it was;
- two roles (output, summary, checkpoint, scene) on one path, or a directory as the scene: exit 2;
- --resume onto another run's output (an unrelated file, or one replaced since the checkpoint)
  and a crafted checkpoint with a valid CRC are refused, touching nothing;
- a full disk (a small tmpfs, or a file-size limit where no tmpfs can be mounted) ends the run
  with exit 1, a readable output and no success claimed; a summary on /dev/full: exit 1;
- a collision-count run too deep for double precision is refused within seconds;
- --checkpoint-every 1e-300 finishes and honours SIGTERM; SIGTERM while the initial state is
  built stops the run with exit 1 and writes nothing.

Usage: test_robustness.py ENGINE SOURCE_DIR. Prints 'N passed, N failed'.
"""
import hashlib
import json
import os
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

engine, source = sys.argv[1], sys.argv[2]
name = os.path.basename(engine)
scene = os.path.join(source, "studies", "scenes", "default.toml")
tmp = tempfile.mkdtemp(prefix=f"gg_robust_{name}_")
check = Checks()
short = ["--set", "particles.count=300", "--set", "run.duration=0.02", "--quiet"]
if name == "edmd":  # minutes of work unless stopped
    long_run = ["--set", "particles.count=4000", "--set", "contact.friction=0", "--set", "run.energy_ratio=1e-250"]
else:
    long_run = ["--set", "particles.count=4000", "--set", "run.duration=100"]


def run(*args, timeout=300, **kw):
    return subprocess.run([engine, "run", *args], capture_output=True, text=True, timeout=timeout, **kw)


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def readable(path):
    """Opens with h5py; every energy series has one length and increasing times."""
    try:
        with h5py.File(path, "r") as f:
            t = f["observables/kinetic_energy_translational/time"][:]
            e = f["observables/kinetic_energy_total/value"][:]
            return len(t) > 0 and len(t) == len(e) and bool(np.all(np.diff(t) > 0))
    except (OSError, KeyError):
        return False


def start_long(out, *extra):
    p = subprocess.Popen([engine, "run", scene, *long_run, "--output", out, "--quiet", *extra],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        if os.path.exists(out + ".lock") and os.path.exists(out) and os.path.getsize(out) > 0:
            break
        time.sleep(0.01)
    time.sleep(0.3)
    return p


# 1. A second run on a live output is refused; the first's file survives and resumes.
live = os.path.join(tmp, "live.h5")
p = start_long(live)
check("long run started", p.poll() is None, p.stderr.read() if p.poll() is not None else "")
for extra in ([], ["--overwrite"]):
    r = run(scene, *short, "--output", live, *extra)
    check(f"second run {extra} refused", r.returncode == 2 and "in use by another run" in r.stderr, r.stderr)
check("first run still going", p.poll() is None)
p.send_signal(signal.SIGTERM)
_, err = p.communicate(timeout=120)
check("first run interrupted cleanly", p.returncode == 1 and "checkpoint written" in err, f"rc={p.returncode} {err}")
check("first run's output readable", readable(live))
check("lock released", not os.path.exists(live + ".lock"))
live_summary = os.path.join(tmp, "live.json")
with open(live_summary, "w") as fh:
    fh.write("{}\n")  # the summary of the run being continued: a resume may rewrite it
p = subprocess.Popen([engine, "run", "--resume", live + ".ckpt", "--quiet", "--summary", live_summary],
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(1.0)
p.send_signal(signal.SIGTERM)
_, err = p.communicate(timeout=120)
check("first run resumes", p.returncode in (0, 1) and "error:" not in err, f"rc={p.returncode} {err}")
with open(live_summary) as fh:
    check("a resume rewrites its summary", json.load(fh).get("status") in ("ok", "interrupted"))
check("resumed output readable", readable(live))

# 2. An existing output is refused without --overwrite and kept byte for byte.
out = os.path.join(tmp, "done.h5")
summ = os.path.join(tmp, "done.json")
r = run(scene, *short, "--output", out, "--summary", summ)
check("first run", r.returncode == 0, r.stderr)
before, before_summary = digest(out), digest(summ)
r = run(scene, *short, "--output", out)
check("existing output refused", r.returncode == 2 and "exists" in r.stderr and "--overwrite" in r.stderr, r.stderr)
check("existing output untouched", digest(out) == before)
r = run(scene, *short, "--output", os.path.join(tmp, "other.h5"), "--summary", summ)
check("existing summary refused", r.returncode == 2 and "--summary" in r.stderr, r.stderr)
check("refused run wrote no output", not os.path.exists(os.path.join(tmp, "other.h5")))
check("existing summary untouched", digest(summ) == before_summary)
# A failed start, even with --overwrite, leaves the old output as it was.
# (600 spheres at 0.6: accepted by validation, the placement's growth then fails after ~1 s.)
for bad in (["--set", "contact.restitution=2"], ["--set", "box.solid_fraction=0.7", "--set", "particles.count=1000"],
            ["--set", "box.solid_fraction=0.6", "--set", "particles.count=600"]):
    r = run(scene, *short, *bad, "--output", out, "--overwrite", timeout=600)
    check(f"failed start {bad[1:]} exit 2", r.returncode == 2, f"rc={r.returncode} {r.stderr}")
    check(f"failed start {bad[1:]} kept the output", digest(out) == before)
r = run(scene, *short, "--set", "initial.seed=2", "--output", out, "--overwrite", "--summary", summ)
check("--overwrite replaces", r.returncode == 0 and digest(out) != before and readable(out), r.stderr)

# 3. Two roles on one path; a directory as the scene.
copy = os.path.join(tmp, "scene.toml")
shutil.copy(scene, copy)
scene_digest = digest(copy)
cases = {
    "summary = output": ["--output", out, "--summary", out],
    "checkpoint = output": ["--output", os.path.join(tmp, "n1.h5"), "--checkpoint", os.path.join(tmp, "n1.h5")],
    "output = scene": ["--output", copy, "--overwrite"],
    "summary = scene": ["--output", os.path.join(tmp, "n2.h5"), "--summary", copy, "--overwrite"],
}
after = digest(out)
for label, args in cases.items():
    scene_arg = copy if "scene" in label else scene
    r = run(scene_arg, *short, *args)
    check(f"{label} refused", r.returncode == 2 and "same file" in r.stderr, r.stderr)
check("no role overwrote another", digest(out) == after and digest(copy) == scene_digest)
check("refused runs created nothing", not os.path.exists(os.path.join(tmp, "n1.h5"))
      and not os.path.exists(os.path.join(tmp, "n2.h5")))
r = run(tmp, *short, "--output", os.path.join(tmp, "n3.h5"))
check("directory as scene refused", r.returncode == 2 and "is a directory" in r.stderr, r.stderr)

# 4. --resume onto an output that is not the checkpoint's.
def checkpointed(out, ck):
    """A long run stopped by SIGTERM once it has written a checkpoint."""
    p = start_long(out, "--checkpoint", ck, "--checkpoint-wall", "0.2")
    deadline = time.time() + 60
    while not os.path.exists(ck) and time.time() < deadline and p.poll() is None:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    return os.path.exists(ck)


a_out, a_ck = os.path.join(tmp, "a.h5"), os.path.join(tmp, "a.ckpt")
check("checkpoint for resume tests", checkpointed(a_out, a_ck))
unrelated = os.path.join(tmp, "done.h5")
d = digest(unrelated)
r = run("--resume", a_ck, "--output", unrelated, "--quiet")
check("resume onto an unrelated output refused", r.returncode == 2 and "not the output of checkpoint" in r.stderr,
      r.stderr)
check("unrelated output untouched", digest(unrelated) == d)
r = run(scene, *short, "--output", a_out, "--overwrite", "--checkpoint", os.path.join(tmp, "b.ckpt"))
check("output replaced since the checkpoint", r.returncode == 0, r.stderr)
d = digest(a_out)
r = run("--resume", a_ck, "--quiet")
check("resume onto a replaced output refused", r.returncode == 2 and "belongs to run" in r.stderr, r.stderr)
check("replaced output untouched", digest(a_out) == d)


# A crafted checkpoint: one id out of range, CRC recomputed (zlib's CRC-32 is the format's).
def records(path):
    data = open(path, "rb").read()
    pos, out = 8, []
    while pos < len(data) - 4:
        (n,) = struct.unpack_from("<I", data, pos)
        key = data[pos + 4:pos + 4 + n].decode()
        (size,) = struct.unpack_from("<Q", data, pos + 4 + n)
        start = pos + 12 + n
        out.append([key, bytearray(data[start:start + size])])
        pos = start + size
    return out


def write_records(recs, path):
    body = b"GGCKPT01" + b"".join(struct.pack("<I", len(k)) + k.encode() + struct.pack("<Q", len(v)) + bytes(v)
                                  for k, v in recs)
    with open(path, "wb") as f:
        f.write(body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF))


b_out, b_ck = os.path.join(tmp, "c.h5"), os.path.join(tmp, "c.ckpt")
check("checkpoint to craft from", checkpointed(b_out, b_ck))
recs = records(b_ck)
for rec in recs:
    if rec[0] == f"{name}.id":
        struct.pack_into("<i", rec[1], 0, 1 << 30)
crafted = os.path.join(tmp, "crafted.ckpt")
write_records(recs, crafted)
d = digest(b_out)
r = run("--resume", crafted, "--output", b_out, "--checkpoint", os.path.join(tmp, "c2.ckpt"), "--quiet")
check("crafted checkpoint refused", r.returncode == 2 and "corrupt" in r.stderr and "permutation" in r.stderr,
      r.stderr)
check("crafted checkpoint touched nothing", digest(b_out) == d)


# 5. A full disk: a small tmpfs (mount, or a private mount namespace), else a file-size limit.
def full_disk_run(directory, wrapper, preexec=None):
    o = os.path.join(directory, "full.h5")
    return subprocess.run([*wrapper, engine, "run", scene, "--set", "output.snapshots=400", "--set",
                           "particles.count=1000", "--output", o, "--checkpoint", os.path.join(directory, "full.ckpt"),
                           "--checkpoint-wall", "0.05", "--summary", os.path.join(tmp, "full.json"), "--quiet"],
                          capture_output=True, text=True, timeout=600, preexec_fn=preexec), o


mnt = os.path.join(tmp, "mnt")
os.makedirs(mnt)
how = None
if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", mnt], capture_output=True).returncode == 0:
    how = "tmpfs"
    r, full = full_disk_run(mnt, [])
elif shutil.which("unshare") and subprocess.run(["unshare", "-rm", "true"], capture_output=True).returncode == 0:
    how = "tmpfs in a user namespace"
    script = f"mount -t tmpfs -o size=3m tmpfs {mnt} && exec \"$@\""
    r, full = full_disk_run(mnt, ["unshare", "-rm", "sh", "-c", script, "sh"])
else:
    how = "file-size limit"

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (20 << 20, 20 << 20))
    r, full = full_disk_run(tmp, [], limit)
print(f"full disk simulated by: {how}")
check(f"full disk ({how}) exit 1", r.returncode == 1 and ("full" in r.stderr or "limit" in r.stderr), r.stderr)
with open(os.path.join(tmp, "full.json")) as f:
    summary = json.load(f)
check("full disk: summary claims no success", summary["status"] == "failed" and "I/O error" in summary["message"])
if how != "tmpfs in a user namespace":  # (that mount is gone with its namespace)
    check("full disk: output readable up to its last sample", readable(full) or
          not os.path.exists(os.path.join(os.path.dirname(full), "full.ckpt")), full)
if how == "tmpfs":
    subprocess.run(["umount", mnt])
r = run(scene, *short, "--output", os.path.join(tmp, "devfull.h5"), "--summary", "/dev/full")
check("summary on /dev/full exit 1", r.returncode == 1 and "/dev/full" in r.stderr, f"rc={r.returncode} {r.stderr}")
check("summary on /dev/full: output complete", readable(os.path.join(tmp, "devfull.h5")))

# 6. Too deep for double precision: refused at once, with the limit.
t0 = time.time()
r = run(scene, "--set", "particles.count=100", "--set", "contact.friction=0", "--set",
        "run.collisions_per_particle=20000", "--output", os.path.join(tmp, "deep.h5"), timeout=60)
check("deep collision-count run refused", r.returncode == 2 and "too deep" in r.stderr and "up to about" in r.stderr,
      r.stderr)
check("deep run refused within seconds", time.time() - t0 < 10, f"{time.time() - t0:.1f} s")
check("deep run wrote nothing", not os.path.exists(os.path.join(tmp, "deep.h5")))

# 7. A tiny checkpoint interval: bounded work, and SIGTERM is honoured.
r = run(scene, *short, "--output", os.path.join(tmp, "tiny.h5"), "--checkpoint-every", "1e-300", "--summary", "-",
        timeout=120)
check("--checkpoint-every 1e-300 finishes", r.returncode == 0, r.stderr)
p = subprocess.Popen([engine, "run", scene, *long_run, "--output", os.path.join(tmp, "tiny2.h5"), "--quiet",
                      "--checkpoint-every", "1e-300"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(2.0)
t0 = time.time()
p.send_signal(signal.SIGTERM)
try:
    _, err = p.communicate(timeout=30)
    check("--checkpoint-every 1e-300 honours SIGTERM", p.returncode == 1 and time.time() - t0 < 10,
          f"rc={p.returncode} {time.time() - t0:.1f} s")
except subprocess.TimeoutExpired:
    p.kill()
    check("--checkpoint-every 1e-300 honours SIGTERM", False, "no exit 30 s after SIGTERM")

# 8. SIGTERM while the initial state is built (1e6 spheres, many melting sweeps: tens of seconds).
big = os.path.join(tmp, "big.h5")
p = subprocess.Popen([engine, "run", scene, "--set", "particles.count=1000000", "--set", "initial.melt_sweeps=100000",
                      "--output", big, "--summary", os.path.join(tmp, "big.json")], stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE, text=True)
time.sleep(3.0)
t0 = time.time()
p.send_signal(signal.SIGTERM)
try:
    _, err = p.communicate(timeout=60)
    check("SIGTERM while building: exit 1", p.returncode == 1 and "initial state" in err, f"rc={p.returncode} {err}")
    check("SIGTERM while building: stops promptly", time.time() - t0 < 20, f"{time.time() - t0:.1f} s")
    check("SIGTERM while building: no output", not os.path.exists(big))
    with open(os.path.join(tmp, "big.json")) as f:
        check("SIGTERM while building: summary says interrupted", json.load(f)["status"] == "interrupted")
except subprocess.TimeoutExpired:
    p.kill()
    check("SIGTERM while building", False, "no exit 60 s after SIGTERM")

shutil.rmtree(tmp, ignore_errors=True)
check.finish()
