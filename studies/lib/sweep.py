"""One sweep runner for every study (studies/README.md).

A sweep is a list of points, each a dict of scene overrides plus the engine. Every point gets a
run directory (run.h5, summary.json, log.txt); a point whose summary.json exists is skipped, so
an interrupted sweep resumes where it stopped. Points run in parallel on the local cores, or, for
clusters, through an MPI task farm (mpi4py; `mpirun -np K /usr/bin/python3 STUDY --mpi`) or a
Slurm job array (`STUDY --slurm > job.sh`; each array task runs `STUDY --only INDEX`).
A manifest (manifest.csv and manifest.json) lists every point with its summary.
"""
import argparse
import concurrent.futures as cf
import csv
import json
import os
import shlex
import subprocess
import sys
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


class Sweep:
    def __init__(self, name, scene, points, outdir):
        self.name, self.scene, self.points, self.outdir = name, scene, points, outdir

    def run_dir(self, point):
        return os.path.join(self.outdir, "runs", point["engine"], point_id(point))

    def command(self, point):
        d = self.run_dir(point)
        cmd = [binary(point["engine"]), "run", self.scene, "--output", os.path.join(d, "run.h5"),
               "--summary", os.path.join(d, "summary.part"), "--quiet"]
        for k, v in sorted(point.items()):
            if k != "engine":
                cmd += ["--set", f"{k}={v}"]
        return cmd

    def done(self, point):
        return os.path.exists(os.path.join(self.run_dir(point), "summary.json"))

    def run_point(self, point):
        d = self.run_dir(point)
        os.makedirs(d, exist_ok=True)
        t0 = time.time()
        with open(os.path.join(d, "log.txt"), "w") as log:
            log.write(" ".join(shlex.quote(c) for c in self.command(point)) + "\n")
            log.flush()
            rc = subprocess.call(self.command(point), stdout=log, stderr=log)
        part = os.path.join(d, "summary.part")
        if os.path.exists(part):
            # Completed runs (ok or a documented physical failure, exit 3) count as done.
            if rc in (0, 3):
                os.replace(part, os.path.join(d, "summary.json"))
        return point, rc, time.time() - t0

    def run(self, jobs=None, only=None):
        todo = [p for k, p in enumerate(self.points) if (only is None or k == only) and not self.done(p)]
        print(f"{self.name}: {len(self.points)} points, {len(self.points) - len(todo)} already done", file=sys.stderr)
        start = time.time()
        jobs = jobs or os.cpu_count() or 1
        with cf.ThreadPoolExecutor(max_workers=jobs) as pool:
            for k, (point, rc, wall) in enumerate(pool.map(self.run_point, todo), 1):
                elapsed = time.time() - start
                eta = elapsed / k * (len(todo) - k)
                print(f"  [{k}/{len(todo)}] {point['engine']} {point_id(point)}: rc={rc}, {wall:.1f} s; ETA {eta:.0f} s",
                      file=sys.stderr)
        return self.manifest()

    def run_mpi(self):
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
        rank, size = comm.Get_rank(), comm.Get_size()
        todo = [p for p in self.points if not self.done(p)]
        if size == 1:
            for p in todo:
                self.run_point(p)
        elif rank == 0:
            # Task farm: hand out point indices on request, then a stop token per worker.
            status = MPI.Status()
            for k in range(len(todo)):
                comm.recv(source=MPI.ANY_SOURCE, tag=1, status=status)
                comm.send(k, dest=status.Get_source(), tag=2)
            for _ in range(size - 1):
                comm.recv(source=MPI.ANY_SOURCE, tag=1, status=status)
                comm.send(-1, dest=status.Get_source(), tag=2)
        else:
            while True:
                comm.send(rank, dest=0, tag=1)
                k = comm.recv(source=0, tag=2)
                if k < 0:
                    break
                self.run_point(todo[k])
        comm.Barrier()
        if rank == 0:
            return self.manifest()
        return None

    def slurm_script(self, study_script):
        n = len(self.points)
        return f"""#!/bin/bash
#SBATCH --job-name={self.name}
#SBATCH --array=0-{n - 1}
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
# One array task per sweep point; points already done are skipped, so resubmitting resumes.
/usr/bin/python3 {shlex.quote(os.path.abspath(study_script))} --only $SLURM_ARRAY_TASK_ID --jobs 1
"""

    def manifest(self):
        rows = []
        for p in self.points:
            row = dict(p)
            row["id"] = point_id(p)
            row["dir"] = os.path.relpath(self.run_dir(p), self.outdir)
            s = os.path.join(self.run_dir(p), "summary.json")
            if os.path.exists(s):
                with open(s) as f:
                    summary = json.load(f)
                row.update({k: v for k, v in summary.items() if not isinstance(v, dict)})
                for k in ("cooling_exponent", "cooling_exponent_translational"):
                    if isinstance(summary.get(k), dict):
                        row[k] = summary[k]["n"]
                        row[k + "_t_lo"] = summary[k]["t_lo"]
            else:
                row["status"] = "missing"
            rows.append(row)
        with open(os.path.join(self.outdir, "manifest.json"), "w") as f:
            json.dump(rows, f, indent=1)
        keys = sorted({k for r in rows for k in r})
        with open(os.path.join(self.outdir, "manifest.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
        return rows


def main(sweep, study_script, analyse):
    ap = argparse.ArgumentParser(description=f"study {sweep.name}")
    ap.add_argument("--jobs", type=int, default=None, help="parallel runs (default: all cores)")
    ap.add_argument("--only", type=int, default=None, help="run only point INDEX (Slurm array task)")
    ap.add_argument("--mpi", action="store_true", help="run as an MPI task farm (mpirun -np K ...)")
    ap.add_argument("--slurm", action="store_true", help="print a Slurm job-array script and exit")
    ap.add_argument("--list", action="store_true", help="list the points and exit")
    ap.add_argument("--analyse-only", action="store_true", help="skip running; analyse what is there")
    a = ap.parse_args()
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
        analyse(rows)
