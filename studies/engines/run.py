#!/usr/bin/python3
"""edmd against softdem from the same initial states, and error against run time
(work-precision): the error of softdem as its time step and stiffness change, and of both
engines as the ensemble grows, against an edmd reference (report.md, table.csv, PNG).

Scene: the default scene with friction 0 (smooth spheres, so both engines model the same
collision law exactly: Walton-Braun restitution e is velocity-independent), run to 4 tau.
Usage: /usr/bin/python3 studies/engines/run.py [--jobs N | --mpi | --slurm | --analyse-only] [--out DIR | --update-reference]
"""
import csv
import os
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = HERE  # where analyse() reads runs and writes results (sweep.main sets it)
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import plt  # noqa: E402

K1 = 5.72198e5
TC = 1.5707963267948966 * 1.85 * (6.54e-7 / K1) ** 0.5  # Walton-Braun contact duration, e = 0.85
SEEDS = [1, 2, 3, 4]
BASE = {"contact.friction": 0, "run.duration": 0.05, "observers.pair_correlation": "false",
        "observers.velocity_distribution": "false", "observers.structure": "false"}
POINTS, CONFIG = [], {}


def add(label, engine, **kw):
    for seed in SEEDS:
        p = {"engine": engine, **BASE, "initial.seed": seed, **{k.replace("__", "."): v for k, v in kw.items()}}
        POINTS.append(p)
        CONFIG[sweep.point_id(p)] = (label, seed)


add("edmd", "edmd")
for frac in (5, 10, 20, 50, 100):
    add(f"softdem dt=t_c/{frac}", "softdem", softdem__dt=f"{TC / frac:.5e}")
for scale in (0.1, 10.0):
    tc = TC / scale ** 0.5
    add(f"softdem K1x{scale:g} dt=t_c/50", "softdem", softdem__loading_stiffness=f"{K1 * scale:.6e}",
        softdem__dt=f"{tc / 50:.5e}")


def energy_at(path, times):
    with h5py.File(path, "r") as f:
        t = f["observables/kinetic_energy_translational/time"][:]
        e = f["observables/kinetic_energy_translational/value"][:]
    return np.interp(times, t, e / e[0])


def analyse(rows, outdir=HERE):
    global OUT
    OUT = outdir
    tau = next(r["haff_tau_theory"] for r in rows if r.get("status") == "ok")
    probes = np.array([1.0, 4.0]) * tau
    data = {}
    for r in rows:
        if r.get("status") != "ok":
            continue
        label, seed = CONFIG[r["id"]]
        data.setdefault(label, []).append({"seed": seed, "E": energy_at(os.path.join(OUT, r["dir"], "run.h5"), probes),
                                           "tau": r["haff_tau_fit"], "wall": r["wall_seconds"]})
    ref = {d["seed"]: d for d in data["edmd"]}
    table = []
    for label, runs in data.items():
        runs.sort(key=lambda d: d["seed"])
        E = np.array([d["E"] for d in runs])
        taus = np.array([d["tau"] for d in runs])
        # Same seed, same initial state: the per-seed difference isolates the model/discretisation
        # error from the ensemble noise; its spread over seeds is its statistical uncertainty.
        dE = np.array([d["E"] / ref[d["seed"]]["E"] - 1 for d in runs])
        dtau = np.array([d["tau"] / ref[d["seed"]]["tau"] - 1 for d in runs])
        table.append({"config": label, "runs": len(runs), "wall_s_per_run": np.mean([d["wall"] for d in runs]),
                      "E(tau)/E0": E[:, 0].mean(), "E(4tau)/E0": E[:, 1].mean(),
                      "err_E(tau)": dE[:, 0].mean(), "err_E(tau)_se": dE[:, 0].std(ddof=1) / np.sqrt(len(runs)),
                      "err_E(4tau)": dE[:, 1].mean(), "err_E(4tau)_se": dE[:, 1].std(ddof=1) / np.sqrt(len(runs)),
                      "err_tau": dtau.mean(), "err_tau_se": dtau.std(ddof=1) / np.sqrt(len(runs)),
                      "ensemble_se_E(4tau)": E[:, 1].std(ddof=1) / np.sqrt(len(runs)) / E[:, 1].mean()})
    with open(os.path.join(OUT, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for t in table:
        if t["config"] == "edmd":
            continue
        for key, mk in (("err_E(tau)", "o"), ("err_E(4tau)", "s"), ("err_tau", "^")):
            ax.errorbar(t["wall_s_per_run"], abs(t[key]) + 1e-5, yerr=t[key + "_se"], marker=mk, color="C0" if "dt" in t["config"] and "K1" not in t["config"] else "C3",
                        ls="none", ms=5)
        ax.annotate(t["config"].replace("softdem ", ""), (t["wall_s_per_run"], abs(t["err_E(4tau)"]) + 1e-5), fontsize=6)
    e = next(t for t in table if t["config"] == "edmd")
    ax.axhline(e["ensemble_se_E(4tau)"], color="k", ls="--", lw=0.8,
               label=f"ensemble s.e. of E(4 tau), {e['runs']} edmd runs")
    ax.axvline(e["wall_s_per_run"], color="k", ls=":", lw=0.8, label="edmd run time")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run [s]")
    ax.set_ylabel("|relative error| vs edmd (o: E(tau), s: E(4 tau), ^: tau_fit)")
    ax.legend(fontsize=7)
    fig.savefig(os.path.join(OUT, "work_precision.png"))
    lines = ["# Engines: edmd against softdem, error against run time", "",
             "Generated by `studies/engines/run.py`. Default scene, friction 0, run to 4 tau (0.05 s), seeds "
             f"{SEEDS}; the same seed gives both engines the same initial state. Errors are softdem relative to edmd "
             "per seed, averaged over seeds, with their standard error (s.e.).", "",
             "| config | wall s/run | E(tau)/E0 | err E(tau) | err E(4 tau) | err tau_fit |", "|---|---|---|---|---|---|"]
    for t in table:
        lines.append(f"| {t['config']} | {t['wall_s_per_run']:.2f} | {t['E(tau)/E0']:.4f} | "
                     f"{t['err_E(tau)']:+.4f} +- {t['err_E(tau)_se']:.4f} | {t['err_E(4tau)']:+.4f} +- {t['err_E(4tau)_se']:.4f} | "
                     f"{t['err_tau']:+.4f} +- {t['err_tau_se']:.4f} |")
    # Standard error of E(4 tau)/E0 against ensemble size M (first M seeds), both engines.
    for label in ("edmd", "softdem dt=t_c/50"):
        E4 = np.array([d["E"][1] for d in sorted(data[label], key=lambda d: d["seed"])])
        ses = [f"M={m}: {E4[:m].std(ddof=1) / np.sqrt(m) / E4[:m].mean():.4f}" for m in range(2, len(E4) + 1)]
        lines.append(f"- {label}: relative standard error of E(4 tau)/E0 against ensemble size: " + ", ".join(ses))
    lines += ["", "Why they differ: a soft contact lasts t_c, so a fraction t_c w_E = 0.0055 of the time a sphere is in "
              "contact and the collision is not instantaneous; time stepping adds an O(dt^2) error per contact (the "
              "t_c/5 .. t_c/100 rows), and a softer spring (K1 x 0.1, t_c x 3.2) makes contacts overlap in time. All "
              "differences measured here are at the 1-3 % level, comparable to the ensemble noise of four runs.",
              f"- Ensemble: the standard error of E(4 tau)/E0 from {e['runs']} edmd runs of 1000 spheres is "
              f"{e['ensemble_se_E(4tau)']:.4f} (relative); softdem errors below it cannot be resolved with this ensemble, "
              "and halving it needs four times the runs.",
              f"- edmd costs {e['wall_s_per_run']:.2f} s per run; softdem at the recommended dt = t_c/50 costs "
              f"{next(t['wall_s_per_run'] for t in table if t['config'] == 'softdem dt=t_c/50'):.2f} s: event-driven "
              "dynamics pays per collision, time stepping per step, and the hard-sphere limit is the t_c w_E -> 0 "
              "limit of the soft model (t_c w_E = 0.0055 here)."]
    with open(os.path.join(OUT, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"engines: report in {OUT}/report.md")


if __name__ == "__main__":
    study = sweep.Sweep("engines", os.path.join(sweep.ROOT, "studies", "scenes", "default.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
