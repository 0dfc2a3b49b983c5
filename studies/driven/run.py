#!/usr/bin/python3
"""The white-noise driven steady state against restitution (docs/theory.md 10), both engines.

Smooth spheres, N = 1000, phi = 0.1, the thermostat's noise chosen for a steady velocity std of
1 m/s by the driven Enskog theory (so each run starts at the theory's steady temperature), 0.3 s
(~500 collision times; 0.6 s at e = 0.95 and 1.5 s at e = 0.99, whose temperature decorrelates
slower), sampled linearly every 0.5 ms. edmd (pair kicks, 2 seeds) and softdem
(all-sphere kicks, dt = t_c/50, 1 seed) at e = 0.3-0.99. The summary's steady-state means (MSER-5
start, block-averaged errors) of T, a2 and the collision rate against the theory: Enskog with van
Noije & Ernst's driven a2.

Rough (mu = 0.1) and smooth viscoelastic spheres at e = 0.5-0.95 against their driven theories
(docs/theory.md 10.6, 10.7), the same way (`variants.png`).

Usage: /usr/bin/python3 studies/driven/run.py [--jobs N | --analyse-only] [--out DIR | --update-reference]
Cost on 2 cores: ~7 min (the softdem runs), ~4 min more for the rough and viscoelastic points.
"""
import csv
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import plt  # noqa: E402

RESTITUTIONS = [0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99]
BASE = {"contact.friction": 0, "thermostat.kind": "white_noise", "run.duration": 0.3, "output.sampling": "linear",
        "output.energy_samples": 600, "observers.velocity_distribution": "false",
        "observers.pair_correlation": "false", "observers.structure": "false"}
T_C = 3.10676e-06  # the Walton-Braun contact duration of the base scene at e = 0.85 (softdem check); ~ (1 + e)


def softdem_dt(e):
    return f"{T_C * (1 + e) / 1.85 / 50:.4g}"


def duration(e):
    # At least ~50 correlation times T_s/(3 m D) of the temperature, which grows as 1/(1 - e^2):
    # 0.3 s holds 50 of them at e = 0.9 (6 ms each), e = 0.99 needs 1.5 s (57 ms each: 26).
    return {0.95: 0.6, 0.99: 1.5}.get(e, 0.3)


def points():
    p = []
    for e in RESTITUTIONS:  # softdem first: the longest
        p.append({"engine": "softdem", **BASE, "contact.restitution": e, "softdem.dt": softdem_dt(e), "initial.seed": 1,
                  "run.duration": duration(e), "output.energy_samples": int(2000 * duration(e))})
    for e in RESTITUTIONS:
        for seed in (1, 2):
            p.append({"engine": "edmd", **BASE, "contact.restitution": e, "initial.seed": seed,
                      "run.duration": duration(e), "output.energy_samples": int(2000 * duration(e))})
    return p


# Rough (Walton's rule / Cundall-Strack, mu = 0.1, beta0 = 0.33 of the base scene) and smooth
# viscoelastic spheres (e at 1 m/s), whose driven theories are docs/theory.md 10.6 and 10.7.
ROUGH = [0.5, 0.7, 0.9, 0.95]
VISCOELASTIC = [0.5, 0.7, 0.9]
T_C_HERTZ = 2.2e-06  # the viscoelastic contact's duration at 1 m/s (softdem check: 2.199e-6 s at e = 0.8)


def variant(p):
    return "viscoelastic" if p.get("contact.model") == "viscoelastic" else "rough" if p["contact.friction"] else "smooth"


def variant_points():
    p = []
    for e in ROUGH:
        for engine, seeds in (("softdem", (1,)), ("edmd", (1, 2))):
            for seed in seeds:
                q = {"engine": engine, **BASE, "contact.friction": 0.1, "contact.restitution": e, "initial.seed": seed,
                     "run.duration": duration(e), "output.energy_samples": int(2000 * duration(e))}
                if engine == "softdem":
                    q["softdem.dt"] = softdem_dt(e)
                p.append(q)
    for e in VISCOELASTIC:
        for engine, seeds in (("softdem", (1,)), ("edmd", (1, 2))):
            for seed in seeds:
                q = {"engine": engine, **BASE, "contact.model": "viscoelastic", "contact.restitution": e,
                     "initial.seed": seed, "output.energy_samples": 600}
                if engine == "softdem":
                    q["softdem.dt"] = f"{T_C_HERTZ / 50:.4g}"
                p.append(q)
    return p


POINTS = points() + variant_points()


def summary(outdir, p):
    try:
        with open(os.path.join(outdir, "runs", p["engine"], sweep.point_id(p), "summary.json")) as f:
            return json.load(f)
    except OSError:
        return None


def analyse(rows, outdir=HERE):
    table = []
    for p in POINTS:
        s = summary(outdir, p)
        if not s or s.get("status") != "ok" or "steady" not in s or variant(p) != "smooth":
            continue
        st = s["steady"]
        t, a2, w = st["temperature"], st["sonine_a2"], st["collision_rate"]
        table.append({"engine": p["engine"], "e": p["contact.restitution"], "seed": p["initial.seed"],
                      "from_s": st["from"], "samples": st["samples"],
                      "T_over_theory": t["mean"] / t["theory"], "T_error": t["error"] / t["theory"],
                      "a2": a2["mean"], "a2_error": a2["error"], "a2_theory": a2["theory"],
                      "a3": st["sonine_a3"]["mean"], "a3_error": st["sonine_a3"]["error"],
                      "rate_over_theory": w["mean"] / w["theory"], "rate_error": w["error"] / w["theory"],
                      "wall_s": s["wall_seconds"]})
    if not table:
        print(f"driven: no finished runs in {outdir}/runs to analyse (run the study first)")
        return
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    ee = np.linspace(0.25, 1.0, 200)
    a2_theory = 16 * (1 - ee) * (1 - 2 * ee**2) / (241 - 177 * ee + 30 * ee**2 * (1 - ee))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    style = {"edmd": ("o", "tab:blue", "edmd (pair kicks, 2 seeds)"), "softdem": ("s", "tab:red", "softdem (1 seed)")}
    for engine, (m, c, label) in style.items():
        rr = [r for r in table if r["engine"] == engine]
        off = -0.004 if engine == "edmd" else 0.004
        x = [r["e"] + off for r in rr]
        axes[0].errorbar(x, [r["T_over_theory"] for r in rr], yerr=[r["T_error"] for r in rr], fmt=m, color=c, label=label)
        axes[1].errorbar(x, [r["a2"] for r in rr], yerr=[r["a2_error"] for r in rr], fmt=m, color=c, label=label)
        axes[2].errorbar(x, [r["rate_over_theory"] for r in rr], yerr=[r["rate_error"] for r in rr], fmt=m, color=c,
                         label=label)
    axes[0].axhline(1, color="k", lw=1, ls="--", label="Enskog + driven a2 (theory.md 10.2)")
    axes[0].set(xlabel="e", ylabel="T / T_s(theory)", title="steady temperature")
    axes[1].plot(ee, a2_theory, "k--", lw=1, label="van Noije & Ernst 1998")
    axes[1].axhline(0, color="k", lw=0.5)
    axes[1].set(xlabel="e", ylabel="a2", title="second Sonine coefficient")
    axes[2].axhline(1, color="k", lw=1, ls="--", label="w_E(T_s)(1 - a2/16)")
    axes[2].set(xlabel="e", ylabel="collision rate / theory", title="collision rate")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle("white-noise driven steady state, N = 1000, phi = 0.1")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "steady.png"))
    plt.close(fig)
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("# The white-noise driven steady state against restitution\n\n")
        f.write("Generated by `studies/driven/run.py` (numbers from this run; docs/theory.md 10). Smooth spheres, "
                "N = 1000, phi = 0.1, noise for a steady velocity std of 1 m/s, 0.3 s (0.6 s at e = 0.95, 1.5 s at "
                "e = 0.99: at least ~25 correlation times of T) sampled every 0.5 ms; means "
                "after the MSER-5 cut with block-averaged standard errors (`steady.png`).\n\n")
        f.write("| engine | e | seed | T/T_s | a2 (theory) | a3 | rate/theory | wall s |\n|---|---|---|---|---|---|---|---|\n")
        for r in table:
            f.write(f"| {r['engine']} | {r['e']} | {r['seed']} | {r['T_over_theory']:.4f} +- {r['T_error']:.4f} | "
                    f"{r['a2']:.4f} +- {r['a2_error']:.4f} ({r['a2_theory']:.4f}) | {r['a3']:.4f} +- {r['a3_error']:.4f} | "
                    f"{r['rate_over_theory']:.4f} +- {r['rate_error']:.4f} | {r['wall_s']:.1f} |\n")
        pairs = []
        for e in RESTITUTIONS:
            h = [r["T_over_theory"] for r in table if r["engine"] == "edmd" and r["e"] == e]
            s_ = [r["T_over_theory"] for r in table if r["engine"] == "softdem" and r["e"] == e]
            if h and s_:
                pairs.append((e, s_[0] / np.mean(h)))
        if pairs:
            f.write("\nsoftdem's steady T over edmd's (mean of its seeds): " +
                    ", ".join(f"{r:.4f} at e = {e}" for e, r in pairs) + ".\n")
        f.write("\nThe theory (Enskog rate, molecular chaos, first Sonine correction) holds where dissipation is "
                "weak; toward e = 0.3 the driven gas is warmer, collides more often and has a larger a2 than it "
                "predicts: the velocity and density correlations that inelastic collisions build and the theory "
                "neglects. Toward e = 1 the temperature's correlation time T_s/(3 m D) grows as 1/(1 - e^2) (57 ms "
                "at e = 0.99), so those runs are longer; at 0.3 s the e = 0.99 seeds scattered beyond their error "
                "bars (T/T_s = 0.976 and 0.990; the summary warns below 50 correlation times). The velocity "
                "distribution's high-speed tails, driven and cooling, are in studies/tails.\n")
    variants = analyse_variants(outdir)
    print(json.dumps({"rows": len(table), "variant_rows": len(variants)}))


def analyse_variants(outdir):
    """Rough and viscoelastic spheres: T/T_s and (rough) T_rot/T_tr against their driven theories."""
    rows = []
    for p in POINTS:
        s = summary(outdir, p)
        if not s or s.get("status") != "ok" or "steady" not in s or variant(p) == "smooth":
            continue
        st = s["steady"]
        t, w = st["temperature"], st["collision_rate"]
        r = st.get("temperature_ratio", {"mean": float("nan"), "error": float("nan"), "theory": float("nan")})
        rows.append({"variant": variant(p), "engine": p["engine"], "e": p["contact.restitution"],
                     "seed": p["initial.seed"], "T_over_theory": t["mean"] / t["theory"],
                     "T_error": t["error"] / t["theory"], "ratio": r["mean"], "ratio_error": r["error"],
                     "ratio_theory": r["theory"], "rate_over_theory": w["mean"] / w["theory"],
                     "a2": st["sonine_a2"]["mean"], "wall_s": s["wall_seconds"]})
    if not rows:
        return rows
    with open(os.path.join(outdir, "variants.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    style = {"edmd": ("o", "tab:blue"), "softdem": ("s", "tab:red")}
    for engine, (m, c) in style.items():
        for ax, var in ((axes[0], "rough"), (axes[2], "viscoelastic")):
            rr = [r for r in rows if r["engine"] == engine and r["variant"] == var]
            off = -0.004 if engine == "edmd" else 0.004
            ax.errorbar([r["e"] + off for r in rr], [r["T_over_theory"] for r in rr],
                        yerr=[r["T_error"] for r in rr], fmt=m, color=c, label=engine)
        rr = [r for r in rows if r["engine"] == engine and r["variant"] == "rough"]
        off = -0.004 if engine == "edmd" else 0.004
        axes[1].errorbar([r["e"] + off for r in rr], [r["ratio"] for r in rr], yerr=[r["ratio_error"] for r in rr],
                         fmt=m, color=c, label=engine)
    th = sorted({(r["e"], r["ratio_theory"]) for r in rows if r["variant"] == "rough" and r["engine"] == "edmd"})
    axes[1].plot([x for x, _ in th], [y for _, y in th], "k--", lw=1, label="Walton's rule, b(R) = 0 (theory.md 10.6)")
    axes[0].axhline(1, color="k", lw=1, ls="--", label="Walton's rule + heating (theory.md 10.6)")
    axes[2].axhline(1, color="k", lw=1, ls="--", label="Enskog, averaged e(g) (theory.md 10.7)")
    axes[0].set(xlabel="e", ylabel="T_tr / T_s(theory)", title="rough spheres (mu = 0.1, beta0 = 0.33): T_tr")
    axes[1].set(xlabel="e", ylabel="T_rot / T_tr", title="rough spheres: T_rot / T_tr")
    axes[2].set(xlabel="e at 1 m/s", ylabel="T / T_s(theory)", title="smooth viscoelastic spheres: T")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle("white-noise driven steady state, N = 1000, phi = 0.1: rough and viscoelastic spheres")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "variants.png"))
    plt.close(fig)
    with open(os.path.join(outdir, "report.md"), "a") as f:
        f.write("\n## Rough and viscoelastic spheres\n\n")
        f.write("Rough: the base scene's mu = 0.1, beta0 = 0.33 (edmd: Walton's rule; softdem: Cundall-Strack with "
                "k_t/K1 = 0.2857, not the same tangential model), against Walton's rule with the heating "
                "(docs/theory.md 10.6). Viscoelastic: smooth, e at 1 m/s, softdem at dt = t_c/50 of the Hertz "
                "contact, against the Enskog rate with e(g) averaged over a Maxwellian (10.7). `variants.png`, "
                "`variants.csv`.\n\n")
        f.write("| spheres | engine | e | seed | T/T_s | T_rot/T_tr (theory) | rate/theory | wall s |\n"
                "|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            ratio = "-" if r["variant"] != "rough" else \
                f"{r['ratio']:.4f} +- {r['ratio_error']:.4f} ({r['ratio_theory']:.4f})"
            f.write(f"| {r['variant']} | {r['engine']} | {r['e']} | {r['seed']} | {r['T_over_theory']:.4f} +- "
                    f"{r['T_error']:.4f} | {ratio} | {r['rate_over_theory']:.4f} | {r['wall_s']:.1f} |\n")
    return rows


if __name__ == "__main__":
    study = sweep.Sweep("driven", os.path.join(sweep.ROOT, "studies", "scenes", "default.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
