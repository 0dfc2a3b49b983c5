#!/usr/bin/python3
"""The homogeneous cooling state of rough binary mixtures: the translational temperature ratio
T_1/T_0 and each species' spin ratio T_rot/T_tr against the mass ratio and the size ratio, both
engines, with the theory of Walton's rule per pair, Maxwellian (docs/theory.md 11.6).

500 + 500 spheres at phi = 0.05, e = 0.8 (studies/rough_mixtures/scene.toml). (a) equal sizes, mass
ratio m_1/m_0 = 0.25-8; (b) one material, size ratio d_1/d_0 = 1.5-3 (mass ratio its cube). Friction
10 (sticking but for grazing impacts) with edmd's beta0 = softdem's sticking beta (0.9519, `softdem
impact`; one value for every pair of species), so that both engines model the same spheres; and, in
(a), friction 0.5 with beta0 = 0.9519 (most impacts slide), edmd only. edmd: 400 collisions per particle
from equipartition and no spin, the ratios averaged over the samples from 50 collisions per particle
on, three seeds per point, the error the seeds' scatter. softdem (Walton-Braun and Cundall-Strack
springs per pair of species, dt = t_c/50 of the shortest pair contact) runs every sticking point
once to 40 collisions per particle (its fixed step cannot follow the energy further), averaged
from 15 on, its error the window's scatter over sqrt(samples / 5). With sliding friction a
species' mean T_rot comes to be carried by a few fast spinners (docs/theory.md 11.6): the friction-0.5
series reports each species' median T_rot over T_tr beside the mean, and the theory's median of a
Maxwellian spin, 0.789 of its mean (the median of chi^2_3/3).

Usage: /usr/bin/python3 studies/rough_mixtures/run.py [--jobs N | --analyse-only] [--out DIR | --update-reference]
Cost on 2 cores: ~6 min (the softdem runs; edmd's take ~1 min).
"""
import csv
import json
import math
import os
import re
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import plt  # noqa: E402

RHO, D0 = 2500.0, 1.0e-3
M0 = RHO * math.pi * D0 ** 3 / 6
BETA0 = 0.9519  # scene.toml; checked against `softdem impact` below
MASS_RATIOS = [0.25, 0.5, 2.0, 4.0, 8.0]  # equal sizes
SIZE_RATIOS = [1.5, 2.0, 3.0]  # one material
SEEDS = [1, 2, 3]
FROM = {"edmd": 50.0, "softdem": 15.0}  # collisions per particle
SOFTDEM_COLLISIONS = 40
MEDIAN_CHI2_3 = 0.78866  # median of chi^2 with 3 degrees of freedom, over 3


def point(mu, size_ratio, mass_ratio, seed, engine="edmd"):
    p = {"engine": engine, "contact.friction": mu, "species[1].diameter": f"{size_ratio * D0:.6g}",
         "species[1].mass": f"{mass_ratio * M0:.6g}", "initial.seed": seed}
    if engine == "softdem":
        p["run.collisions_per_particle"] = SOFTDEM_COLLISIONS
    return p


def cases():
    out = [("mass", 10.0, 1.0, m) for m in MASS_RATIOS]
    out += [("size", 10.0, r, r ** 3) for r in SIZE_RATIOS]
    out += [("mass", 0.5, 1.0, m) for m in MASS_RATIOS]
    return out


POINTS = ([point(mu, r, m, 1, "softdem") for _, mu, r, m in cases() if mu == 10.0] +  # the longest first
          [point(mu, r, m, s) for _, mu, r, m in cases() for s in SEEDS])


def check_beta():
    """softdem's sticking beta at 45 degrees for the scene (`softdem impact`), against BETA0."""
    out = subprocess.run([sweep.binary("softdem"), "impact", os.path.join(HERE, "scene.toml")], capture_output=True,
                         text=True, check=True).stdout
    for line in out.splitlines():
        f = line.split()
        if f and f[0] == "45":
            beta = float(f[6])  # beta_model
            if abs(beta - BETA0) > 2e-3:
                sys.exit(f"rough_mixtures: softdem's sticking beta is {beta:.4f}, scene.toml has {BETA0}; update both")
            return beta
    sys.exit("rough_mixtures: no 45-degree row in `softdem impact`")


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
        t_tr = o["temperature_species/value"][:]
        t_rot = o["temperature_rotational_species/value"][:]
        cpp = o["collisions_per_particle/value"][:]
        # The last snapshot's spins: each species' median T_rot (I w^2/3) over its T_tr.
        p_all = f["particles/all"]
        w = p_all["angular_velocity/value"][-1]
        v = p_all["velocity/value"][-1]
        mass, radius, sp = p_all["mass"][:], p_all["radius"][:], p_all["species"][:]
    keep = cpp >= FROM[p["engine"]]
    inertia = 0.4 * mass * radius ** 2
    rot = inertia * np.sum(w ** 2, axis=1) / 3
    u = np.sum(v * mass[:, None], axis=0) / mass.sum()
    tr = mass * np.sum((v - u) ** 2, axis=1) / 3
    median = [float(np.median(rot[sp == k]) / tr[sp == k].mean()) for k in (0, 1)]
    ratio = t_tr[keep, 1] / t_tr[keep, 0]
    spin = t_rot[keep] / t_tr[keep]
    n = int(keep.sum())
    return {"ratio": float(ratio.mean()), "ratio_sd": float(ratio.std(ddof=1)), "samples": n,
            "spin": spin.mean(axis=0), "spin_sd": spin.std(axis=0, ddof=1), "median": median,
            "wall": s["wall_seconds"]}


def theory_module():
    build = os.environ.get("GG_BUILD", os.path.join(sweep.ROOT, "build"))
    sys.path.insert(0, os.path.join(build, "python"))
    import granular_gas as gg
    return gg


def theory(gg, mu, size_ratio, mass_ratio):
    p = point(mu, size_ratio, mass_ratio, 1)
    sets = {k: (float(v) if isinstance(v, str) else v) for k, v in p.items() if k != "engine"}
    th = gg.theory(os.path.join(HERE, "scene.toml"), set=sets)
    return th["temperature_ratio"], th["rotation_ratio"]


def analyse(rows, outdir=HERE):
    gg = theory_module()
    table = []
    for kind, mu, r, m in cases():
        runs = [x for x in (measured(outdir, point(mu, r, m, s)) for s in SEEDS) if x is not None]
        if not runs:
            continue
        k = len(runs)
        ratios = np.array([x["ratio"] for x in runs])
        spins = np.array([x["spin"] for x in runs])
        medians = np.array([x["median"] for x in runs])
        th, th_rot = theory(gg, mu, r, m)
        soft = measured(outdir, point(mu, r, m, 1, "softdem")) if mu == 10.0 else None
        se = (lambda a: a.std(axis=0, ddof=1) / np.sqrt(k)) if k > 1 else (lambda a: np.full(np.shape(a[0]), np.nan))
        row = {"series": kind, "friction": mu, "size_ratio": r, "mass_ratio": m, "runs": k,
               "ratio": ratios.mean(), "error": float(se(ratios)), "theory": th, "ratio_over_theory": ratios.mean() / th,
               "spin_0": spins[:, 0].mean(), "spin_0_error": se(spins)[0], "spin_0_theory": th_rot[0],
               "spin_1": spins[:, 1].mean(), "spin_1_error": se(spins)[1], "spin_1_theory": th_rot[1],
               "median_spin_0": medians[:, 0].mean(), "median_spin_1": medians[:, 1].mean(),
               "wall_seconds": sum(x["wall"] for x in runs)}
        nan = float("nan")
        if soft:
            f = np.sqrt(soft["samples"] / 5.0)
            row.update({"softdem_ratio": soft["ratio"], "softdem_error": soft["ratio_sd"] / f,
                        "softdem_spin_0": soft["spin"][0], "softdem_spin_0_error": soft["spin_sd"][0] / f,
                        "softdem_spin_1": soft["spin"][1], "softdem_spin_1_error": soft["spin_sd"][1] / f,
                        "softdem_wall_seconds": soft["wall"]})
        else:
            row.update({key: nan for key in ("softdem_ratio", "softdem_error", "softdem_spin_0", "softdem_spin_0_error",
                                             "softdem_spin_1", "softdem_spin_1_error", "softdem_wall_seconds")})
        table.append(row)
    if not table:
        print(f"rough_mixtures: no finished runs in {outdir}/runs to analyse (run the study first)")
        return
    plot(gg, table, outdir)
    write_table(table, outdir)
    write_report(table, outdir)


def plot(gg, table, outdir):
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex="col")
    colours = {10.0: "tab:blue", 0.5: "tab:red"}
    for col, kind, xkey, grid, xlabel in (
            (0, "mass", "mass_ratio", np.geomspace(0.2, 10, 30), "mass ratio m_1/m_0 (equal sizes)"),
            (1, "size", "size_ratio", np.linspace(1.2, 3.2, 21), "size ratio d_1/d_0 (one material)")):
        for mu in (10.0, 0.5):
            rows = [t for t in table if t["series"] == kind and t["friction"] == mu]
            if not rows:
                continue
            c = colours[mu]
            th = [theory(gg, mu, 1.0 if kind == "mass" else x, x if kind == "mass" else x ** 3) for x in grid]
            ax = axes[0, col]
            ax.plot(grid, [t[0] for t in th], color=c, lw=1.2, label=f"theory 11.6, mu = {mu:g}")
            x = [t[xkey] for t in rows]
            ax.errorbar(x, [t["ratio"] for t in rows], yerr=[t["error"] for t in rows], fmt="o", color=c, ms=4,
                        capsize=2, label=f"edmd, mu = {mu:g}")
            soft = [t for t in rows if np.isfinite(t["softdem_ratio"])]
            if soft:
                ax.errorbar([t[xkey] * 1.03 for t in soft], [t["softdem_ratio"] for t in soft],
                            yerr=[t["softdem_error"] for t in soft], fmt="s", mfc="none", color=c, ms=5, capsize=2,
                            label=f"softdem, mu = {mu:g}")
            ax = axes[1, col]
            for s, ls, mk in ((0, "-", "o"), (1, "--", "^")):
                curve = [t[1][s] for t in th]
                ax.plot(grid, curve, color=c, lw=1.2, ls=ls, label=f"theory, species {s}, mu = {mu:g}")
                if mu == 10.0:
                    ax.errorbar(x, [t[f"spin_{s}"] for t in rows], yerr=[t[f"spin_{s}_error"] for t in rows], fmt=mk,
                                color=c, ms=4, capsize=2, label=f"edmd, species {s}")
                    if soft:
                        ax.errorbar([t[xkey] * 1.03 for t in soft], [t[f"softdem_spin_{s}"] for t in soft],
                                    yerr=[t[f"softdem_spin_{s}_error"] for t in soft], fmt=mk, mfc="none", color=c,
                                    ms=5, capsize=2, label=f"softdem, species {s}")
                else:  # the medians over the Maxwellian median: the mean is carried by fast spinners
                    ax.plot(x, [t[f"median_spin_{s}"] / MEDIAN_CHI2_3 for t in rows], mk, mfc="none", color=c, ms=5,
                            label=f"edmd median / 0.789, species {s}")
        for row in (0, 1):
            ax = axes[row, col]
            if kind == "mass":
                ax.set_xscale("log")
            ax.legend(fontsize=7)
        axes[1, col].set_xlabel(xlabel)
    axes[0, 0].set_ylabel("T_1 / T_0 (translational)")
    axes[1, 0].set_ylabel("T_rot / T_tr of each species")
    axes[0, 0].set_title("(a) mass ratio")
    axes[0, 1].set_title("(b) size ratio")
    fig.suptitle("Rough binary mixtures cooling freely: 500 + 500 spheres, phi = 0.05, e = 0.8, beta0 = 0.952 "
                 "(edmd 50-400, softdem 15-40 collisions per particle)", fontsize=9)
    fig.savefig(os.path.join(outdir, "temperatures.png"))
    plt.close(fig)


def write_table(table, outdir):
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for t in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, (float, np.floating)) else v) for k, v in t.items()})


def write_report(table, outdir):
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("# Temperatures of cooling rough binary mixtures (edmd and softdem)\n\n")
        f.write(__doc__.split("Usage:")[0].strip() + "\n\n")
        f.write("| series | mu | d_1/d_0 | m_1/m_0 | T_1/T_0 edmd | softdem | theory | T_rot/T_tr 0: edmd | softdem | "
                "theory | T_rot/T_tr 1: edmd | softdem | theory | medians 0, 1 / 0.789 (edmd) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for t in table:
            f.write(f"| {t['series']} | {t['friction']:g} | {t['size_ratio']:g} | {t['mass_ratio']:.4g} | "
                    f"{t['ratio']:.4f} +- {t['error']:.4f} | {t['softdem_ratio']:.4f} +- {t['softdem_error']:.4f} | "
                    f"{t['theory']:.4f} | {t['spin_0']:.4g} +- {t['spin_0_error']:.2g} | {t['softdem_spin_0']:.4f} | "
                    f"{t['spin_0_theory']:.4f} | {t['spin_1']:.4g} +- {t['spin_1_error']:.2g} | "
                    f"{t['softdem_spin_1']:.4f} | {t['spin_1_theory']:.4f} | "
                    f"{t['median_spin_0'] / MEDIAN_CHI2_3:.3f}, {t['median_spin_1'] / MEDIAN_CHI2_3:.3f} |\n")
        for mu in (10.0, 0.5):
            rows = [t for t in table if t["friction"] == mu]
            if not rows:
                continue
            dev = np.array([t["ratio_over_theory"] - 1 for t in rows])
            f.write(f"\nFriction {mu:g}, {len(rows)} points: edmd's T_1/T_0 differs from the theory by "
                    f"{100 * dev.mean():+.1f} % on average ({100 * np.abs(dev).max():.1f} % at most)")
            if mu == 10.0:
                s0 = np.array([t["spin_0"] / t["spin_0_theory"] - 1 for t in rows])
                s1 = np.array([t["spin_1"] / t["spin_1_theory"] - 1 for t in rows])
                f.write(f"; the spin ratios by {100 * s0.mean():+.1f} % (species 0) and {100 * s1.mean():+.1f} % "
                        f"(species 1) on average, {100 * max(np.abs(s0).max(), np.abs(s1).max()):.1f} % at most.")
                soft = [t for t in rows if np.isfinite(t["softdem_ratio"])]
                if soft:
                    d = np.array([t["softdem_ratio"] / t["ratio"] - 1 for t in soft])
                    d0 = np.array([t["softdem_spin_0"] / t["spin_0"] - 1 for t in soft])
                    d1 = np.array([t["softdem_spin_1"] / t["spin_1"] - 1 for t in soft])
                    f.write(f" softdem against edmd over {len(soft)} points: T_1/T_0 {100 * d.mean():+.1f} % on average "
                            f"({100 * np.abs(d).max():.1f} % at most), the spin ratios {100 * d0.mean():+.1f} % and "
                            f"{100 * d1.mean():+.1f} % ({100 * max(np.abs(d0).max(), np.abs(d1).max()):.1f} % at "
                            "most).\n")
            else:
                light = np.array([(t["median_spin_0"] if t["mass_ratio"] > 1 else t["median_spin_1"]) / MEDIAN_CHI2_3 /
                                  (t["spin_0_theory"] if t["mass_ratio"] > 1 else t["spin_1_theory"]) - 1 for t in rows])
                heavy = np.array([(t["median_spin_1"] if t["mass_ratio"] > 1 else t["median_spin_0"]) / MEDIAN_CHI2_3 /
                                  (t["spin_1_theory"] if t["mass_ratio"] > 1 else t["spin_0_theory"]) - 1 for t in rows])
                f.write(". The heavier species' mean spin ratio is no HCS value here: a few fast spinners carry it "
                        "(up to 1e20 T_tr; the table shows it for the record; docs/theory.md 11.6). The medians of the "
                        "last snapshot over the Maxwellian median factor 0.789 differ from the theory's spin ratios by "
                        f"{100 * light.mean():+.0f} % on average for the lighter species and {100 * heavy.mean():+.0f} % "
                        "for the heavier one: the spins are not Maxwellian (a broad distribution has a lower median "
                        "for its mean), so with sliding friction only T_1/T_0 is compared with the theory here.\n")
        f.write(f"\nWall time of all runs: edmd {sum(t['wall_seconds'] for t in table):.1f} s, softdem "
                f"{np.nansum([t['softdem_wall_seconds'] for t in table]):.0f} s.\n")
    print(json.dumps({"points": len(table)}))


if __name__ == "__main__":
    if "--analyse-only" not in sys.argv:
        check_beta()
    study = sweep.Sweep("rough_mixtures", os.path.join(HERE, "scene.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
