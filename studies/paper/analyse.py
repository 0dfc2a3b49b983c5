"""Analysis of the paper study: figures, table.csv and report.md (numbers measured here)."""
import csv
import json
import os
import re

import h5py
import numpy as np

from plotting import haff, local_exponent, plt


def grid(f, name):
    """A time-independent grid (bin edges, the r grid): /parameters/NAME, or /observables/NAME in
    files written before 2026-12-17."""
    return f[f"parameters/{name}"][:] if f"parameters/{name}" in f else f[f"observables/{name}"][:]

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = HERE  # where analyse() reads runs and writes results (sweep.main sets it)
DT = 4e-7  # the paper's time step, s
COLORS = {0.05: "C0", 0.1: "C1", 0.2: "C2", 0.4: "C3"}


def series(f, name):
    g = f["observables"][name]
    return g["time"][:], g["value"][:]


def load(row):
    path = os.path.join(OUT, row["dir"], "run.h5")
    out = {"row": row}
    with h5py.File(path, "r") as f:
        out["t"], out["etr"] = series(f, "kinetic_energy_translational")
        _, out["erot"] = series(f, "kinetic_energy_rotational")
        _, out["C"] = series(f, "collisions_per_particle")
        _, out["trans"] = series(f, "transverse_velocity_mode")
        _, out["dens"] = series(f, "density_fluctuation")
        out["tv"], out["fv"] = series(f, "speed_distribution")
        out["speed_edges"] = grid(f, "speed_edges")
        out["tg"], out["g"] = series(f, "pair_distribution")
        out["r"] = grid(f, "pair_distribution_r") / 1e-3
        derived = f["parameters/derived"][()].decode()
        out["L_over_Lc"] = float(re.search(r"L/L_c = ([0-9.e+-]+)", derived).group(1))
    out["etot"] = out["etr"] + out["erot"]
    return out


def paper_fit_window_prediction(t_lo, t_hi, tau, points=200):
    """n that the paper's fit returns for pure Haff cooling over [t_lo, t_hi] (log-spaced points)."""
    t = np.logspace(np.log10(t_lo), np.log10(t_hi), points)
    return -np.polyfit(np.log(t), np.log(haff(t, tau)), 1)[0]


def key(r):
    return (float(r["box.solid_fraction"]), float(r["contact.restitution"]), float(r["contact.friction"]))


def analyse(rows, outdir=HERE):
    global OUT
    OUT = outdir
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") not in ("ok",)]
    runs = {}
    for r in ok:
        runs[(r["engine"], key(r), int(r["initial.seed"]))] = load(r)

    # ---------------------------------------------------------------- table of every point
    table = []
    for (eng, (phi, e, mu), seed), d in sorted(runs.items()):
        r = d["row"]
        tau_th, tau_fit = r["haff_tau_theory"], r.get("haff_tau_fit")
        t_lo, t_hi = r["cooling_exponent_t_lo"], r["t_end"]
        pred = paper_fit_window_prediction(t_lo, t_hi, tau_fit) if tau_fit else float("nan")
        table.append({"engine": eng, "phi": phi, "e": e, "mu": mu, "seed": seed, "n_paper_fit": r["cooling_exponent"],
                      "n_translational": r["cooling_exponent_translational"], "tau_fit_s": tau_fit,
                      "tau_theory_s": tau_th, "tau_fit_over_theory": tau_fit / tau_th if tau_fit else float("nan"),
                      "t_end_over_tau_fit": t_hi / tau_fit if tau_fit else float("nan"),
                      "n_haff_same_window": pred, "collisions_per_particle": r["collisions_per_particle"],
                      "E_end_over_E0": r["energy_final"] / r["energy_initial"],
                      "Erot_over_Etr_end": r["rotational_energy_final"] / r["translational_energy_final"],
                      "L_over_Lc": d["L_over_Lc"], "transverse_mode_end": float(d["trans"][-1]),
                      "density_fluctuation_end": float(d["dens"][-1]), "wall_s": r["wall_seconds"]})
    with open(os.path.join(OUT, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)

    def get(eng, phi, e, mu=0.1, seed=1):
        return runs.get((eng, (phi, e, mu), seed))

    # ---------------------------------------------------------------- Fig. 4: E(t)/E0
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, e in zip(axes, [0.49, 0.85, 0.97]):
        for phi in [0.05, 0.1, 0.2, 0.4]:
            for eng, ls in (("edmd", "-"), ("softdem", "--")):
                d = get(eng, phi, e)
                if d is None:
                    continue
                m = d["t"] > 0
                ax.loglog(d["t"][m], d["etot"][m] / d["etot"][0], ls, color=COLORS[phi],
                          label=f"phi={phi} {eng}" if e == 0.49 else None)
                if eng == "edmd":
                    ax.loglog(d["t"][m], d["etr"][m] / d["etot"][0], ":", color=COLORS[phi], lw=0.8)
                    ax.loglog(d["t"][m], d["erot"][m] / d["etot"][0], "-.", color=COLORS[phi], lw=0.6)
        ax.set_title(f"e = {e}, mu = 0.1")
        ax.set_xlabel("t [s]")
    axes[0].set_ylabel("E / E0")
    axes[0].legend(ncol=2)
    fig.suptitle("Fig. 4: total energy (solid: edmd, dashed: softdem); edmd translational (dotted) and rotational "
                 "(dash-dot)", fontsize=9)
    fig.savefig(os.path.join(OUT, "fig4_energy.png"))

    # ---------------------------------------------------------------- Fig. 5: n vs phi
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for e, mk in zip([0.49, 0.85, 0.97], ["D", "s", "o"]):
        phis, mean, std, dem = [], [], [], []
        for phi in [0.05, 0.1, 0.2, 0.4]:
            ns = [get("edmd", phi, e, seed=s)["row"]["cooling_exponent"] for s in (1, 2, 3) if get("edmd", phi, e, seed=s)]
            if ns:
                phis.append(phi)
                mean.append(np.mean(ns))
                std.append(np.std(ns))
            d = get("softdem", phi, e)
            dem.append(d["row"]["cooling_exponent"] if d else np.nan)
        ax.errorbar(phis, mean, yerr=std, marker=mk, ls="-", label=f"edmd e={e}", capsize=3)
        ax.plot([0.05, 0.1, 0.2, 0.4][: len(dem)], dem, marker=mk, ls="--", mfc="none", label=f"softdem e={e}")
    ax.axhline(2.0, color="k", ls="--", lw=0.8, label="Haff, n = 2")
    ax.axhline(2.2, color="gray", ls=":", lw=0.8, label="paper: asymptote 2.2")
    ax.plot([0.05], [0.90], "k*", ms=12, label="paper: n = 0.90 (phi 0.05, e 0.97)")
    ax.set_xlabel("solid fraction")
    ax.set_ylabel("n (fit of E ~ t^-n, mean free time .. 1.2 s)")
    ax.legend(fontsize=7)
    fig.savefig(os.path.join(OUT, "fig5_exponent.png"))

    # ---------------------------------------------------------------- n_eff against t/tau
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    x = np.logspace(-3, 5, 300)
    for ax, what in zip(axes, ["etr", "etot"]):
        for (eng, (phi, e, mu), seed), d in runs.items():
            if mu != 0.1 or seed != 1:
                continue
            tau = d["row"]["haff_tau_fit"]
            tt, n = local_exponent(d["t"], d[what])
            ax.semilogx(tt / tau, n, "-" if eng == "edmd" else "--", color=COLORS[phi], lw=0.7, alpha=0.8)
        ax.semilogx(x, 2 * x / (1 + x), "k-", lw=1.5, label="Haff: 2t/(t + tau)")
        ax.set_xlabel("t / tau_fit")
        ax.set_ylabel("n_eff = -d ln E / d ln t")
        ax.set_ylim(-0.5, 3.5)
        ax.set_title("translational" if what == "etr" else "total (tr + rot)")
        ax.legend()
    fig.savefig(os.path.join(OUT, "neff.png"))

    # ---------------------------------------------------------------- tau_fit / tau_theory
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for mu, mk in ((0.0, "o"), (0.1, "s"), (0.2, "^")):
        for e in [0.49, 0.85, 0.97]:
            xs, ys = [], []
            for phi in [0.05, 0.1, 0.2, 0.4]:
                d = get("edmd", phi, e, mu)
                if d:
                    xs.append(phi)
                    ys.append(d["row"]["haff_tau_fit"] / d["row"]["haff_tau_theory"])
            ax.plot(xs, ys, marker=mk, label=f"edmd mu={mu} e={e}")
    ax.axhline(1.0, color="k", lw=0.8, label="theory")
    ax.set_xlabel("solid fraction")
    ax.set_ylabel("tau_fit / tau_theory")
    ax.set_title("theory: Haff (mu = 0), Walton-rule kinetic theory (mu > 0)", fontsize=8)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "tau.png"))

    # ---------------------------------------------------------------- ln E against collisions
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for ax, e in zip(axes, [0.49, 0.85, 0.97]):
        for phi in [0.05, 0.1, 0.2, 0.4]:
            for mu, ls in ((0.0, "-"), (0.1, ":")):
                d = get("edmd", phi, e, mu)
                if d:
                    ax.plot(d["C"], np.log(d["etr"] / d["etr"][0]), ls, color=COLORS[phi],
                            label=f"phi={phi} mu={mu}")
        c = np.linspace(0, ax.get_xlim()[1], 10)
        ax.plot(c, -(1 - e * e) / 3 * c, "k--", lw=1, label="-(1 - e^2) C / 3 (smooth, molecular chaos)")
        ax.set_title(f"e = {e}")
        ax.set_xlabel("collisions per particle C")
        ax.set_ylabel("ln(E_tr / E_tr0)")
    axes[0].legend(fontsize=6)
    fig.savefig(os.path.join(OUT, "lnE_vs_collisions.png"))

    # ---------------------------------------------------------------- clustering vs L/L_c
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for (eng, (phi, e, mu), seed), d in runs.items():
        if eng != "edmd" or mu != 0.1 or seed != 1:
            continue
        axes[0].semilogy(d["L_over_Lc"], d["trans"][-1], "o", color=COLORS[phi])
        axes[0].annotate(f"{e}", (d["L_over_Lc"], d["trans"][-1]), fontsize=6)
        axes[1].plot(d["L_over_Lc"], d["dens"][-1], "o", color=COLORS[phi])
    for ax in axes:
        ax.axvline(1.0, color="k", ls="--", lw=0.8)
        ax.set_xlabel("L / L_c (shear instability, docs/theory.md 6.1)")
    axes[0].set_ylabel("transverse velocity mode at t = 1.2 s (1 = uncorrelated)")
    axes[1].set_ylabel("density fluctuation at t = 1.2 s (1 = ideal gas)")
    fig.savefig(os.path.join(OUT, "clustering.png"))

    # ---------------------------------------------------------------- Figs. 1-3
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    windows = {0.05: [1.4e6, 2.0e6, 2.8e6], 0.2: [1.4e6, 2.0e6, 2.8e6], 0.4: [1.0e6, 1.2e6, 1.4e6]}
    for col, phi in enumerate([0.05, 0.2, 0.4]):
        d = get("softdem", phi, 0.85) or get("edmd", phi, 0.85)
        if d is None:
            continue
        c = 0.5 * (d["speed_edges"][1:] + d["speed_edges"][:-1])
        for steps in windows[phi]:
            t_end = (steps + 2e5) * DT
            k = int(np.argmin(np.abs(d["tv"] - t_end)))
            axes[0, col].plot(c, d["fv"][k], label=f"t = {d['tv'][k]:.2f} s")
            kg = int(np.argmin(np.abs(d["tg"] - t_end)))
            axes[1, col].plot(d["r"], d["g"][kg], label=f"t = {d['tg'][kg]:.2f} s")
        axes[0, col].plot(c, np.sqrt(2 / np.pi) * c ** 2 * np.exp(-c ** 2 / 2), "k:", label="Maxwell")
        axes[0, col].set_title(f"e = 0.85, phi = {phi} ({d['row']['engine']})")
        axes[0, col].set_xlabel("|v| / sqrt(T/m)")
        axes[1, col].set_xlabel("r / d")
        axes[0, col].legend(fontsize=7)
        axes[1, col].legend(fontsize=7)
    axes[0, 0].set_ylabel("speed distribution (block average)")
    axes[1, 0].set_ylabel("g(r)")
    fig.savefig(os.path.join(OUT, "figs1-3_distributions.png"))

    write_report(table, runs, failed)
    print(f"paper: {len(ok)} runs analysed, {len(failed)} not ok; figures, table.csv and report.md in {OUT}")


def write_report(table, runs, failed):
    def row(eng, phi, e, mu=0.1, seed=1):
        for t in table:
            if (t["engine"], t["phi"], t["e"], t["mu"], t["seed"]) == (eng, phi, e, mu, seed):
                return t
        return None

    lines = ["# The seed paper's study, both engines", "",
             "Generated by `studies/paper/run.py` (numbers from this run; every point in `table.csv`).",
             "1000 spheres, d = 1 mm, m = 1.308e-6 kg, run to 1.2 s as in the paper. softdem: the paper's model "
             "(Walton-Braun K1 matched to Hertz for glass at 1 m/s, Cundall-Strack k_t = 2/7 K1) with the paper's "
             "dt = 4e-7 s (t_c/dt = 6-8). edmd: Walton's rough rule with beta0 = 0.33 and the TC model with t_c equal "
             "to the soft contact duration; 3 seeds for mu = 0.1.", ""]
    lines += ["## Fig. 5: the paper's exponent n against solid fraction (mu = 0.1)", "",
              "n from the least-squares fit of ln E_total against ln t between the mean free time and 1.2 s "
              "(`cooling_exponent` in the summaries). edmd: mean of 3 seeds (+- their spread).", "",
              "| phi | e | n edmd | n softdem | n edmd, E_tr only | n of pure Haff in the same window | t_end / tau_fit |",
              "|---|---|---|---|---|---|---|"]
    for e in [0.49, 0.85, 0.97]:
        for phi in [0.05, 0.1, 0.2, 0.4]:
            ns = [row("edmd", phi, e, seed=s)["n_paper_fit"] for s in (1, 2, 3) if row("edmd", phi, e, seed=s)]
            dem = row("softdem", phi, e)
            ref = row("edmd", phi, e)
            if not ns or ref is None:
                continue
            lines.append(f"| {phi} | {e} | {np.mean(ns):.2f} +- {np.std(ns):.2f} | "
                         f"{dem['n_paper_fit']:.2f} | " if dem else f"| {phi} | {e} | {np.mean(ns):.2f} +- {np.std(ns):.2f} | "
                         "not ok (see below) | ")
            lines[-1] += f"{ref['n_translational']:.2f} | {ref['n_haff_same_window']:.2f} | {ref['t_end_over_tau_fit']:.3g} |"
    all_n = [t["n_paper_fit"] for t in table]
    smooth = [t for t in table if t["mu"] == 0.0 and t["engine"] == "edmd"]
    dev0 = np.array([t["n_paper_fit"] - t["n_haff_same_window"] for t in smooth]) if smooth else np.array([np.nan])
    rough = [t for t in table if t["mu"] == 0.1 and t["engine"] == "edmd"]
    devt = np.array([t["n_translational"] - t["n_haff_same_window"] for t in rough]) if rough else np.array([np.nan])
    gap = np.array([t["n_translational"] - t["n_paper_fit"] for t in rough]) if rough else np.array([np.nan])
    lines += ["", "## Where the paper's n values come from", "",
              f"- Smooth spheres (mu = 0, edmd): the measured n differs from what pure Haff cooling "
              f"E = E0 (1 + t/tau)^-2 with the fitted tau gives in the same fit window by {np.mean(dev0):+.2f} on "
              f"average (range {dev0.min():+.2f} .. {dev0.max():+.2f}). The window, measured in units of tau, decides "
              "n: where 1.2 s is only a few tau the fit returns n ~ 1, where it is hundreds of tau n approaches 2 "
              "(docs/theory.md 7).",
              f"- Rough spheres (mu = 0.1, edmd): the total energy, which the paper fitted, gives an n lower than the "
              f"translational energy's by {np.mean(gap):.2f} on average (range {gap.min():.2f} .. {gap.max():.2f}): "
              "rotation stops cooling and the total energy flattens (docs/theory.md 3.4). The translational n differs "
              f"from the Haff-window prediction by {np.mean(devt):+.2f} on average (range {devt.min():+.2f} .. "
              f"{devt.max():+.2f}).",
              f"- The largest n measured anywhere in the grid is {max(all_n):.2f}; "
              + ("none exceeds 2, so the paper's 'asymptotic n = 2.2' is not reproduced by either engine. "
                 if max(all_n) <= 2 else "some exceed 2 (see table.csv). ")
              + "Haff's law alone can never give n > 2 over a window starting at t > 0; values above 2 need a "
              "transient or a mis-set time origin.",
              ]
    d = row("edmd", 0.05, 0.97)
    if d:
        lines.append(f"- phi = 0.05, e = 0.97 (the paper's n = 0.90): here n = {d['n_paper_fit']:.2f}, with 1.2 s = "
                     f"{d['t_end_over_tau_fit']:.2f} tau_fit; pure Haff in that window gives {d['n_haff_same_window']:.2f}. "
                     "The low n is the early part of Haff's law, not a dilute-gas anomaly.")
    rot = [t["Erot_over_Etr_end"] for t in table if t["mu"] == 0.1 and t["engine"] == "edmd"]
    lines.append(f"- Rotation: with mu = 0.1 the ratio E_rot/E_tr at 1.2 s ranges {min(rot):.2g} .. {max(rot):.2g} "
                 "(edmd). Where rotation stops cooling (docs/theory.md 3.4) the total energy flattens and its n "
                 "drops below the translational one (`n_translational` in table.csv).")
    fr = [(t["phi"], t["e"], t["mu"], t["n_paper_fit"]) for t in table if t["engine"] == "edmd" and t["seed"] == 1]
    lines += ["", "## Friction 0 / 0.1 / 0.2 (the paper's side study, edmd seed 1)", "",
              "| phi | e | n mu=0 | n mu=0.1 | n mu=0.2 | tau_fit/tau_theory mu=0 | mu=0.1 | mu=0.2 |", "|---|---|---|---|---|---|---|---|"]
    for e in [0.49, 0.85, 0.97]:
        for phi in [0.05, 0.1, 0.2, 0.4]:
            r0, r1, r2 = row("edmd", phi, e, 0.0), row("edmd", phi, e, 0.1), row("edmd", phi, e, 0.2)
            if r0 and r1 and r2:
                lines.append(f"| {phi} | {e} | {r0['n_paper_fit']:.2f} | {r1['n_paper_fit']:.2f} | {r2['n_paper_fit']:.2f} | "
                             f"{r0['tau_fit_over_theory']:.2f} | {r1['tau_fit_over_theory']:.2f} | {r2['tau_fit_over_theory']:.2f} |")
    lines += ["", "tau_theory is each scene's own theory: Haff's law with the Enskog rate for mu = 0, the "
              "Walton-rule kinetic theory of T_tr and T_rot for mu > 0 (docs/theory.md 3.5), fitted like the data. "
              "Friction changes the time scale (rough spheres lose translational energy faster per collision at "
              "first), so 'nearly the same' curves in the paper's Fig. 4 sense hide a factor in tau; the exponent "
              "of a fixed window then changes with it.", "",
              "## Haff's time against Enskog theory (smooth spheres, mu = 0)", ""]
    for e in [0.49, 0.85, 0.97]:
        vals = [f"phi {phi}: {row('edmd', phi, e, 0.0)['tau_fit_over_theory']:.3f}" for phi in [0.05, 0.1, 0.2, 0.4]
                if row("edmd", phi, e, 0.0)]
        lines.append(f"- e = {e}: tau_fit / tau_Enskog = " + ", ".join(vals))
    lines += ["", "Rough spheres (mu = 0.1, seed 1) against the Walton-rule kinetic theory:", ""]
    for e in [0.49, 0.85, 0.97]:
        vals = [f"phi {phi}: {row('edmd', phi, e, 0.1)['tau_fit_over_theory']:.3f}" for phi in [0.05, 0.1, 0.2, 0.4]
                if row("edmd", phi, e, 0.1)]
        lines.append(f"- e = {e}: tau_fit / tau_theory = " + ", ".join(vals))
    lines += ["", "(tau_fit is the fit of E_tr/E_tr0 = (1 + t/tau)^-2 over the whole run; clustering in shear-unstable "
              "boxes slows the late cooling and lengthens the fitted tau.)", "",
              "## Clustering against the critical box size", ""]
    for t in sorted((t for t in table if t["engine"] == "edmd" and t["mu"] == 0.1 and t["seed"] == 1),
                    key=lambda t: t["L_over_Lc"]):
        lines.append(f"- phi {t['phi']}, e {t['e']}: L/L_c = {t['L_over_Lc']:.2f}, transverse mode at 1.2 s = "
                     f"{t['transverse_mode_end']:.3g}, density fluctuation = {t['density_fluctuation_end']:.2f}")
    lines += ["", "## Engines", ""]
    for t in table:
        if t["engine"] == "softdem":
            ref = row("edmd", t["phi"], t["e"], t["mu"])
            if ref:
                lines.append(f"- phi {t['phi']}, e {t['e']}, mu {t['mu']}: n softdem {t['n_paper_fit']:.2f} vs edmd "
                             f"{ref['n_paper_fit']:.2f}; tau_fit softdem/edmd = {t['tau_fit_s'] / ref['tau_fit_s']:.3f}; "
                             f"wall {t['wall_s']:.0f} s vs {ref['wall_s']:.1f} s")
    if failed:
        lines += ["", "## Points that did not finish", ""]
        for r in failed:
            lines.append(f"- {r['engine']} {r['id']}: {r.get('status')}: {r.get('message', '')}")
    total = {eng: sum(t["wall_s"] for t in table if t["engine"] == eng) for eng in ("edmd", "softdem")}
    lines += ["", "## Cost", "", f"- Sum of run times: edmd {total['edmd']:.0f} s for "
              f"{sum(1 for t in table if t['engine'] == 'edmd')} runs, softdem {total['softdem']:.0f} s for "
              f"{sum(1 for t in table if t['engine'] == 'softdem')} runs (one core each; the sweep runs two at a time)."]
    with open(os.path.join(OUT, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
