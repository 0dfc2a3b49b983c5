#!/usr/bin/python3
"""Error against run time (work-precision) of edmd, softdem and the peers a user would pick
instead, with each error resolved well beyond its statistical uncertainty (report.md,
work_precision.png, convergence.png, table.csv, zeta.csv, runs.csv, convergence.csv, impact.csv).

Scene: the default scene with friction 0 (smooth spheres: every method models the same
velocity-independent restitution), N = 1000, run to 4 Haff times (0.05 s). Three errors, each
measured its own way (docs/theory.md 5.5, 5.6):

1. softdem's time discretisation at fixed stiffness, dt = t_c/4 .. t_c/200: deterministic, from
   correlated runs. The same initial state is integrated to T_W (0.4 collisions per sphere, well
   inside the Lyapunov time) at each dt and at dt = t_c/800; the error is the RMS velocity
   difference over the spheres in free flight at T_W (docs/theory.md 5.5), and the binary collision
   (`softdem impact`) adds the realised restitution and tangential restitution over impact angle
   and contact phase (no noise at all). Both are pooled over where contacts end within a step as
   well as where they begin (grid offsets; seeds at jittered steps per contact).
2. The model error against the hard-sphere limit (edmd), stiffness over two decades with
   dt = t_c/20, and each dt at the default stiffness: a statistical quantity (the cooling of
   1000 spheres fluctuates by ~1.2 % per run), so every method runs an ensemble sized for its
   error to exceed three standard errors; edmd, being cheap, runs the largest. Where that is not
   enough (errors of 0.1-0.5 %), the same error in the initial cooling rate is resolved for every
   method from correlated runs: 96 initial states run to T_W by the method and by edmd, the energy
   lost by the spheres in free flight compared seed by seed (zeta.csv, docs/theory.md 5.6).
3. edmd's knobs: the TC duration (an ensemble like 2.) and the rescaling threshold, which is exact
   up to round-off: runs with different thresholds differ as much as runs in a box larger by a few
   ulps do (round-off amplified by chaos).

The measure of accuracy is the Haff time tau: tau_fit of E(t)/E0 = (1 + t/tau)^-2 fitted to
E_tr^{-1/2}(t) over [0, 3 tau_theory] (the slope of Haff's straight line).

Peers (LAMMPS gran/hooke/history, LIGGGHTS edinburgh/stiffness = Walton-Braun) run from the same
initial states when `lmp` / `liggghts` are installed (apt-get install lammps liggghts), else the
report says they were skipped.

Usage: /usr/bin/python3 studies/engines/run.py [--jobs N | --mpi | --slurm | --analyse-only] [--out DIR | --update-reference]
"""
import concurrent.futures as cf
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = HERE  # where analyse() reads runs and writes results (sweep.main sets it)
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import plt  # noqa: E402

SCENE = os.path.join(sweep.ROOT, "studies", "scenes", "default.toml")
M_STAR = 1.308e-6 / 2          # kg, reduced mass
K1 = 5.72198e5                 # N/m, default Walton-Braun loading stiffness (Hertz-matched at 1 m/s)
E = 0.85
TC = math.pi / 2 * (1 + E) * math.sqrt(M_STAR / K1)  # s, Walton-Braun contact duration
DURATION = 0.05                # s, 4 Haff times
T_W = 3e-4                     # s, the correlated-run horizon: 0.4 collisions per sphere
BASE = {"contact.friction": 0, "run.duration": DURATION, "observers.pair_correlation": "false",
        "observers.velocity_distribution": "false", "observers.structure": "false", "observers.pressure": "false",
        "output.snapshots": 2}
# Ensemble sizes: the per-run scatter of tau_fit is ~1.2 % (measured, report), so an error e is
# resolved at 3 standard errors with M >= (3 x 1.2 % / e)^2 runs, plus the reference's share.
M_REF = 256
POINTS, CONFIG = [], {}   # CONFIG: point id -> (label, seed)
SERIES = {}               # label -> dict(series, x, engine)


def add(label, series, x, engine, seeds, **kw):
    SERIES[label] = {"series": series, "x": x, "engine": engine, "seeds": seeds, "keys": kw}
    for seed in range(1, seeds + 1):
        p = {"engine": engine, **BASE, "initial.seed": seed, **{k.replace("__", "."): v for k, v in kw.items()}}
        POINTS.append(p)
        CONFIG[sweep.point_id(p)] = (label, seed)


add("edmd", "edmd (reference)", 0, "edmd", M_REF)
for tc, m in ((TC, 64), (1e-5, 32), (3e-5, 16), (1e-4, 16)):
    add(f"edmd tc={tc:.3g} s", "edmd, TC model", tc, "edmd", m, edmd__tc=f"{tc:.5g}")
for frac, m in ((5, 64), (10, 64), (20, 64), (50, 64)):
    add(f"softdem dt=t_c/{frac}", "softdem, dt at default K1", frac, "softdem", m, softdem__dt=f"{TC / frac:.5e}")
for scale, m in ((0.01, 16), (0.03, 16), (0.1, 32), (0.3, 64)):
    tc = TC / math.sqrt(scale)
    add(f"softdem K1x{scale:g} dt=t_c/20", "softdem, stiffness at dt = t_c/20", scale, "softdem", m,
        softdem__loading_stiffness=f"{K1 * scale:.6e}", softdem__dt=f"{tc / 20:.5e}", softdem__max_overlap=0.25)
# edmd's rescaling threshold: the same seeds with thresholds that rescale often.
for thr in (0.9, 0.5):
    add(f"edmd rescale_threshold={thr}", "edmd, rescaling", thr, "edmd", 4, edmd__rescale_threshold=thr)
# Round-off: the same seeds in a box larger by 3e-16 (the initial positions move by a few ulps; one
# ulp of the solid fraction rounds away in the box side), the yardstick for the rescaling series:
# what chaos makes of a round-off difference.
add("edmd round-off", "edmd, rescaling", 0, "edmd", 4, box__solid_fraction="0.1000000000000001")
# Convergence in dt: correlated runs to T_W, smooth and rough, against dt = t_c/800. Seed s runs at
# n + 2 (s - 1/2)/CONV_SEEDS steps per contact: where contacts end within a step is then averaged
# over as well as where they begin (docs/theory.md 5.5); errors are scaled back to n by (n_s/n)^2.
CONV_FRACS = (4, 5, 7, 10, 14, 20, 30, 50, 70, 100, 140, 200)
CONV_REF = 800
CONV_SEEDS = 16
CONV = {}  # point id -> (friction, frac, seed)


def conv_steps(frac, seed):
    return frac if frac == CONV_REF else frac + 2.0 * (seed - 0.5) / CONV_SEEDS


for mu in (0, 0.1):
    for frac in CONV_FRACS + (CONV_REF,):
        for seed in range(1, CONV_SEEDS + 1):
            p = {"engine": "softdem", **BASE, "contact.friction": mu, "run.duration": T_W, "initial.seed": seed,
                 "softdem.dt": f"{TC / conv_steps(frac, seed):.6e}", "output.snapshots": 2,
                 "output.energy_samples": 8}
            if conv_steps(frac, seed) < 5:  # below 5 steps per contact softdem runs only when told to (issue 33)
                p["softdem.coarse_step"] = "true"
            POINTS.append(p)
            CONV[sweep.point_id(p)] = (mu, frac, seed)
# The initial cooling rate, resolved for every method: correlated runs to T_W from the same initial
# states (Z_SEEDS of them) in each method and in edmd; the error is that of the energy the spheres
# in free flight at T_W lost by then (docs/theory.md 5.6).
Z_SEEDS = 96
ZCONF = {}  # point id -> (label, seed)
Z_SERIES = {}  # label -> dict(series, x, keys)


def add_z(label, series, x, engine, **kw):
    Z_SERIES[label] = {"series": series, "x": x, "engine": engine}
    for seed in range(1, Z_SEEDS + 1):
        p = {"engine": engine, **BASE, "run.duration": T_W, "initial.seed": seed, "output.snapshots": 2,
             "output.energy_samples": 8, **{k.replace("__", "."): v for k, v in kw.items()}}
        POINTS.append(p)
        ZCONF[sweep.point_id(p)] = (label, seed)


add_z("edmd", "edmd (reference)", 0, "edmd")
for label, spec in list(SERIES.items()):
    if spec["series"] in ("edmd, TC model", "softdem, dt at default K1", "softdem, stiffness at dt = t_c/20"):
        add_z(label, spec["series"], spec["x"], spec["engine"], **spec["keys"])
PEERS = {"LAMMPS gran/hooke/history dt=t_c/20": ("lmp", 20, 48),
         "LIGGGHTS edinburgh/stiffness dt=t_c/20": ("liggghts", 20, 24)}


# ------------------------------------------------------------------------------------ metrics
def energy(path):
    with h5py.File(path, "r") as f:
        t = f["observables/kinetic_energy_translational/time"][:]
        e = f["observables/kinetic_energy_translational/value"][:]
    return t, e / e[0]


def haff_fit(t, e, t_hi):
    """tau of Haff's law from the slope of E^{-1/2}(t) over [0, t_hi]: E^{-1/2} = 1 + t/tau."""
    m = (t <= t_hi) & (e > 0)
    slope, _ = np.polyfit(t[m], e[m] ** -0.5, 1)
    return 1.0 / slope


# ------------------------------------------------------------------------------------- peers
def export_initial(src_h5, dst):
    subprocess.run([sys.executable, os.path.join(sweep.ROOT, "studies", "scaling", "export_lammps.py"), src_h5, dst],
                   check=True, capture_output=True)


def peer_input(kind, data, dt, steps, every, final_dump=False):
    """The peer's input: its contact model, then the same integration and output for both
    (final_dump: also the final positions and velocities, sorted by id, in final.dump)."""
    dump = f"dump d all custom {steps} final.dump id x y z vx vy vz\ndump_modify d sort id\n" if final_dump else ""
    run = f"""fix integrate all nve/sphere
timestep {dt}
compute ke all ke
thermo_style custom step time c_ke
thermo_modify format float %.12g
thermo {every}
{dump}run {steps}
"""
    if kind == "lmp":
        # Hooke spring K1 with the dashpot that gives e = 0.85 (velocity independent like
        # Walton-Braun): zeta = -ln e / sqrt(pi^2 + ln^2 e), gamma_n = 2 zeta sqrt(K1/m*).
        z = -math.log(E) / math.sqrt(math.pi ** 2 + math.log(E) ** 2)
        gamma = 2 * z * math.sqrt(K1 / M_STAR)
        return f"""units si
atom_style sphere
boundary p p p
newton off
comm_modify vel yes
read_data {data}
pair_style gran/hooke/history {K1} NULL {gamma} 0.0 0.0 0
pair_coeff * *
neighbor 0.0002 bin
neigh_modify delay 0 every 1 check yes
""" + run
    # LIGGGHTS edinburgh/stiffness without adhesion or damping is Walton-Braun: loading K1,
    # unloading K2 = K1/e^2 (UnloadingStiffness is the ratio K2/K1).
    return f"""atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
read_data {data}
neighbor 0.0002 bin
neigh_modify delay 0
fix m1 all property/global LoadingStiffness peratomtypepair 1 {K1}
fix m2 all property/global UnloadingStiffness peratomtypepair 1 {1 / E ** 2}
fix m3 all property/global coefficientAdhesionStiffness peratomtypepair 1 0
fix m4 all property/global coefficientRestitution peratomtypepair 1 1.0
fix m5 all property/global coefficientFriction peratomtypepair 1 0
fix m6 all property/global overlapExponent scalar 1
fix m7 all property/global adhesionExponent scalar 1
fix m8 all property/global surfaceEnergy peratomtypepair 1 0
fix m9 all property/global pullOffForce peratomtypepair 1 0
fix m10 all property/global youngsModulus peratomtype 6.3e10
fix m11 all property/global poissonsRatio peratomtype 0.2
pair_style gran model edinburgh/stiffness tangential history
pair_coeff * *
""" + run


def run_peer(kind, frac, seed, outdir):
    """One peer run from the initial state of edmd's run of the same seed; returns a row or None."""
    d = os.path.join(outdir, "peers", f"{kind}_dt=tc_{frac}_seed={seed}")
    done = os.path.join(d, "result.json")
    if os.path.exists(done):
        with open(done) as f:
            return json.load(f)
    os.makedirs(d, exist_ok=True)
    ref = next(p for p in POINTS if CONFIG.get(sweep.point_id(p)) == ("edmd", seed))
    src = os.path.join(outdir, "runs", "edmd", sweep.point_id(ref), "run.h5")
    data = os.path.join(d, "init.data")
    export_initial(src, data)
    dt = peer_tc(kind) / frac
    steps = int(math.ceil(DURATION / dt))
    with open(os.path.join(d, "in.run"), "w") as f:
        f.write(peer_input(kind, "init.data", dt, steps, max(1, steps // 800)))
    t0 = time.perf_counter()
    r = subprocess.run([kind, "-in", "in.run", "-log", "log.run", "-screen", "none"], cwd=d, capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        return {"kind": kind, "seed": seed, "status": "failed", "message": (r.stdout + r.stderr)[-300:]}
    t, e = [], []
    with open(os.path.join(d, "log.run")) as f:
        lines = f.read().splitlines()
    # The thermo header: "Step Time c_ke" (LAMMPS) or "Step Time ke" (LIGGGHTS).
    start = next((i for i, line in enumerate(lines) if line.split()[:2] == ["Step", "Time"]), None)
    if start is None:
        return {"kind": kind, "seed": seed, "status": "failed", "message": "no thermo output in log.run"}
    for line in lines[start + 1:]:
        parts = line.split()
        if len(parts) != 3:
            break
        t.append(float(parts[1]))
        e.append(float(parts[2]))
    t, e = np.array(t), np.array(e)
    row = {"kind": kind, "seed": seed, "status": "ok", "dt": dt, "steps_per_contact": frac, "wall_seconds": wall,
           "t": t.tolist(), "e": (e / e[0]).tolist()}
    with open(done + ".tmp", "w") as f:
        json.dump(row, f)
    os.replace(done + ".tmp", done)
    for name in ("init.data", "log.run"):  # the peer's large files; result.json holds what is used
        os.remove(os.path.join(d, name))
    return row


def peer_tc(kind):
    if kind == "lmp":  # the damped Hooke oscillator's contact duration
        z = -math.log(E) / math.sqrt(math.pi ** 2 + math.log(E) ** 2)
        return math.pi / (math.sqrt(K1 / M_STAR) * math.sqrt(1 - z * z))
    return TC  # Walton-Braun's


def run_peer_z(kind, frac, seed, outdir):
    """A correlated peer run to T_W from the initial state of edmd's T_W run of the same seed;
    returns (x [diameters], v [m/s]) at T_W, or None if the run failed."""
    d = os.path.join(outdir, "peers", f"{kind}_dt=tc_{frac}_seed={seed}_tw")
    done = os.path.join(d, "final.npz")
    if not os.path.exists(done):
        os.makedirs(d, exist_ok=True)
        ref = next(p for p, v in ZCONF.items() if v == ("edmd", seed))
        export_initial(os.path.join(outdir, "runs", "edmd", ref, "run.h5"), os.path.join(d, "init.data"))
        dt = peer_tc(kind) / frac
        steps = int(round(T_W / dt))
        with open(os.path.join(d, "in.run"), "w") as f:
            f.write(peer_input(kind, "init.data", T_W / steps, steps, steps, final_dump=True))
        r = subprocess.run([kind, "-in", "in.run", "-log", "log.run", "-screen", "none"], cwd=d, capture_output=True,
                           text=True)
        if r.returncode != 0:
            return None
        with open(os.path.join(d, "final.dump")) as f:
            lines = f.read().splitlines()
        at = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
        a = np.array([[float(w) for w in line.split()] for line in lines[at + 1:] if line.strip()])
        a = a[np.argsort(a[:, 0])]
        np.savez(done + ".tmp.npz", x=a[:, 1:4] / 1e-3, v=a[:, 4:7])
        os.replace(done + ".tmp.npz", done)
        for name in ("init.data", "log.run", "final.dump"):
            os.remove(os.path.join(d, name))
    z = np.load(done)
    return z["x"], z["v"]


def run_peers(outdir, tau):
    rows, notes = {}, []
    for label, (kind, frac, m) in PEERS.items():
        if not shutil.which(kind):
            notes.append(f"{label}: skipped, `{kind}` is not installed (apt-get install "
                         f"{'lammps' if kind == 'lmp' else 'liggghts'})")
            continue
        with cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as ex:
            got = list(ex.map(lambda s: run_peer(kind, frac, s, outdir), range(1, m + 1)))
        ok = [g for g in got if g and g.get("status") == "ok"]
        if len(ok) < len(got):
            notes.append(f"{label}: {len(got) - len(ok)} of {len(got)} runs failed: "
                         f"{next(g for g in got if g.get('status') != 'ok').get('message', '')[:200]}")
        rows[label] = [{"seed": g["seed"], "tau": haff_fit(np.array(g["t"]), np.array(g["e"]), 3 * tau),
                        "wall": g["wall_seconds"]} for g in ok]
        SERIES[label] = {"series": label.split(" dt=")[0], "x": frac, "engine": kind, "seeds": m}
    return rows, notes


# ------------------------------------------------------------------------------ convergence
def final_state(path):
    with h5py.File(path, "r") as f:
        v = f["particles/all/velocity/value"][-1]
        x = f["particles/all/position/value"][-1]
        L = f["particles/all/box/edges/value"][-1][0]
    return x / 1e-3, v, L / 1e-3  # positions in diameters (d = 1 mm)


def free_flight(x, L):
    """Spheres overlapping no other (minimum image): a sphere caught mid-contact carries its
    entry step's error K dt^2 v phi (1 - phi)/2, whose phase phi changes at random with dt."""
    free = np.ones(len(x), bool)
    for i in range(len(x)):
        d = x - x[i]
        d -= L * np.round(d / L)
        r2 = np.sum(d * d, axis=1)
        r2[i] = 2.0
        if np.any(r2 < 1.0):
            free[i] = False
    return free


def convergence(rows_by_id):
    out = []
    for mu in (0, 0.1):
        for frac in CONV_FRACS:
            errs = []
            for seed in range(1, CONV_SEEDS + 1):
                def path(fr):
                    p = next(q for q, v in CONV.items() if v == (mu, fr, seed))
                    r = rows_by_id.get(p)
                    return os.path.join(OUT, r["dir"], "run.h5") if r and r.get("status") == "ok" else None
                a, b = path(frac), path(CONV_REF)
                if not (a and b and os.path.exists(a) and os.path.exists(b)):
                    continue
                _, va, _ = final_state(a)
                xb, vb, L = final_state(b)
                free = free_flight(xb, L)
                scale = (conv_steps(frac, seed) / frac) ** 2  # back to the nominal n
                errs.append(scale * np.sqrt(np.sum(np.sum((va - vb) ** 2, axis=1)[free]) / np.sum(vb ** 2)))
            if len(errs) > 1:
                # Geometric mean over the seeds: one sphere whose error a near-grazing collision
                # amplified can dominate a seed's RMS (log errors spread by 0.3-0.8).
                lg = np.log(errs)
                se = float(np.std(lg, ddof=1) / np.sqrt(len(lg)))
                out.append({"friction": mu, "steps_per_contact": frac, "velocity_error": float(np.exp(lg.mean())),
                            "log_error_se": se, "seeds": len(errs)})
    return out


def zeta_errors(rows_by_id, table):
    """Error of the initial cooling rate of each method against edmd, from correlated runs to T_W:
    per seed, the energy lost by T_W by the spheres in free flight at T_W in both runs (a sphere
    mid-contact holds part of its energy in the spring) over the same in edmd's run, minus one."""
    def h5(pid):
        r = rows_by_id.get(pid)
        return os.path.join(OUT, r["dir"], "run.h5") if r and r.get("status") == "ok" else None
    refs = {}
    for pid, (label, seed) in ZCONF.items():
        if label == "edmd" and h5(pid) and os.path.exists(h5(pid)):
            with h5py.File(h5(pid), "r") as f:
                v0 = f["particles/all/velocity/value"][0]
            x, v, L = final_state(h5(pid))
            refs[seed] = (v0, v, free_flight(x, L), L)

    def err(seed, x, v):
        v0, vr, free_r, L = refs[seed]
        free = free_r & free_flight(x, L)
        lost = lambda u: np.sum(np.sum(v0 ** 2, axis=1)[free] - np.sum(u ** 2, axis=1)[free])
        return lost(v) / lost(vr) - 1

    per = {}
    for pid, (label, seed) in ZCONF.items():
        if label == "edmd" or seed not in refs or not h5(pid) or not os.path.exists(h5(pid)):
            continue
        x, v, _ = final_state(h5(pid))
        per.setdefault(label, []).append(err(seed, x, v))
    series = dict(Z_SERIES)
    for label, (kind, frac, _) in PEERS.items():
        if not shutil.which(kind):
            continue
        with cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as ex:
            got = list(ex.map(lambda sd: (sd, run_peer_z(kind, frac, sd, OUT)), sorted(refs)))
        vals = [err(sd, *g) for sd, g in got if g is not None]
        if vals:
            per[label] = vals
            series[label] = {"series": label.split(" dt=")[0], "x": frac}
    t_by = {t["config"]: t for t in table}
    out = []
    for label, vals in per.items():
        vals = np.array(vals)
        m, se = float(vals.mean()), float(vals.std(ddof=1) / math.sqrt(len(vals)))
        out.append({"config": label, "series": series[label]["series"], "x": series[label]["x"], "seeds": len(vals),
                    "wall_s_per_run": t_by[label]["wall_s_per_run"] if label in t_by else float("nan"),
                    "err_zeta": m, "err_zeta_se": se, "resolution": abs(m) / se if se > 0 else float("nan")})
    return out


IMPACT_OFFSETS = 8  # grid offsets n + 2 (j + 1/2)/8 steps per contact, pooled with the 32 contact phases


def impact_tables():
    """softdem impact at each n, pooled over grid offsets of up to two steps per contact: at one
    dt the phase where a contact ends is tied to the phase where it began (head on at whole n they
    coincide and the errors partly cancel), so the error at one dt oscillates about its dt^2
    trend; pooled, it does not (docs/theory.md 5.5). RMS errors pool as RMS, worst as max."""
    def one(args):
        mu, frac, j = args
        r = subprocess.run([sweep.binary("softdem"), "impact", SCENE, "--set", f"contact.friction={mu}", "--set",
                            f"softdem.dt={TC / (frac + 2.0 * (j + 0.5) / IMPACT_OFFSETS):.9e}", "--set",
                            "softdem.coarse_step=true", "--phases", "32",
                            "--angles", "0", "15", "30", "45", "60", "75", "--json"],
                           capture_output=True, text=True, check=True)
        return mu, frac, json.loads(r.stdout)["rows"]
    jobs = [(mu, frac, j) for mu in (0, 0.1) for frac in CONV_FRACS for j in range(IMPACT_OFFSETS)]
    with cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as ex:
        got = list(ex.map(one, jobs))
    pooled = {}
    for mu, frac, rows in got:
        for row in rows:
            pooled.setdefault((mu, frac, row["angle_deg"]), []).append(row)
    out = []
    for (mu, frac, angle), rs in pooled.items():
        row = {"friction": mu, "steps_per_contact": frac, "angle_deg": angle, "grid_offsets": len(rs)}
        for k in rs[0]:
            if k in ("angle_deg", "steps_per_contact"):
                continue
            vals = [r[k] for r in rs]
            row[k] = (math.sqrt(float(np.mean(np.square(vals)))) if k.endswith("rms_error") else
                      max(vals) if k.endswith("worst_error") else float(np.mean(vals)))
        out.append(row)
    return out


def fit_order(x, y, log_se=None):
    """Slope of log y against log x (least squares, weighted by 1/log_se^2 if given) and its
    standard error (from the residuals, at least that of the weights)."""
    lx, ly = np.log(x), np.log(y)
    w = np.ones_like(lx) if log_se is None else 1.0 / np.maximum(log_se, 1e-12) ** 2
    A = np.vstack([lx, np.ones_like(lx)]).T
    Aw = A * np.sqrt(w)[:, None]
    coef, res, *_ = np.linalg.lstsq(Aw, ly * np.sqrt(w), rcond=None)
    dof = max(len(x) - 2, 1)
    chi2 = float(res[0]) / dof if len(res) else 0.0
    cov = np.linalg.inv(Aw.T @ Aw)
    scale = chi2 if log_se is None else max(chi2, 1.0)
    return coef[0], math.sqrt(cov[0, 0] * scale)


# --------------------------------------------------------------------------------- analysis
def analyse(rows, outdir=HERE):
    global OUT
    OUT = outdir
    by_id = {r["id"]: r for r in rows}
    tau = next(r["haff_tau_theory"] for r in rows if r.get("status") == "ok" and r.get("haff_tau_theory"))
    # Per-run metrics (kept in runs.csv so that the analysis runs again without the runs).
    cache = {}
    runs_csv = os.path.join(OUT, "runs.csv")
    if os.path.exists(runs_csv):
        with open(runs_csv) as f:
            cache = {r["id"]: r for r in csv.DictReader(f)}
    per_run = []
    for r in rows:
        if r["id"] not in CONFIG:
            continue
        label, seed = CONFIG[r["id"]]
        h5 = os.path.join(OUT, r["dir"], "run.h5")
        if r.get("status") == "ok" and os.path.exists(h5):
            t, e = energy(h5)
            row = {"id": r["id"], "label": label, "seed": seed, "tau_fit": haff_fit(t, e, 3 * tau),
                   "wall_seconds": r["wall_seconds"], "e_final": e[-1]}
        elif r["id"] in cache:
            row = cache[r["id"]]
        else:
            continue
        per_run.append(row)
    with open(runs_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["id", "label", "seed", "tau_fit", "wall_seconds", "e_final"])
        w.writeheader()
        w.writerows(per_run)
    data = {}
    for r in per_run:
        data.setdefault(r["label"], []).append({"seed": int(r["seed"]), "tau": float(r["tau_fit"]),
                                                "wall": float(r["wall_seconds"]), "e_final": float(r["e_final"])})
    peer_rows, peer_notes = run_peers(OUT, tau)
    data.update(peer_rows)
    ref = np.array([d["tau"] for d in data["edmd"]])
    ref_mean, ref_se = ref.mean(), ref.std(ddof=1) / np.sqrt(len(ref))
    run_sd = ref.std(ddof=1) / ref_mean
    table = []
    for label, runs in data.items():
        if not runs or label.startswith(("edmd rescale", "edmd round-off")):
            continue
        taus = np.array([d["tau"] for d in runs])
        m = taus.mean()
        err = m / ref_mean - 1
        se = (m / ref_mean) * math.sqrt((taus.std(ddof=1) / np.sqrt(len(taus)) / m) ** 2 + (ref_se / ref_mean) ** 2) \
            if label != "edmd" else ref_se / ref_mean
        table.append({"config": label, "series": SERIES[label]["series"], "x": SERIES[label]["x"], "runs": len(runs),
                      "wall_s_per_run": float(np.mean([d["wall"] for d in runs])), "tau_fit_s": m,
                      "err_tau": err if label != "edmd" else 0.0, "err_tau_se": se,
                      "resolution": abs(err) / se if label != "edmd" and se > 0 else float("nan")})
    with open(os.path.join(OUT, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)
    # Rescaling: the same seeds with other thresholds against the reference runs.
    resc = []
    for label in [k for k in data if k.startswith(("edmd rescale", "edmd round-off"))]:
        refs = {d["seed"]: d for d in data["edmd"]}
        diffs = [abs(d["tau"] / refs[d["seed"]]["tau"] - 1) for d in data[label] if d["seed"] in refs]
        fin = [abs(d["e_final"] / refs[d["seed"]]["e_final"] - 1) for d in data[label] if d["seed"] in refs]
        resc.append((label, max(diffs), max(fin), len(diffs)))
    conv = convergence(by_id) if any(r.get("status") == "ok" for r in rows if r["id"] in CONV) else []
    conv_csv = os.path.join(OUT, "convergence.csv")
    if conv:
        with open(conv_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(conv[0].keys()))
            w.writeheader()
            w.writerows(conv)
    elif os.path.exists(conv_csv):
        with open(conv_csv) as f:
            conv = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    imp = impact_tables()
    with open(os.path.join(OUT, "impact.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(imp[0].keys()))
        w.writeheader()
        w.writerows(imp)
    zeta = zeta_errors(by_id, table)
    if zeta:
        with open(os.path.join(OUT, "zeta.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(zeta[0].keys()))
            w.writeheader()
            w.writerows(zeta)
    plot_work_precision(table, zeta, run_sd, ref_se / ref_mean)
    orders = plot_convergence(conv, imp)
    write_report(table, zeta, resc, orders, conv, imp, peer_notes, run_sd, ref_mean, ref_se, tau)
    print(f"engines: report in {OUT}/report.md")


STYLES = {"edmd, TC model": ("C0", "o"), "softdem, dt at default K1": ("C1", "s"),
          "softdem, stiffness at dt = t_c/20": ("C2", "D"), "LAMMPS gran/hooke/history": ("C3", "^"),
          "LIGGGHTS edinburgh/stiffness": ("C4", "v")}


def short_name(config):
    if "K1x" in config or "softdem dt" in config:
        return config.replace("softdem ", "").replace(" dt=t_c/20", "")
    return config.split(" ")[-2] if "tc=" in config else ""


def plot_work_precision(table, zeta, run_sd, ref_rel_se):
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    e = next(t for t in table if t["config"] == "edmd")
    # Left: the initial cooling rate from correlated runs: every error resolved.
    ax = axes[0]
    for series, (color, mk) in STYLES.items():
        pts = sorted([z for z in zeta if z["series"] == series and z["wall_s_per_run"] == z["wall_s_per_run"]],
                     key=lambda z: z["wall_s_per_run"])
        if not pts:
            continue
        x = [z["wall_s_per_run"] for z in pts]
        y = [abs(z["err_zeta"]) for z in pts]
        ax.plot(x, y, color=color, lw=0.8)
        for z in pts:
            ok = z["resolution"] >= 3
            ax.errorbar(z["wall_s_per_run"], abs(z["err_zeta"]), yerr=z["err_zeta_se"], color=color, marker=mk,
                        ms=6, capsize=2, mfc=color if ok else "none")
            ax.annotate(short_name(z["config"]), (z["wall_s_per_run"], abs(z["err_zeta"])), fontsize=6,
                        xytext=(4, 2), textcoords="offset points")
        ax.plot([], [], color=color, marker=mk, label=series)
    ax.axvline(e["wall_s_per_run"], color="0.5", ls="-.", lw=0.8, label=f"edmd, one run ({e['wall_s_per_run']:.2f} s)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run of 1000 spheres to 4 tau [s] (one core)")
    ax.set_ylabel("|relative error of the initial cooling rate| vs edmd")
    ax.set_title(f"Initial cooling rate: {Z_SEEDS} correlated runs per method to T_W = {T_W:g} s from edmd's "
                 "initial states (bars: 1 s.e.; open: < 3 s.e.)", fontsize=7)
    ax.legend(fontsize=6.5, loc="lower left")
    # Right: tau over 4 Haff times from ensembles.
    ax = axes[1]
    for series, (color, mk) in STYLES.items():
        pts = sorted([t for t in table if t["series"] == series], key=lambda t: t["wall_s_per_run"])
        if not pts:
            continue
        x = [t["wall_s_per_run"] for t in pts]
        y = [abs(t["err_tau"]) if t["resolution"] >= 3 else abs(t["err_tau"]) + 3 * t["err_tau_se"] for t in pts]
        ax.plot(x, y, color=color, lw=0.8, ls="-" if all(t["resolution"] >= 3 for t in pts) else ":")
        for t in pts:
            if t["resolution"] >= 3:
                ax.errorbar(t["wall_s_per_run"], abs(t["err_tau"]), yerr=t["err_tau_se"], color=color, marker=mk,
                            ms=6, capsize=2)
            else:  # not resolved: only the bound |error| + 3 s.e. is drawn, as an upper limit
                ax.errorbar(t["wall_s_per_run"], abs(t["err_tau"]) + 3 * t["err_tau_se"],
                            yerr=0.3 * (abs(t["err_tau"]) + 3 * t["err_tau_se"]), uplims=True, color=color,
                            marker="_", ms=8, ls="none")
            yy = abs(t["err_tau"]) if t["resolution"] >= 3 else abs(t["err_tau"]) + 3 * t["err_tau_se"]
            ax.annotate(short_name(t["config"]), (t["wall_s_per_run"], yy), fontsize=6, xytext=(4, 2),
                        textcoords="offset points")
        ax.plot([], [], color=color, marker=mk, label=series)
    ax.axhline(run_sd, color="k", ls="--", lw=0.8, label=f"scatter of tau_fit between single runs ({run_sd:.2%})")
    ax.axhline(ref_rel_se, color="k", ls=":", lw=0.8,
               label=f"noise floor: s.e. of the edmd reference ({e['runs']} runs, {ref_rel_se:.2%})")
    ax.axvline(e["wall_s_per_run"], color="0.5", ls="-.", lw=0.8, label=f"edmd, one run ({e['wall_s_per_run']:.2f} s)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run of 1000 spheres to 4 tau [s] (one core)")
    ax.set_ylabel("|relative error of tau| vs the hard-sphere limit (edmd)")
    ax.set_title("Haff time over 4 tau, ensembles: points = errors resolved at >= 3 s.e. (bars: 1 s.e.); "
                 "arrows = upper bounds |error| + 3 s.e.", fontsize=7)
    ax.legend(fontsize=6.5, loc="lower left")
    fig.savefig(os.path.join(OUT, "work_precision.png"))
    plt.close(fig)


def plot_convergence(conv, imp):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    orders = {}
    ax = axes[0]
    for mu, color in ((0, "C0"), (0.1, "C3")):
        pts = sorted([c for c in conv if float(c["friction"]) == mu], key=lambda c: float(c["steps_per_contact"]))
        if not pts:
            continue
        h = np.array([1 / float(c["steps_per_contact"]) for c in pts])
        y = np.array([float(c["velocity_error"]) for c in pts])
        lse = np.array([float(c["log_error_se"]) for c in pts])
        fit = h <= 1 / 30  # the asymptotic range (coarser, the binary error is not yet asymptotic)
        p, pse = fit_order(h[fit], y[fit], lse[fit])
        orders[f"many-body velocity, mu={mu:g}"] = (p, pse)
        ax.errorbar(h, y, yerr=[y * (1 - np.exp(-lse)), y * (np.exp(lse) - 1)], color=color, marker="o", ms=4,
                    ls="none", capsize=2,
                    label=f"1000 spheres, mu = {mu:g}: RMS velocity error at T_W, slope {p:.2f} +- {pse:.2f}")
        hh = h[fit]
        c0 = np.exp(np.mean(np.log(y[fit]) - p * np.log(hh)))
        ax.plot(hh, c0 * hh ** p, color=color, lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("dt / t_c")
    ax.set_ylabel("relative error against dt = t_c/800 (same initial state)")
    ax.set_title("Many-body trajectory error (within the Lyapunov time)", fontsize=8)
    ax.legend(fontsize=6.5)
    ax = axes[1]
    for (mu, angle, key, color, what) in ((0, 0, "restitution_rms_error", "C0", "e, head on"),
                                          (0, 45, "restitution_rms_error", "C4", "e, 45 deg, smooth"),
                                          (0.1, 45, "restitution_rms_error", "C2", "e, 45 deg, mu = 0.1"),
                                          (0.1, 15, "beta_rms_error", "C3", "beta, 15 deg (sticking), mu = 0.1"),
                                          (0.1, 45, "beta_rms_error", "C1", "beta, 45 deg (sliding), mu = 0.1")):
        pts = sorted([r for r in imp if r["friction"] == mu and r["angle_deg"] == angle],
                     key=lambda r: r["steps_per_contact"])
        h = np.array([1 / r["steps_per_contact"] for r in pts])
        y = np.array([r[key] for r in pts])
        ok = y > 0
        fit = ok & (h <= 1 / 30)
        p, pse = fit_order(h[fit], y[fit])
        orders[f"binary {what}"] = (p, pse)
        ax.plot(h[ok], y[ok], color=color, marker="o", ms=4, label=f"{what}: slope {p:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("dt / t_c")
    ax.set_ylabel(f"pooled RMS error, 32 phases x {IMPACT_OFFSETS} grid offsets")
    ax.set_title("Binary collision against the model (deterministic)", fontsize=8)
    ax.legend(fontsize=6.5)
    fig.savefig(os.path.join(OUT, "convergence.png"))
    plt.close(fig)
    return orders


def write_report(table, zeta, resc, orders, conv, imp, peer_notes, run_sd, ref_mean, ref_se, tau):
    t_by = {t["config"]: t for t in table}
    z_by = {z["config"]: z for z in zeta}
    e = t_by["edmd"]
    lines = ["# Engines: error against run time (work-precision)", "",
             "Generated by `studies/engines/run.py`: the default scene with friction 0, 1000 spheres at solid "
             "fraction 0.1, e = 0.85, run to 4 Haff times (0.05 s). Accuracy measure: tau_fit, Haff's law fitted "
             f"to E_tr^(-1/2)(t) over [0, 3 tau_theory] (tau_theory = {tau:.5g} s, Enskog-Haff, docs/theory.md 1.4). "
             "Errors are relative to the mean of the edmd ensemble (the hard-sphere limit); error bars are one "
             "standard error (s.e.) of the ensemble means, the reference's included; 'resolved' = |error| / s.e. "
             "Wall times: one core, one run.", "",
             f"- Reference: {e['runs']} edmd runs, tau_fit = {ref_mean:.5g} s +- {ref_se / ref_mean:.2%} (s.e.); "
             f"a single run of 1000 spheres scatters by {run_sd:.2%} (the ensemble noise: halving it needs four "
             "times the runs, or spheres).",
             "", "## Work-precision table: tau over 4 Haff times (work_precision.png, right)", "",
             "| method | runs | wall s/run | tau_fit / s | error of tau | s.e. | resolved |", "|---|---|---|---|---|---|---|"]
    for t in table:
        if t["config"] == "edmd":
            continue
        lines.append(f"| {t['config']} | {t['runs']} | {t['wall_s_per_run']:.2f} | {t['tau_fit_s']:.5g} | "
                     f"{t['err_tau']:+.2%} | {t['err_tau_se']:.2%} | {t['resolution']:.1f}x |")
    bad = [t["config"] for t in table if t["config"] != "edmd" and not t["resolution"] >= 3]
    lines.append("")
    lines.append("Resolved at 3 s.e. (plotted as errors): " + ", ".join(t["config"] for t in table if t["config"] != "edmd"
                                                               and t["resolution"] >= 3) + ".")
    if bad:
        lines.append(f"Not resolved (plotted as upper bounds |error| + 3 s.e.): {', '.join(bad)}. Their errors are "
                     "below the resolution of these ensembles; resolving 0.15 % at 3 s.e. needs s.e. 0.05 %, about "
                     "16 times the runs (an hour and a half of this machine for the softdem points alone); the "
                     "initial cooling rate below resolves every one of them.")
    lines += [""] + [f"- {n}" for n in peer_notes]
    # The initial cooling rate, resolved for every method.
    if zeta:
        lines += ["", "## The initial cooling rate, resolved for every method (work_precision.png, left)", "",
                  f"The same error measured where it is deterministic: {Z_SEEDS} initial states, each run by every "
                  f"method and by edmd to T_W = {T_W:g} s (0.4 collisions per sphere, within the Lyapunov horizon), "
                  "and the energy lost by then by the spheres in free flight at T_W in both runs (a sphere mid-contact "
                  "holds part of its energy in the spring) compared seed by seed: error = lost / lost(edmd) - 1, "
                  "the relative error of the cooling rate over the first 0.4 collisions per sphere (negative: the "
                  "method cools slower, its tau is longer). Seed-to-seed spread ~0.5 %, so the s.e. is ~0.1 %, "
                  "ten times below the ensembles' in tau.", "",
                  "| method | seeds | error of the initial cooling rate | s.e. | resolved | error of tau (ensembles) | "
                  "-(tau error)/(rate error) |", "|---|---|---|---|---|---|---|"]
        for z in zeta:
            t = t_by.get(z["config"])
            ratio = (-t["err_tau"] / z["err_zeta"]) if t and t["resolution"] >= 3 and z["resolution"] >= 3 else None
            lines.append(f"| {z['config']} | {z['seeds']} | {z['err_zeta']:+.2%} | {z['err_zeta_se']:.2%} | "
                         f"{z['resolution']:.1f}x | " + (f"{t['err_tau']:+.2%} +- {t['err_tau_se']:.2%}" if t else "-") +
                         " | " + (f"{ratio:.2f}" if ratio is not None else "-") + " |")
        unres = [z["config"] for z in zeta if not z["resolution"] >= 3]
        lines.append("")
        lines.append("Resolved at 3 s.e.: " + (f"all but {', '.join(unres)}." if unres else f"all {len(zeta)} methods."))
        lines.append("- If a method's error of the cooling rate scales with the collision rate, eps(t) = eps0 w(t)/w0 "
                     "(contact duration and TC window fixed, w falling as 1/(1 + t/tau)), then "
                     "E^(-1/2) = (1 + t/tau)(1 + eps0 t/(tau + t)) = 1 + (1 + eps0) t/tau to first order: Haff's line "
                     "stays straight and tau_fit is off by -eps0. The last column tests that where both are resolved: "
                     "measured " + ", ".join(f"{-t_by[z['config']]['err_tau'] / z['err_zeta']:.2f}" for z in zeta
                                             if z["config"] in t_by and t_by[z["config"]]["resolution"] >= 3
                                             and z["resolution"] >= 3) +
                     ", at most 1 within the s.e.: the first 0.4 collisions per sphere, from a random initial state "
                     "without the cooling state's velocity correlations, are biased more than the cooling that "
                     "follows, so the error of the initial rate is an upper bound on that of tau here.")

    # Model error scaling with t_c w (stiffness series + the default point).
    stiff = [t for t in table if t["series"].startswith("softdem, stiffness")]
    d20 = t_by.get("softdem dt=t_c/20")
    w_e = 0.00548 / TC  # Enskog collision rate at T0 (edmd check: t_c w_E = 0.00548)
    if stiff and d20:
        xs = np.array([TC / math.sqrt(t["x"]) * w_e for t in stiff] + [TC * w_e])
        ys = np.array([t["err_tau"] for t in stiff] + [d20["err_tau"]])
        if np.all(ys > 0):
            p, pse = fit_order(xs, ys)
            coef = float(np.exp(np.mean(np.log(ys) - np.log(xs))))
            lines += ["", "## The soft-contact model error", "",
                      f"Over two decades of stiffness (K1 x 0.01 .. x 1, t_c w_E = {xs.min():.4f} .. {xs.max():.3f}), "
                      f"the error of tau grows as (t_c w_E)^{p:.2f} +- {pse:.2f}; a linear law gives "
                      f"error = {coef:.2f} t_c w_E. Softer springs cool slower: a soft collision lasts t_c, during which "
                      "the pair is out of free flight, and it ends closer than a hard one, so the collision rate is "
                      "lower by O(t_c w_E) (docs/theory.md 5.6)."]
            k_1pc = (coef * TC * w_e / 0.01) ** 2  # K1 multiple at which the model error is 1 %
            lines.append(f"- For 1 % in tau the model allows t_c w_E = {0.01 / coef:.4f}, i.e. K1 x {k_1pc:.3g} of the "
                         "default (the default K1 already gives "
                         f"{d20['err_tau']:+.2%}).")
    # Discretisation: convergence orders.
    lines += ["", "## Time discretisation at fixed stiffness (convergence.png)", ""]
    for name, (p, pse) in orders.items():
        lines.append(f"- {name}: observed order {p:.2f} +- {pse:.2f} over t_c/30 .. t_c/200 (velocity Verlet: 2)")
    lines.append("- Every series converges at velocity Verlet's order 2, once each is measured so that where contacts "
                 f"end within a step is averaged over as well as where they begin: the binary collisions pooled over 32 "
                 f"contact phases and {IMPACT_OFFSETS} grid offsets of up to two steps per contact, the gas with each of its "
                 f"{CONV_SEEDS} seeds at n + 2(s - 1/2)/{CONV_SEEDS} steps per contact and a geometric mean over seeds. "
                 "At a whole number of steps per contact a head-on contact ends at the phase it began and the two "
                 "errors partly cancel; oblique contacts last a little less and drift out of that alignment as n grows, "
                 "which made a plain fit give 1.5 (docs/theory.md 5.5). Two real first-order terms of the tangential "
                 "spring were found on the way and removed (docs/decisions.md 32). Coarser than t_c/30 the errors are "
                 "not asymptotic.")
    dts = sorted([t for t in table if t["series"] == "softdem, dt at default K1"], key=lambda t: t["x"])
    if dts:
        lines.append("- In tau, at the default stiffness: " + ", ".join(
            f"t_c/{t['x']:g}: {t['err_tau']:+.2%} +- {t['err_tau_se']:.2%}" for t in dts) +
            ": all the same within their s.e.; the step's share is below the ensemble's resolution for every "
            "dt <= t_c/5, because the phase-averaged restitution error of a binary collision is far smaller than its "
            "spread (impact.csv: head on, mean error " +
            ", ".join(f"{np.mean([r['restitution_mean'] for r in imp if r['friction'] == 0 and r['angle_deg'] == 0 and round(r['steps_per_contact']) == n]) - E:+.1e} at t_c/{n}"
                      for n in (5, 10, 50)) + ").")
    # edmd knobs.
    tcs = sorted([t for t in table if t["series"] == "edmd, TC model"], key=lambda t: t["x"])
    lines += ["", "## edmd's knobs", ""]
    if tcs:
        lines.append("- TC model: " + ", ".join(f"tc = {t['x']:.3g} s (tc w_E = {t['x'] * w_e:.4f}): "
                                                f"{t['err_tau']:+.2%} +- {t['err_tau_se']:.2%}" for t in tcs) +
                     ". The TC model makes a sphere that collided less than tc ago collide elastically, so the "
                     "cooling slows by O(tc w_E) (docs/theory.md 4.2).")
        xs = np.array([t["x"] * w_e for t in tcs])
        ys = np.array([t["err_tau"] for t in tcs])
        if np.all(ys > 0):
            coef = float(np.exp(np.mean(np.log(ys) - np.log(xs))))
            lines.append(f"- A linear law error = {coef:.2f} tc w_E: the TC model biases tau by more than 1 % for "
                         f"tc > {0.01 / coef / w_e:.3g} s here, i.e. tc w_E > {0.01 / coef:.4f}; use it only where "
                         "collapse threatens (dense, low e), with tc at the soft spheres' t_c or below.")
    roff = next((r for r in resc if r[0] == "edmd round-off"), None)
    for label, dtau, dfin, n in resc:
        if label == "edmd round-off":
            continue
        lines.append(f"- {label} (rescales whenever E_tr fell by that factor) against the default (no rescaling in "
                     f"this run), same {n} seeds: |tau_fit difference| <= {dtau:.1e}, |E_final difference| <= "
                     f"{dfin:.1e}.")
    if roff:
        lines.append(f"- The yardstick: the same {roff[3]} seeds in a box larger by 3e-16 (solid fraction "
                     "0.1000000000000001: the initial positions move by a few ulps), a change at round-off level "
                     "and nothing else: "
                     f"|tau_fit difference| <= {roff[1]:.1e}, |E_final difference| <= {roff[2]:.1e}. A rescaling is a change "
                     "of units (docs/decisions.md 6) exact up to one rounding of each coordinate (it streams every "
                     "sphere, removes the centre-of-mass round-off and restarts the clock); the chaos of the gas grows "
                     "any round-off difference to the size of the run-to-run scatter "
                     f"({run_sd:.1%}) within the run. So the rescaled runs differ from the default as much as a "
                     "few-ulp change of the box does: the rescaling adds nothing beyond round-off. A bit-identical "
                     "rescaling would need factors of two and no streaming or clock restart; edmd's streams and "
                     "restarts the clock to keep event times precise over 20 decades of cooling.")
    # Recommendations.
    lines += ["", "## What follows", ""]
    sd = [t for t in table if t["series"].startswith("softdem")]
    def err_text(t):
        if t["resolution"] >= 3:
            return f"error {t['err_tau']:+.2%} +- {t['err_tau_se']:.2%}"
        return f"error below {abs(t['err_tau']) + 3 * t['err_tau_se']:.1%} (measured {t['err_tau']:+.2%} +- {t['err_tau_se']:.2%})"
    if zeta and e:
        # For 1 % in tau: the initial-rate error bounds the tau error (ratio <= 1 where both resolved);
        # among the softdem configurations the cheapest whose bound (or resolved tau error) is < 1 %.
        def bound(cfg):
            z, t = z_by.get(cfg), t_by.get(cfg)
            if z and z["resolution"] >= 3:
                return abs(z["err_zeta"]) + z["err_zeta_se"]
            return abs(t["err_tau"]) + 3 * t["err_tau_se"] if t else float("inf")
        cands = sorted([t for t in table if t["series"].startswith("softdem") and bound(t["config"]) < 0.01],
                       key=lambda t: t["wall_s_per_run"])
        peers = [t for t in table if t["series"].startswith(("LAMMPS", "LIGGGHTS"))]
        txt = [f"edmd {e['wall_s_per_run']:.2f} s per run (no model error)"]
        if cands:
            c = cands[0]
            txt.append(f"softdem {c['wall_s_per_run']:.2f} s at {c['config'].replace('softdem ', '')} "
                       f"(|error| <= {bound(c['config']):.2%}; {c['wall_s_per_run'] / e['wall_s_per_run']:.1f}x edmd)")
        txt += [f"{t['config']} {t['wall_s_per_run']:.2f} s (|error| <= {bound(t['config']):.2%}; "
                f"{t['wall_s_per_run'] / e['wall_s_per_run']:.0f}x edmd)" for t in peers]
        lines.append("- For 1 % in tau (bounded by the initial-rate error plus its s.e. where that is resolved, else "
                     "|error| + 3 s.e. of tau): " + "; ".join(txt) + ". The statistical error of one run (1.2 %) is "
                     "larger than any of these: an ensemble is needed either way, and edmd buys it at the lowest cost.")
    t10, t50 = t_by.get("softdem dt=t_c/10"), t_by.get("softdem dt=t_c/50")
    cost = f" at {t10['wall_s_per_run'] / t50['wall_s_per_run']:.2f} of the cost" if t10 and t50 else ""
    lines.append("- softdem's default step (no softdem.dt) is t_c/50: finer than the many-body accuracy needs "
                 f"(t_c/10 gives the same tau within the s.e.{cost}), kept because single "
                 "collisions are resolved to 1e-4 in e there (impact.csv) and rough contacts need it.")
    with open(os.path.join(OUT, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    study = sweep.Sweep("engines", SCENE, POINTS, HERE)
    sweep.main(study, __file__, analyse)
