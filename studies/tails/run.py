#!/usr/bin/python3
"""The high-speed tails of the velocity distribution, driven and cooling (docs/theory.md 10.5).

Smooth spheres at e = 0.3 (where the tails separate from the Maxwellian within 6 decades: the
crossover to the asymptotic forms lies at c ~ A^2 = 3.6 driven and c ~ A = 4 cooling), N = 1000,
phi = 0.02 (box side 0.39 of the critical size of the shear instability, so the cooling state
stays homogeneous), edmd. Each run adds |v - u|/sqrt(2T/m) of every sphere to the tails
histogram (observers.velocity_tails) at every sample and at the tallies between samples,
~0.3 collisions per particle apart:

- driven (white noise, steady velocity std 1 m/s by the driven Enskog theory): 8 seeds of 125 s
  (~36000 collisions per particle each), tallied after 1 s;
- cooling (the homogeneous cooling state): 128 seeds of 1000 collisions per particle each (the
  temperature falls by ~1e-135, within double precision), tallied after ~20 collisions per
  particle, when the scaled distribution has relaxed (a2 reaches its HCS value in ~10).

The pooled f(c) (~1e9 speeds per state) on one log plot with the Maxwellian, the first Sonine
correction and the two predicted tail forms, exp(-A c^{3/2}) driven and exp(-A c) cooling, with
van Noije & Ernst's A (theory.md 10.5) and amplitudes fitted over the tail.

Usage: /usr/bin/python3 studies/tails/run.py [--jobs N | --analyse-only] [--out DIR | --update-reference]
Cost on 2 cores: ~10 min.
"""
import csv
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import plt  # noqa: E402

E = 0.3
# studies/tails/scene.toml holds what the points share (e, phi, the histogram's range and bins).
DRIVEN_SEEDS, COOLING_SEEDS = 8, 128
N = 1000  # the base scene's count
GROUPS = 8  # groups of runs whose scatter gives the fits' statistical errors


def points():
    p = []
    for seed in range(1, DRIVEN_SEEDS + 1):
        p.append({"engine": "edmd", "thermostat.kind": "white_noise", "run.duration": 125,
                  "output.sampling": "linear", "output.energy_samples": 12500, "observers.tallies_per_sample": 10,
                  "observers.tails_from": 1, "observers.structure": "false", "initial.seed": seed})
    for seed in range(1, COOLING_SEEDS + 1):
        # Log-spaced samples ~2 per collision per particle late in the run; 4 tallies each.
        p.append({"engine": "edmd", "run.collisions_per_particle": 1000, "output.energy_samples": 2000,
                  "observers.tallies_per_sample": 4, "observers.tails_from": 0.5, "initial.seed": seed})
    return p


POINTS = points()


def state(p):
    return "driven" if "thermostat.kind" in p else "cooling"


def load(outdir, p):
    import h5py
    d = os.path.join(outdir, "runs", p["engine"], sweep.point_id(p))
    try:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
    except OSError:
        return None
    if s.get("status") != "ok":
        return None
    with h5py.File(os.path.join(d, "run.h5"), "r") as f:
        o = f["observables"]
        counts = o["tail_counts/value"][-1]
        tallies = o["tail_tallies/value"][-1]
        edges = f["parameters/tail_edges"][:]
        a2 = o["sonine_a2/value"][:]
        a2_t = o["sonine_a2/time"][:]
        frac = o["density_fluctuation/value"][:] if "density_fluctuation" in o else None
    keep = a2_t >= float(p["observers.tails_from"])
    st = s.get("steady")
    t_ratio = st["temperature"]["mean"] / st["temperature"]["theory"] if st else float("nan")
    return {"counts": counts, "speeds": tallies * N, "edges": edges, "a2": float(np.mean(a2[keep])), "summary": s,
            "density_fluctuation": None if frac is None else float(np.max(frac[keep])), "t_ratio": t_ratio}


def sonine_a2(e, driven):
    num = 16 * (1 - e) * (1 - 2 * e * e)
    return num / (241 - 177 * e + 30 * e * e * (1 - e)) if driven else num / (81 - 17 * e + 30 * e * e * (1 - e))


def tail_a(e, driven):
    """van Noije & Ernst's A (theory.md 10.5; common/analysis/theory.cpp tail_coefficient_*)."""
    mu2 = math.sqrt(2 * math.pi) * (1 - e * e) * (1 + 3 * sonine_a2(e, driven) / 16)
    return 2 / 3 * math.sqrt(6 * math.pi / mu2) if driven else 3 * math.pi / mu2


def fit_amplitude(c, f, err, power, a):
    """ln B of f = B exp(-a c^power), weighted least squares in ln f (A fixed by theory)."""
    y, w = np.log(f) + a * c**power, (f / err) ** 2
    return float(np.sum(w * y) / np.sum(w))


def fit_free(c, f, err, power):
    """(ln B, A) of f = B exp(-A c^power) fitted freely, with A's standard error."""
    w = (f / err) ** 2
    x = c**power
    W, X, Y = np.sum(w), np.sum(w * x), np.sum(w * np.log(f))
    XX, XY = np.sum(w * x * x), np.sum(w * x * np.log(f))
    det = W * XX - X * X
    slope = (W * XY - X * Y) / det
    return (Y - slope * X) / W, -slope, math.sqrt(W / det)


def fit_power(c, f, n):
    """The exponent p (0.005 grid) and A of f = B exp(-A c^p) fitted freely, weights the counts."""
    best = None
    for p in np.arange(0.6, 2.2, 0.005):
        x = np.vstack([np.ones(len(c)), -c**p]).T * np.sqrt(n)[:, None]
        sol = np.linalg.lstsq(x, np.log(f) * np.sqrt(n), rcond=None)[0]
        res = float(np.sum(n * (np.log(f) - sol[0] + sol[1] * c**p) ** 2))
        if best is None or res < best[0]:
            best = (res, float(p), float(sol[1]))
    return best[1], best[2]


def analyse(rows, outdir=HERE):
    pooled = {}
    for p in POINTS:
        r = load(outdir, p)
        if r is None:
            continue
        k = state(p)
        q = pooled.setdefault(k, {"counts": 0, "speeds": 0, "runs": 0, "a2": [], "edges": r["edges"], "wall": 0.0,
                                  "rho": [], "cpp": 0.0})
        q["counts"] = q["counts"] + r["counts"]
        q.setdefault("per_run", []).append((r["counts"], r["speeds"]))
        q["speeds"] += r["speeds"]
        q["runs"] += 1
        q["a2"].append(r["a2"])
        q.setdefault("t_ratio", []).append(r["t_ratio"])
        q["wall"] += r["summary"]["wall_seconds"]
        q["cpp"] += r["summary"]["collisions_per_particle"]
        if r["density_fluctuation"] is not None:
            q["rho"].append(r["density_fluctuation"])
    if not pooled:
        print(f"tails: no finished runs in {outdir}/runs to analyse (run the study first)")
        return
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    style = {"driven": ("tab:red", 1.5, "exp(-A c^{3/2})"), "cooling": ("tab:blue", 1.0, "exp(-A c)")}
    table, lines = [], []
    for k, q in pooled.items():
        edges = q["edges"]
        lo, hi = edges[:-1], edges[1:]
        c = 0.5 * (lo + hi)
        shell = 4 * math.pi / 3 * (hi**3 - lo**3)
        n = q["counts"]
        f = n / (q["speeds"] * shell)
        err = np.sqrt(np.maximum(n, 1)) / (q["speeds"] * shell)
        maxwell = math.pi**-1.5 * np.exp(-c * c)
        a2 = float(np.mean(q["a2"]))
        x = c * c
        sonine = maxwell * (1 + a2 * (x * x / 2 - 5 * x / 2 + 15 / 8))
        color, power, form = style[k]
        a_theory = tail_a(E, k == "driven")
        # The tail window: from c = 2.5 (f/f_M > 2 in both states) to the last bin with 20 counts.
        last = int(np.max(np.nonzero(n >= 20)))
        win = (c >= 2.5) & (np.arange(len(c)) <= last)
        ln_b = fit_amplitude(c[win], f[win], err[win], power, a_theory)
        ln_b_free, a_free, a_poisson = fit_free(c[win], f[win], err[win], power)
        # The statistical error from the scatter of 8 groups of runs (tallies of one run are
        # correlated, so the Poisson error above is a lower bound), and the window's effect.
        groups = np.array_split(np.arange(len(q["per_run"])), GROUPS)
        a_groups = []
        for g in groups:
            ng = sum(q["per_run"][i][0] for i in g)
            sg = sum(q["per_run"][i][1] for i in g)
            fg, eg = ng / (sg * shell), np.sqrt(np.maximum(ng, 1)) / (sg * shell)
            wg = win & (ng > 0)
            a_groups.append(fit_free(c[wg], fg[wg], eg[wg], power)[1])
        a_err = float(np.std(a_groups, ddof=1) / math.sqrt(len(a_groups)))
        pw = (c >= 2.5) & (c <= 4.25) & (n >= 20)
        p_free, _ = fit_power(c[pw], f[pw], n[pw].astype(float))
        a_late = fit_free(c[win & (c >= 3.5)], f[win & (c >= 3.5)], err[win & (c >= 3.5)], power)[1]
        ok = n > 0
        decades = math.log10(np.max(f[ok]) / np.min(f[ok]))
        label = f"{k}: {q['runs']} runs, {q['speeds']:.2e} speeds"
        for ax in axes:
            ax.errorbar(c[ok], f[ok], yerr=err[ok], fmt=".", ms=3, color=color, label=label)
        cc = np.linspace(1.5, c[last] + 0.5, 100)
        axes[0].plot(cc, np.exp(ln_b - a_theory * cc**power), "--", color=color, lw=1.2,
                     label=f"{form}, A = {a_theory:.3f} (van Noije & Ernst 1998, theory.md 10.5)")
        axes[1].plot(c[ok], sonine[ok], ":", color=color, lw=1.2,
                     label=f"Maxwellian x (1 + a2 S2(c^2)), {k} a2 = {a2:.3f} (measured)")
        table.append({"state": k, "runs": q["runs"], "speeds": int(q["speeds"]), "decades": decades,
                      "c_max": float(c[ok][-1]), "a2_measured": a2, "a2_theory": sonine_a2(E, k == "driven"),
                      "A_theory": a_theory, "A_fit": a_free, "A_fit_error": a_err, "A_fit_poisson_error": a_poisson,
                      "A_fit_from_3.5": a_late, "power_fit": p_free,
                      "fit_from": 2.5, "fit_to": float(c[last]), "f_over_maxwell_at_3.5":
                      float(f[np.argmin(abs(c - 3.525))] / maxwell[np.argmin(abs(c - 3.525))]),
                      "max_density_fluctuation": max(q["rho"]) if q["rho"] else float("nan"),
                      "collisions_per_particle": q["cpp"], "T_over_theory": float(np.mean(q["t_ratio"])),
                      "wall_s": q["wall"]})
        for b in range(len(c)):
            lines.append({"state": k, "c_low": lo[b], "c_high": hi[b], "counts": int(n[b]), "f": f[b],
                          "f_error": err[b], "maxwellian": maxwell[b]})
    cc = np.linspace(0, 6, 200)
    for ax in axes:
        ax.plot(cc, math.pi**-1.5 * np.exp(-cc * cc), "k-", lw=1, label="Maxwellian pi^{-3/2} exp(-c^2)")
        ax.set_yscale("log")
        ax.set(xlabel="c = |v - u| / sqrt(2T/m)", ylabel="f(c)", ylim=(1e-10, 1), xlim=(0, 6))
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_title("tails: the predicted asymptotic forms")
    axes[1].set_title("bulk: the first Sonine correction")
    fig.suptitle(f"edmd, smooth spheres, e = {E}, N = 1000, phi = 0.02: white-noise driven and homogeneous cooling")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "tails.png"), dpi=110)
    plt.close(fig)
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    with open(os.path.join(outdir, "distribution.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(lines[0]))
        w.writeheader()
        for r in lines:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("# The high-speed tails of f(c), driven and cooling\n\n")
        f.write(f"Generated by `studies/tails/run.py` (numbers from this run; docs/theory.md 10.5). edmd, smooth "
                f"spheres, e = {E}, N = 1000, phi = 0.02; each state's histogram pooled over its runs "
                "(`tails.png`, the pooled f(c) with Poisson errors in `distribution.csv`).\n\n")
        f.write("| state | runs | speeds | decades of f | a2 (theory) | A theory | A fitted, c from 2.5 (to) | "
                "A fitted, c from 3.5 | exponent p fitted, c = 2.5..4.25 (form) | f/f_M at c = 3.5 | "
                "max density fluctuation | wall s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in table:
            f.write(f"| {r['state']} | {r['runs']} | {r['speeds']:.3g} | {r['decades']:.1f} | {r['a2_measured']:.4f} "
                    f"({r['a2_theory']:.4f}) | {r['A_theory']:.3f} | {r['A_fit']:.3f} +- {r['A_fit_error']:.3f} "
                    f"({r['fit_to']:.2f}) | {r['A_fit_from_3.5']:.3f} | {r['power_fit']:.3f} "
                    f"({'3/2' if r['state'] == 'driven' else '1'}) | {r['f_over_maxwell_at_3.5']:.2f} | "
                    f"{'-' if math.isnan(r['max_density_fluctuation']) else format(r['max_density_fluctuation'], '.3f')} | "
                    f"{r['wall_s']:.0f} |\n")
        by = {r["state"]: r for r in table}
        if "driven" in by and "cooling" in by:
            d, c_ = by["driven"], by["cooling"]
            f.write(f"\nCooling: the fitted A is {c_['A_fit'] / c_['A_theory']:.3f} of the theory's from c = 2.5 and "
                    f"{c_['A_fit_from_3.5'] / c_['A_theory']:.3f} from c = 3.5, and the free exponent "
                    f"{c_['power_fit']:.3f} is still coming down toward 1. Driven: the exponent is "
                    f"{d['power_fit']:.3f} against 3/2, and A is {d['A_fit'] / d['A_theory']:.3f} of the theory's "
                    f"from c = 2.5 and {d['A_fit_from_3.5'] / d['A_theory']:.3f} from c = 3.5, with a2 at "
                    f"{d['a2_measured'] / d['a2_theory']:.2f} of van Noije & Ernst's and the steady temperature at "
                    f"{d['T_over_theory']:.4f} of Enskog's (1.08 at phi = 0.1, studies/driven, where correlations "
                    "grow). Before issue 33 the thermostat kicked random pairs, a Poisson number of kicks per sphere "
                    "(docs/theory.md 10.1): that made this driven tail 5 % fatter (A 0.949 of the theory's) and its "
                    "a2 19 % larger, which this report then put down to correlations.\n")
        f.write("\nA is the coefficient of the asymptotic form (exp(-A c^{3/2}) driven, exp(-A c) cooling) from the "
                "Boltzmann-Enskog loss term against the drift (cooling) or the velocity diffusion (driven) of the "
                "scaled equation, with the first-Sonine cooling rate. The fitted A is the same form's coefficient "
                "fitted freely (weighted least squares in ln f) over the window, its error the scatter of "
                f"{GROUPS} groups of runs (the Poisson error alone is ~0.001: tallies of one run are correlated); the forms hold asymptotically, with prefactors in c the "
                "derivation drops, so at c < 6 the fit measures how far the tail has come toward them; the exponent "
                "p of f = B exp(-A c^p) fitted freely (p on a 0.005 grid) shows which form each tail takes. The "
                "density fluctuation (variance/mean of cell counts, 1 for an ideal gas) shows the cooling runs "
                "stayed homogeneous.\n")
    print(json.dumps({"states": len(table)}))


if __name__ == "__main__":
    study = sweep.Sweep("tails", os.path.join(HERE, "scene.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
