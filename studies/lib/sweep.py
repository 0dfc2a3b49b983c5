"""One sweep runner for every study (studies/README.md).

A sweep is a list of points, each a dict of scene overrides plus the engine. Every point gets a
run directory (run.h5, summary.json, log.txt). A point is done when its summary.json exists, and
that file is only put in place once the run ended as documented (exit 0, or exit 3 for a physical
failure), its summary agrees and its run.h5 opens and records how it ended; so an interrupted
sweep resumes where it stopped, continuing a point from its checkpoint where one was left. Points
run in parallel on the local cores, or, for clusters, through an MPI task farm (mpi4py;
`mpirun -np K /usr/bin/python3 STUDY --mpi`) or a Slurm job array (`STUDY --slurm > job.sh; bash
job.sh`: the array, one task per point, and an analysis job that waits for it). A manifest
(manifest.csv and manifest.json) lists every point with its summary.

A runner owns its folder: a second runner on the same folder is refused (a lock), the engines it
started are stopped when it is (SIGINT/SIGTERM are passed on, so they write their checkpoints),
and they die with it if it is killed (Linux: the parent-death signal).
"""
import argparse
import concurrent.futures as cf
import csv
import ctypes
import fcntl
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def binary(engine, build=None):
    build = build or os.environ.get("GG_BUILD", os.path.join(ROOT, "build"))
    path = os.path.join(build, engine, engine)
    if not os.path.exists(path):
        sys.exit(f"sweep: {path} not found; build first (scripts/setup.sh)")
    return path


def point_id(point):
    keys = sorted(k for k in point if k != "engine")
    return "_".join(f"{k.split('.')[-1]}={point[k]}" for k in keys)


def _die_with_parent():
    """Runs in the child before exec: SIGTERM when the runner dies, even by SIGKILL."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def readable_result(h5_path):
    """True if the output opens and records how its run ended (/parameters/status)."""
    try:
        import h5py
    except ImportError:  # without h5py, at least the HDF5 signature
        try:
            with open(h5_path, "rb") as f:
                return f.read(8) == b"\x89HDF\r\n\x1a\n"
        except OSError:
            return False
    try:
        with h5py.File(h5_path, "r") as f:
            status = f["parameters/status"][()]
            status = status.decode() if isinstance(status, bytes) else str(status)
            return status == "ok" or status.startswith("failed")
    except (OSError, KeyError):
        return False


class FolderLock:
    """flock() on OUTDIR/.sweep.lock: exclusive for a whole sweep, shared for one Slurm array task
    (--only), so that array tasks run side by side but never beside a whole sweep."""

    def __init__(self, outdir, shared=False):
        os.makedirs(outdir, exist_ok=True)
        self.path = os.path.join(outdir, ".sweep.lock")
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(self.fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(self.fd)
            print(f"sweep: {outdir} is in use by another sweep runner (process {holder}); nothing was started",
                  file=sys.stderr)
            sys.exit(2)
        if not shared:
            os.ftruncate(self.fd, 0)
            os.pwrite(self.fd, f"{os.getpid()}\n".encode(), 0)


class Sweep:
    def __init__(self, name, scene, points, outdir, engine_args=()):
        """engine_args: options added to every engine command, new or resumed (e.g. a study of
        hour-long runs passes ["--checkpoint-wall", "600"], so that even a killed run loses at
        most ten minutes)."""
        self.name, self.scene, self.points, self.outdir = name, scene, points, outdir
        self.engine_args = list(engine_args)
        self._children, self._lock, self.stopping = set(), threading.Lock(), False

    def run_dir(self, point):
        return os.path.join(self.outdir, "runs", point["engine"], point_id(point))

    def command(self, point, fresh=False):
        """The engine's command line: a resume where a checkpoint was left, else a new run (which
        replaces what an unfinished earlier attempt left)."""
        d = self.run_dir(point)
        out, ckpt = os.path.join(d, "run.h5"), os.path.join(d, "run.h5.ckpt")
        common = ["--summary", os.path.join(d, "summary.part"), "--quiet", *self.engine_args]
        if not fresh and os.path.exists(ckpt) and os.path.exists(out):
            return [binary(point["engine"]), "run", "--resume", ckpt, *common]
        cmd = [binary(point["engine"]), "run", self.scene, "--output", out, *common, "--overwrite"]
        for k, v in sorted(point.items()):
            if k != "engine":
                cmd += ["--set", f"{k}={v}"]
        return cmd

    def done(self, point):
        d = self.run_dir(point)
        if not os.path.exists(os.path.join(d, "summary.json")):
            return False
        try:
            with open(os.path.join(d, "summary.json")) as f:
                refused = json.load(f).get("status") == "refused"
        except (OSError, ValueError):
            return False
        return refused or os.path.exists(os.path.join(d, "run.h5"))

    def _call(self, cmd, log):
        log.write(" ".join(shlex.quote(c) for c in cmd) + "\n")
        log.flush()
        p = subprocess.Popen(cmd, stdout=log, stderr=log, preexec_fn=_die_with_parent)
        with self._lock:
            self._children.add(p)
        try:
            return p.wait()
        finally:
            with self._lock:
                self._children.discard(p)

    def run_point(self, point):
        """Runs one point; returns (point, rc, wall), rc = -1 for an exit 0 whose result is incomplete."""
        d = self.run_dir(point)
        os.makedirs(d, exist_ok=True)
        t0 = time.time()
        part = os.path.join(d, "summary.part")
        if os.path.exists(part):
            os.remove(part)
        with open(os.path.join(d, "log.txt"), "a") as log:
            cmd = self.command(point)
            rc = self._call(cmd, log)
            if rc == 2 and "--resume" in cmd and not self.stopping:
                # A checkpoint that cannot continue (another build's, or damaged): start again.
                log.write("sweep: the checkpoint was refused; starting the point again\n")
                log.flush()
                rc = self._call(self.command(point, fresh=True), log)
        # "Done" means a complete result: the documented exit (0, or 3 for a physical failure),
        # a summary that agrees with it, and an output that opens and records how it ended.
        ok = False
        if rc in (0, 3) and os.path.exists(part):
            try:
                with open(part) as f:
                    status = json.load(f).get("status")
                ok = (rc == 0 and status == "ok") or (rc == 3 and status == "failed")
            except (OSError, ValueError):
                ok = False
            ok = ok and readable_result(os.path.join(d, "run.h5"))
        if ok:
            os.replace(part, os.path.join(d, "summary.json"))
        elif rc == 2 and not self.stopping and not self.scene_refused(point):
            # Refused for a reason of the moment (a full disk, the output in use by another run, an
            # existing file): the scene itself is valid, so the point is left to do (issue 34).
            with open(os.path.join(d, "log.txt"), "a") as log:
                log.write("sweep: refused, but `check` accepts the scene: a refusal of the moment (disk, lock, "
                          "files); the point runs again on the next call\n")
            return point, -2, time.time() - t0
        elif rc == 2 and not self.stopping:
            # Refused as bad input (exit 2, nothing written): a documented outcome too, recorded
            # with the engine's message so that a study of extreme inputs can report it.
            with open(os.path.join(d, "log.txt")) as log:
                lines = [x for x in log.read().splitlines() if ": error: " in x]
            message = lines[-1].split(": error: ", 1)[1] if lines else "refused (exit 2)"
            with open(os.path.join(d, "summary.json"), "w") as f:
                json.dump({"engine": point["engine"], "status": "refused", "message": message}, f, indent=1)
            ok = True
        return point, rc if ok or rc not in (0, 3) else -1, time.time() - t0

    def scene_refused(self, point):
        """Whether the engine refuses the point's scene itself (`check`, which touches no file): a
        result. Otherwise an exit 2 came from the moment (files, disk, locks) and is no result."""
        cmd = [binary(point["engine"]), "check", self.scene]
        for k, v in sorted(point.items()):
            if k != "engine":
                cmd += ["--set", f"{k}={v}"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        return r.returncode == 2

    def _install_stop_handlers(self):
        def stop(sig, _frame):
            self.stopping = True
            with self._lock:
                for p in list(self._children):
                    try:
                        p.send_signal(sig)  # the engines write a checkpoint and exit 1
                    except ProcessLookupError:
                        pass
            raise KeyboardInterrupt
        signal.signal(signal.SIGINT, stop)
        signal.signal(signal.SIGTERM, stop)

    def todo(self, only=None):
        if only is not None and not 0 <= only < len(self.points):
            print(f"sweep: --only {only} is out of range: this sweep has points 0..{len(self.points) - 1}",
                  file=sys.stderr)
            sys.exit(2)
        picked = [p for k, p in enumerate(self.points) if only is None or k == only]
        return picked, [p for p in picked if not self.done(p)]

    def run(self, jobs=None, only=None):
        picked, todo = self.todo(only)
        lock = FolderLock(self.outdir, shared=only is not None)  # noqa: F841 (held while running)
        what = f"point {only}" if only is not None else f"{len(self.points)} points"
        print(f"{self.name}: {what}, {len(picked) - len(todo)} already done", file=sys.stderr)
        start = time.time()
        jobs = jobs or os.cpu_count() or 1
        self._install_stop_handlers()
        incomplete = 0
        pool = cf.ThreadPoolExecutor(max_workers=jobs)
        try:
            futures = [pool.submit(self.run_point, p) for p in todo]
            for k, fut in enumerate(cf.as_completed(futures), 1):
                point, rc, wall = fut.result()
                incomplete += rc not in (0, 2, 3)
                elapsed = time.time() - start
                eta = elapsed / k * (len(todo) - k)
                label = {0: "ok", 2: "refused (exit 2)", 3: "physical failure (exit 3)",
                         -1: "incomplete result", -2: "refused for now (disk, lock or files; the scene is valid)"
                         }.get(rc, f"rc={rc}")
                print(f"  [{k}/{len(todo)}] {point['engine']} {point_id(point)}: {label}, {wall:.1f} s; "
                      f"ETA {eta:.0f} s", file=sys.stderr)
        except KeyboardInterrupt:
            pool.shutdown(wait=True, cancel_futures=True)
            print(f"{self.name}: stopped; the running points wrote checkpoints and continue on the next call",
                  file=sys.stderr)
            sys.exit(1)
        pool.shutdown(wait=True)
        self.incomplete = incomplete
        if incomplete:
            print(f"{self.name}: {incomplete} point(s) did not complete (see their log.txt); they run again on "
                  f"the next call", file=sys.stderr)
        # Array tasks (--only) leave the manifest to the analysis job: no two tasks race on it.
        return self.manifest() if only is None else None

    def run_mpi(self):
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
        rank, size = comm.Get_rank(), comm.Get_size()
        lock = FolderLock(self.outdir) if rank == 0 else None  # noqa: F841 (held while running)
        todo = [p for p in self.points if not self.done(p)]
        if size == 1:
            for k, p in enumerate(todo, 1):
                point, rc, wall = self.run_point(p)
                print(f"  [{k}/{len(todo)}] {point['engine']} {point_id(point)}: rc={rc}, {wall:.1f} s",
                      file=sys.stderr, flush=True)
        elif rank == 0:
            # Task farm: hand out point indices on request, then a stop token per worker. Each
            # request carries the worker's last result, so progress is printed as runs finish.
            status = MPI.Status()
            finished, start = 0, time.time()

            def report(msg):
                nonlocal finished
                if msg is None:
                    return
                finished += 1
                k, rc, wall = msg
                eta = (time.time() - start) / finished * (len(todo) - finished)
                print(f"  [{finished}/{len(todo)}] {todo[k]['engine']} {point_id(todo[k])}: rc={rc}, {wall:.1f} s; "
                      f"ETA {eta:.0f} s", file=sys.stderr, flush=True)
            for k in range(len(todo)):
                report(comm.recv(source=MPI.ANY_SOURCE, tag=1, status=status))
                comm.send(k, dest=status.Get_source(), tag=2)
            for _ in range(size - 1):
                report(comm.recv(source=MPI.ANY_SOURCE, tag=1, status=status))
                comm.send(-1, dest=status.Get_source(), tag=2)
        else:
            last = None
            while True:
                comm.send(last, dest=0, tag=1)
                k = comm.recv(source=0, tag=2)
                if k < 0:
                    break
                _, rc, wall = self.run_point(todo[k])
                last = (k, rc, wall)
        comm.Barrier()
        if rank == 0:
            return self.manifest()
        return None

    def slurm_script(self, study_script):
        n = len(self.points)
        script = shlex.quote(os.path.abspath(study_script)) + " --out " + shlex.quote(self.outdir)
        return f"""#!/bin/bash
# Submit with: bash job.sh. It submits a job array (one task per sweep point; points already
# done are skipped, so submitting again resumes) and an analysis job that starts once the whole
# array has ended and alone writes the manifest and the report (no task races on them).
set -euo pipefail
array=$(sbatch --parsable <<'JOB'
#!/bin/bash
#SBATCH --job-name={self.name}
#SBATCH --array=0-{n - 1}
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
/usr/bin/python3 {script} --only $SLURM_ARRAY_TASK_ID --jobs 1
JOB
)
sbatch --job-name={self.name}-analyse --dependency=afterany:${{array%%;*}} --cpus-per-task=1 --time=00:30:00 \\
    --wrap "/usr/bin/python3 {script} --analyse-only"
echo "submitted job array $array and its analysis job"
"""

    def manifest(self):
        # A point without a result here keeps the row an earlier manifest had for it (a fresh
        # clone has the committed manifests but not the runs): a manifest never degrades to "missing".
        previous = {}
        try:
            with open(os.path.join(self.outdir, "manifest.json")) as f:
                previous = {r.get("id"): r for r in json.load(f) if r.get("status") not in (None, "missing")}
        except (OSError, ValueError):
            pass
        rows = []
        for p in self.points:
            row = dict(p)
            row["id"] = point_id(p)
            row["dir"] = os.path.relpath(self.run_dir(p), self.outdir)
            s = os.path.join(self.run_dir(p), "summary.json")
            if os.path.exists(s):
                with open(s) as f:
                    summary = json.load(f)
                row.update({k: v for k, v in summary.items() if not isinstance(v, (dict, list))})
                if row.get("output"):  # no absolute paths of the machine it ran on
                    row["output"] = os.path.relpath(row["output"], self.outdir)
                if summary.get("warnings"):
                    row["warnings"] = len(summary["warnings"])
                for k in ("cooling_exponent", "cooling_exponent_translational"):
                    if isinstance(summary.get(k), dict):
                        row[k] = summary[k]["n"]
                        row[k + "_t_lo"] = summary[k]["t_lo"]
            elif row["id"] in previous:
                row = previous[row["id"]]
                out = str(row.get("output", ""))
                if os.path.isabs(out) and "/runs/" in out:  # manifests written before paths were relative
                    row["output"] = out[out.index("/runs/") + 1:]
            else:
                row["status"] = "missing"
            rows.append(row)
        os.makedirs(self.outdir, exist_ok=True)
        tmp = os.path.join(self.outdir, f".manifest.{os.getpid()}")
        with open(tmp + ".json", "w") as f:
            json.dump(rows, f, indent=1)
        keys = sorted({k for r in rows for k in r})
        with open(tmp + ".csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp + ".json", os.path.join(self.outdir, "manifest.json"))
        os.replace(tmp + ".csv", os.path.join(self.outdir, "manifest.csv"))
        return rows


def main(sweep, study_script, analyse):
    def positive(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer")
        if v < 1:
            raise argparse.ArgumentTypeError(f"{v} must be at least 1")
        return v

    ap = argparse.ArgumentParser(description=f"study {sweep.name}")
    ap.add_argument("--jobs", type=positive, default=None, help="parallel runs (default: all cores)")
    ap.add_argument("--only", type=int, default=None, help="run only point INDEX (Slurm array task)")
    ap.add_argument("--mpi", action="store_true", help="run as an MPI task farm (mpirun -np K ...)")
    ap.add_argument("--slurm", action="store_true",
                    help="print a script that submits a Slurm job array and its analysis job, and exit")
    ap.add_argument("--list", action="store_true", help="list the points and exit")
    ap.add_argument("--analyse-only", action="store_true", help="skip running; analyse what is there")
    ap.add_argument("--out", default=None,
                    help=f"folder for the runs, the manifest and the report (default: out/{sweep.name} in the "
                         "repository, which git ignores)")
    ap.add_argument("--update-reference", action="store_true",
                    help="write into the study's own folder, refreshing the committed reference results")
    a = ap.parse_args()
    if a.out and a.update_reference:
        ap.error("--out and --update-reference are exclusive")
    reference = sweep.outdir  # the study's folder, where the committed results live
    sweep.outdir = reference if a.update_reference else os.path.abspath(a.out or os.path.join(ROOT, "out", sweep.name))
    if not a.update_reference and not os.path.exists(os.path.join(sweep.outdir, "manifest.json")) \
            and os.path.exists(os.path.join(reference, "manifest.json")) and (a.analyse_only or a.list):
        # Analysing without runs: start from the committed manifest, not from nothing.
        os.makedirs(sweep.outdir, exist_ok=True)
        shutil.copy(os.path.join(reference, "manifest.json"), sweep.outdir)
    if a.only is not None:
        sweep.todo(a.only)  # refuses an index out of range before anything runs
    if a.slurm:
        print(sweep.slurm_script(study_script))
        return
    if a.list:
        for k, p in enumerate(sweep.points):
            print(k, p["engine"], point_id(p), "done" if sweep.done(p) else "todo")
        return
    if a.mpi:
        rows = sweep.run_mpi()
        if rows is None:
            return
    elif a.analyse_only:
        rows = sweep.manifest()
    else:
        rows = sweep.run(a.jobs, a.only)
    if a.only is None:
        analyse(rows, sweep.outdir)
        print(f"{sweep.name}: results in {sweep.outdir}", file=sys.stderr)
    if getattr(sweep, "incomplete", 0):
        sys.exit(1)  # points are left to do: a batch system must not take the study as finished
