#!/usr/bin/python3
"""The homogeneous cooling state of binary mixtures: the temperature ratio T_1/T_0 against the mass
ratio and the size ratio, for two restitutions, with Garzo & Dufty's prediction (docs/theory.md 11.3).

500 + 500 smooth spheres at phi = 0.05 (studies/mixtures/scene.toml), edmd, 400 collisions per
particle from equipartition; T_1/T_0 averaged over the samples from 50 collisions per particle on
(the ratio relaxes within ~20), three seeds per point, the error the seeds' scatter. (a) equal
sizes, mass ratio m_1/m_0 = 0.25-16; (b) one material, size ratio d_1/d_0 = 1.25-3 (mass ratio its
cube). e = 0.7 and 0.9. softdem (Walton-Braun springs matched per pair of species, dt = t_c/50 of
the shortest pair contact; docs/theory.md 11.5) runs every point once, to 45 collisions per particle
(its fixed step cannot follow the energy over 400: the simulated time grows exponentially in the
collision count), its ratio averaged from 20 on, its error the scatter of that window's samples
over sqrt(their number / 5) (samples ~5 apart decorrelate). The curves: the Garzo-Dufty root of
zeta_0 = zeta_1 (Maxwellian, BMCSL contact values), from the Python module (gg.theory), at every
point of a fine grid.

Usage: /usr/bin/python3 studies/mixtures/run.py [--jobs N | --analyse-only] [--out DIR | --update-reference]
Cost on 2 cores: ~10 min (the softdem runs; edmd's take ~1 min).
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

RHO, D0 = 2500.0, 1.0e-3
M0 = RHO * math.pi * D0 ** 3 / 6
RESTITUTIONS = [0.7, 0.9]
MASS_RATIOS = [0.25, 0.5, 2.0, 4.0, 8.0, 16.0]  # equal sizes
SIZE_RATIOS = [1.25, 1.5, 2.0, 2.5, 3.0]  # one material
SEEDS = [1, 2, 3]
FROM = {"edmd": 50.0, "softdem": 20.0}  # collisions per particle
SOFTDEM_COLLISIONS = 45


def point(e, size_ratio, mass_ratio, seed, engine="edmd"):
    p = {"engine": engine, "contact.restitution": e, "species[1].diameter": f"{size_ratio * D0:.6g}",
         "species[1].mass": f"{mass_ratio * M0:.6g}", "initial.seed": seed}
    if engine == "softdem":
        p["run.collisions_per_particle"] = SOFTDEM_COLLISIONS
    return p


def cases():
    out = []
    for e in RESTITUTIONS:
        out += [("mass", e, 1.0, m) for m in MASS_RATIOS]
        out += [("size", e, r, r ** 3) for r in SIZE_RATIOS]
    return out


POINTS = ([point(e, r, m, 1, "softdem") for _, e, r, m in cases()] +  # the longest first
          [point(e, r, m, s) for _, e, r, m in cases() for s in SEEDS])


def measured(outdir, p):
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
        ratio = o["temperature_ratio/value"][:]
        cpp = o["collisions_per_particle/value"][:]
        chi = o["contact_value_species_pairs/value"][:]
    keep = cpp >= FROM[p["engine"]]
    return {"ratio": float(ratio[keep].mean()), "sd": float(ratio[keep].std(ddof=1)), "samples": int(keep.sum()),
            "chi": chi[keep].mean(axis=0), "wall": s["wall_seconds"]}


def theory_module():
    build = os.environ.get("GG_BUILD", os.path.join(sweep.ROOT, "build"))
    sys.path.insert(0, os.path.join(build, "python"))
    import granular_gas as gg
    return gg


def theory_ratio(gg, e, size_ratio, mass_ratio):
    p = point(e, size_ratio, mass_ratio, 1)
    sets = {k: (float(v) if isinstance(v, str) else v) for k, v in p.items() if k != "engine"}
    th = gg.theory(os.path.join(HERE, "scene.toml"), set=sets)
    return th["temperature_ratio"], th["contact_values"]


def analyse(rows, outdir=HERE):
    gg = theory_module()
    table = []
    for kind, e, r, m in cases():
        runs = [measured(outdir, point(e, r, m, s)) for s in SEEDS]
        runs = [x for x in runs if x is not None]
        if not runs:
            continue
        ratios = np.array([x["ratio"] for x in runs])
        th, chi_th = theory_ratio(gg, e, r, m)
        chi = np.mean([x["chi"] for x in runs], axis=0)
        soft = measured(outdir, point(e, r, m, 1, "softdem"))
        table.append({"series": kind, "restitution": e, "size_ratio": r, "mass_ratio": m, "runs": len(runs),
                      "ratio": ratios.mean(), "error": ratios.std(ddof=1) / np.sqrt(len(runs)) if len(runs) > 1 else
                      float("nan"), "theory": th, "ratio_over_theory": ratios.mean() / th,
                      "chi_01_over_bmcsl": chi[1] / chi_th[1],
                      "softdem_ratio": soft["ratio"] if soft else float("nan"),
                      "softdem_error": soft["sd"] / np.sqrt(soft["samples"] / 5.0) if soft else float("nan"),
                      "softdem_over_theory": soft["ratio"] / th if soft else float("nan"),
                      "wall_seconds": sum(x["wall"] for x in runs),
                      "softdem_wall_seconds": soft["wall"] if soft else float("nan")})
    if not table:
        print(f"mixtures: no finished runs in {outdir}/runs to analyse (run the study first)")
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = {0.7: "tab:red", 0.9: "tab:blue"}
    for ax, kind, xkey, grid, xlabel in (
            (axes[0], "mass", "mass_ratio", np.geomspace(0.2, 20, 40), "mass ratio m_1/m_0 (equal sizes)"),
            (axes[1], "size", "size_ratio", np.linspace(1.1, 3.2, 30), "size ratio d_1/d_0 (one material: m_1/m_0 = (d_1/d_0)^3)")):
        for e in RESTITUTIONS:
            rows_e = [t for t in table if t["series"] == kind and t["restitution"] == e]
            # (The mass grid avoids 1: equal sizes and masses would be one species.)
            curve = [theory_ratio(gg, e, 1.0 if kind == "mass" else x, x if kind == "mass" else x ** 3)[0] for x in grid]
            ax.plot(grid, curve, color=colours[e], lw=1.2, label=f"Garzo-Dufty, e = {e}")
            ax.errorbar([t[xkey] for t in rows_e], [t["ratio"] for t in rows_e], yerr=[t["error"] for t in rows_e],
                        fmt="o", color=colours[e], ms=4, capsize=2, label=f"edmd, e = {e}")
            soft = [t for t in rows_e if np.isfinite(t["softdem_ratio"])]
            if soft:
                ax.errorbar([t[xkey] * 1.03 for t in soft], [t["softdem_ratio"] for t in soft],
                            yerr=[t["softdem_error"] for t in soft], fmt="s", mfc="none", color=colours[e], ms=5,
                            capsize=2, label=f"softdem, e = {e}")
        ax.axhline(1.0, color="0.5", lw=0.6)
        if kind == "mass":
            ax.set_xscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("T_1 / T_0 (homogeneous cooling state)")
        ax.legend()
    axes[0].set_title("(a) mass ratio")
    axes[1].set_title("(b) size ratio")
    fig.suptitle("Binary mixtures cooling freely: 500 + 500 spheres, phi = 0.05 (edmd: 50-400 collisions per particle, "
                 "softdem: 20-45; softdem points shifted right by 3 %)")
    fig.savefig(os.path.join(outdir, "temperature_ratio.png"))
    plt.close(fig)
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for t in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in t.items()})
    dev = [abs(t["ratio_over_theory"] - 1) for t in table]
    worst = max(table, key=lambda t: abs(t["ratio_over_theory"] - 1))
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("# Temperature ratio of cooling binary mixtures (edmd and softdem)\n\n")
        f.write(__doc__.split("Usage:")[0].strip() + "\n\n")
        f.write("| series | e | d_1/d_0 | m_1/m_0 | T_1/T_0 edmd | softdem | Garzo-Dufty | edmd/theory | "
                "softdem/theory | chi_01/BMCSL (edmd) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|\n")
        for t in table:
            f.write(f"| {t['series']} | {t['restitution']} | {t['size_ratio']:g} | {t['mass_ratio']:.4g} | "
                    f"{t['ratio']:.4f} +- {t['error']:.4f} | {t['softdem_ratio']:.4f} +- {t['softdem_error']:.4f} | "
                    f"{t['theory']:.4f} | {t['ratio_over_theory']:.4f} | {t['softdem_over_theory']:.4f} | "
                    f"{t['chi_01_over_bmcsl']:.4f} |\n")
        f.write(f"\nAcross the {len(table)} points the measured ratio differs from the Maxwellian theory by "
                f"{100 * np.mean(dev):.1f} % on average and by {100 * max(dev):.1f} % at most (e = "
                f"{worst['restitution']}, d_1/d_0 = {worst['size_ratio']:g}, m_1/m_0 = {worst['mass_ratio']:.4g}). "
                "chi_01/BMCSL is the small-large contact value that the collisions imply (docs/theory.md 11.2) over "
                "BMCSL's, a check that the collision rates are those of kinetic theory.\n")
        soft = [t for t in table if np.isfinite(t["softdem_ratio"])]
        if soft:
            d = np.array([t["softdem_ratio"] / t["ratio"] - 1 for t in soft])
            z = np.array([(t["softdem_ratio"] - t["ratio"]) / np.hypot(t["softdem_error"], t["error"]) for t in soft])
            f.write(f"\nsoftdem against edmd over {len(soft)} points: the ratios differ by {100 * d.mean():+.1f} % on "
                    f"average ({100 * np.abs(d).mean():.1f} % in magnitude, at most {100 * np.abs(d).max():.1f} %); in "
                    f"units of the combined error the differences have mean {z.mean():+.2f} and rms "
                    f"{np.sqrt((z ** 2).mean()):.2f}. A mean near 0 says the engines agree without a bias; an rms "
                    "above 1 says the softdem error bars (one run each, its samples taken as independent 5 apart) are "
                    "too small by about that factor: the ratio's fluctuations are correlated over more samples in the "
                    "short softdem window.\n")
        f.write(f"\nWall time of all runs: edmd {sum(t['wall_seconds'] for t in table):.1f} s, softdem "
                f"{np.nansum([t['softdem_wall_seconds'] for t in table]):.0f} s.\n")
    print(json.dumps({"points": len(table), "mean_deviation": float(np.mean(dev)), "max_deviation": float(max(dev))}))


if __name__ == "__main__":
    study = sweep.Sweep("mixtures", os.path.join(HERE, "scene.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
