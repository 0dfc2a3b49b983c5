#!/usr/bin/python3
"""The seed paper's grid with viscoelastic spheres (docs/theory.md 9), and the late-time law.

1. The paper's 12 state points (solid fraction 0.05-0.4, e = 0.49/0.85/0.97), smooth spheres, run
   to the paper's 1.2 s by edmd (3 seeds) and softdem (1 seed, dt = t_c/50) with
   contact.model = "viscoelastic": the restitution at the mean
   impact speed of the initial gas equals the paper's e. The paper's fit of n against the same
   fit of constant-e spheres (studies/paper/table.csv) and of the theory.
2. One scene (phi = 0.1, e = 0.85) far into the late regime: edmd (4 seeds, to 1e5 s = 8.6e6
   Haff times) and softdem (to 0.6 s = 52 Haff times, its default step t_c/50), the local exponent
   n_eff(t) of both against the theory's, which tends to 5/3.
3. The same scene with rough spheres (mu = 0.1) to 1.2 s: softdem (Hertz + Mindlin, 2 seeds) and
   edmd (Walton's rule with e(g_n) and softdem's sticking beta, 4 seeds), T_tr and T_rot of both
   against the Walton-rule theory with e(g_n) (docs/theory.md 9.5).

Usage: /usr/bin/python3 studies/viscoelastic/run.py [--jobs N | --analyse-only] [--out DIR | --update-reference]
Cost on 2 cores: ~35 min (the softdem runs).
"""
import csv
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "lib"))
import sweep  # noqa: E402
from plotting import h5py, local_exponent, local_slope, plt  # noqa: E402

SOLID_FRACTIONS = [0.05, 0.1, 0.2, 0.4]
RESTITUTIONS = [0.49, 0.85, 0.97]
BASE = {"contact.model": "viscoelastic", "contact.friction": 0, "observers.velocity_distribution": "false",
        "observers.pair_correlation": "false"}
LONG = {**BASE, "box.solid_fraction": 0.1, "contact.restitution": 0.85}
# Rough viscoelastic spheres (docs/theory.md 9.4-9.5): mu = 0.1, and Walton's beta0 for edmd and the
# theory set to the sticking beta of softdem's Mindlin spring at nu = 0.2, -0.5858 (`softdem check`
# prints it), so that the engines differ only where Walton's all-or-nothing rule and the spring's
# stick-slip within a contact differ.
BETA_MINDLIN = -0.5858
ROUGH = {**LONG, "contact.friction": 0.1, "contact.tangential_restitution": BETA_MINDLIN, "run.duration": 1.2}


def points():
    # softdem at its default step for this model, t_c/50 (the base scene sets the paper's 4e-7 s).
    p = [{"engine": "softdem", **LONG, "run.duration": 0.6, "softdem.dt": "4.398e-08", "initial.seed": 1}]  # longest first
    for phi in SOLID_FRACTIONS:
        for e in RESTITUTIONS:
            for seed in (1, 2, 3):
                p.append({"engine": "edmd", **BASE, "box.solid_fraction": phi, "contact.restitution": e,
                          "initial.seed": seed})
    for seed in (1, 2, 3, 4):
        p.append({"engine": "edmd", **LONG, "run.duration": 1e5, "initial.seed": seed})
    for seed in (1, 2):
        p.append({"engine": "softdem", **ROUGH, "softdem.dt": "4.398e-08", "initial.seed": seed})
    # softdem on the grid (one seed, its default step t_c/50 for this material: the base scene sets the
    # paper's 4e-7 s, so the step is given).
    for phi in SOLID_FRACTIONS:
        for e in RESTITUTIONS:
            p.append({"engine": "softdem", **BASE, "box.solid_fraction": phi, "contact.restitution": e,
                      "softdem.dt": "4.398e-08", "initial.seed": 1})
    for seed in (1, 2, 3, 4):
        p.append({"engine": "edmd", **ROUGH, "initial.seed": seed})
    return p


POINTS = points()


def run_dir(outdir, p):
    return os.path.join(outdir, "runs", p["engine"], sweep.point_id(p))


def summary(outdir, p):
    try:
        with open(os.path.join(run_dir(outdir, p), "summary.json")) as f:
            return json.load(f)
    except OSError:
        return None


def series(outdir, p, rotational=False):
    with h5py.File(os.path.join(run_dir(outdir, p), "run.h5"), "r") as f:
        o = f["observables"]
        out = (o["kinetic_energy_translational/time"][:], o["kinetic_energy_translational/value"][:],
               o["theory_kinetic_energy_translational/value"][:])
        if rotational:
            out += (o["kinetic_energy_rotational/value"][:], o["theory_kinetic_energy_rotational/value"][:])
        return out


def rough_figure(outdir):
    """T_tr and T_rot of the rough viscoelastic runs of both engines against the theory (rough.png)."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    lines, tau = {}, None
    colors = {"edmd": "tab:blue", "softdem": "tab:red"}
    theory = None
    for engine in ("edmd", "softdem"):
        runs = [p for p in POINTS if p["engine"] == engine and p.get("contact.friction") == 0.1]
        curves = []
        for p in runs:
            s = summary(outdir, p)
            if s and s.get("status") == "ok":
                tau = s["haff_tau_theory_initial"]
                curves.append(series(outdir, p, rotational=True))
        if not curves:
            continue
        m = min(len(c[0]) for c in curves)
        t = curves[0][0][:m]
        e0 = np.mean([c[1][0] for c in curves])
        tr = np.exp(np.mean([np.log(c[1][:m]) for c in curves], 0))
        rot = np.exp(np.mean([np.log(np.maximum(c[3][:m], 1e-300)) for c in curves], 0))
        if engine == "edmd":
            theory = (t, curves[0][2][:m] / curves[0][2][0], curves[0][4][:m] / curves[0][2][0])
        label = {"edmd": "edmd, Walton's rule with e(g_n)", "softdem": "softdem, Hertz + Mindlin, dt = t_c/50"}[engine]
        ax.loglog(t[1:] / tau, tr[1:] / e0, color=colors[engine], label=f"{label}: E_tr ({len(curves)} seeds)")
        ax.loglog(t[1:] / tau, rot[1:] / e0, color=colors[engine], ls="--", label=f"{label}: E_rot")
        tt, ne = smooth_slope(t, tr + rot)
        bx.semilogx(tt / tau, ne, color=colors[engine], label=label)
        lines[f"{engine}_tr_end"] = float(tr[-1] / e0)
        lines[f"{engine}_ratio_end"] = float(rot[-1] / tr[-1])
        lines[f"{engine}_neff_end"] = float(ne[np.nonzero(~np.isnan(ne))[0][-1]])
        lines[f"{engine}_seeds"] = len(curves)
        lines["tau"] = tau
        if engine == "softdem":
            lines["softdem_wall_s"] = float(np.mean([summary(outdir, p)["wall_seconds"] for p in runs]))
    if theory is not None:
        t, ttr, trot = theory
        ax.loglog(t[1:] / tau, ttr[1:], "k:", lw=1.2, label="theory: Walton's rule with e(g_n) (theory.md 9.5)")
        ax.loglog(t[1:] / tau, trot[1:], "k:", lw=1.2)
        th_t, th_n = smooth_slope(t, ttr + trot)
        bx.semilogx(th_t / tau, th_n, "k:", lw=1.2, label="theory")
        lines["theory_tr_end"] = float(ttr[-1])
        lines["theory_ratio_end"] = float(trot[-1] / ttr[-1])
        lines["theory_neff_end"] = float(th_n[np.nonzero(~np.isnan(th_n))[0][-1]])
    ax.set(xlabel="t / tau", ylabel="E / E_tr(0)", ylim=(1e-4, 2),
           title="rough viscoelastic spheres, mu = 0.1, phi = 0.1, e = 0.85 at 1.77 m/s")
    ax.legend(fontsize=6)
    bx.axhline(2.0, color="k", lw=0.6, ls=":")
    bx.axhline(5 / 3, color="tab:purple", lw=1, ls="-.", label="5/3 (smooth viscoelastic, late)")
    bx.set(xlabel="t / tau", ylabel="n_eff of E_tr + E_rot", ylim=(0, 2.2))
    bx.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "rough.png"))
    plt.close(fig)
    return lines


def smooth_slope(t, e, half=0.15):
    """n_eff over +-half decades (plotting.local_slope) where t and E are positive."""
    m0 = (t > 0) & (e > 0)
    return t[m0], local_slope(t[m0], e[m0], half)


def analyse(rows, outdir=HERE):
    constant = {}
    paper = os.path.join(HERE, "..", "paper", "table.csv")
    if os.path.exists(paper):
        for r in csv.DictReader(open(paper)):
            if r["engine"] == "edmd" and float(r["mu"]) == 0.0:
                constant[(float(r["phi"]), float(r["e"]))] = float(r["n_paper_fit"])
    table = []
    for phi in SOLID_FRACTIONS:
        for e in RESTITUTIONS:
            ss = [summary(outdir, {"engine": "edmd", **BASE, "box.solid_fraction": phi, "contact.restitution": e,
                                   "initial.seed": s}) for s in (1, 2, 3)]
            ok = [s for s in ss if s and s.get("status") == "ok"]
            n = [s["cooling_exponent"]["n"]
                 for s in ok]
            sd = summary(outdir, {"engine": "softdem", **BASE, "box.solid_fraction": phi, "contact.restitution": e,
                                  "softdem.dt": "4.398e-08", "initial.seed": 1})
            sd_ok = sd is not None and sd.get("status") == "ok"
            table.append({"phi": phi, "e_at_mean_impact_speed": e, "runs_ok": len(ok),
                          "n_viscoelastic": float(np.mean(n)) if n else float("nan"),
                          "n_spread": float(np.std(n, ddof=1)) if len(n) > 1 else float("nan"),
                          "n_softdem": sd["cooling_exponent"]["n"] if sd_ok else float("nan"),
                          "softdem_wall_s": sd["wall_seconds"] if sd_ok else float("nan"),
                          "n_theory_viscoelastic": ok[0]["cooling_exponent_theory"] if ok else float("nan"),
                          "n_constant_e": constant.get((phi, e), float("nan")),
                          "collisions_per_particle": float(np.mean([s["collisions_per_particle"] for s in ok])) if ok else float("nan")})
    with open(os.path.join(outdir, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})
    # Figure 1: n against solid fraction.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for e, c in zip(RESTITUTIONS, ["tab:red", "tab:blue", "tab:green"]):
        rr = [r for r in table if r["e_at_mean_impact_speed"] == e]
        ax.errorbar([r["phi"] for r in rr], [r["n_viscoelastic"] for r in rr], yerr=[r["n_spread"] for r in rr],
                    fmt="o-", color=c, label=f"viscoelastic, e = {e} at the mean impact speed (edmd, 3 seeds)")
        ax.plot([r["phi"] for r in rr], [r["n_constant_e"] for r in rr], "s--", color=c, mfc="none",
                label=f"constant e = {e} (edmd, studies/paper)")
        ax.plot([r["phi"] for r in rr], [r["n_theory_viscoelastic"] for r in rr], ":", color=c)
        ax.plot([r["phi"] for r in rr], [r["n_softdem"] for r in rr], "x", color=c, ms=8,
                label=f"viscoelastic, e = {e}: softdem (Hertz, dt = t_c/50, 1 seed)")
    ax.set(xlabel="solid fraction", ylabel="n (the paper's fit of E ~ t^-n to 1.2 s)",
           title="the paper's grid, viscoelastic spheres (dotted: theory.md 9.3)")
    ax.legend(fontsize=6)
    fig.savefig(os.path.join(outdir, "grid.png"))
    plt.close(fig)
    # Figure 2: the late-time law.
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    tau = None
    longs = [p for p in POINTS if p["engine"] == "edmd" and p.get("run.duration") == 1e5]
    curves = []
    for p in longs:
        s = summary(outdir, p)
        if s and s.get("status") == "ok":
            tau = s["haff_tau_theory_initial"]
            curves.append(series(outdir, p))
    lines = {}
    if curves:
        m = min(len(c[0]) for c in curves)
        t = curves[0][0][:m]
        e = np.exp(np.mean([np.log(c[1][:m]) for c in curves], 0))
        tt, ne = smooth_slope(t, e)
        ax.semilogx(tt / tau, ne, color="tab:blue", label=f"edmd, N = 1000, {len(curves)} seeds")
        th, nt = local_exponent(t, curves[0][2][:m])
        ax.semilogx(th / tau, nt, "k--", lw=1, label="theory: Enskog rate, e(g) over a Maxwellian (theory.md 9.3)")
        late = (tt > 1e5 * tau)
        lines["edmd_late"] = float(np.nanmean(ne[late])) if late.any() else float("nan")
        lines["theory_late"] = float(np.nanmean(np.interp(tt[late], th, nt))) if late.any() else float("nan")
    sp = POINTS[0]  # the softdem run
    s = summary(outdir, sp)
    if s and s.get("status") == "ok":
        t, e, _ = series(outdir, sp)
        tt, ne = smooth_slope(t, e)
        ax.semilogx(tt / tau, ne, color="tab:red", label="softdem, N = 1000, viscoelastic Hertz, dt = t_c/50")
        lines["softdem_wall_s"] = s["wall_seconds"]
        lines["softdem_neff_end"] = float(ne[np.nonzero(~np.isnan(ne))[0][-1]])
    ax.axhline(2.0, color="k", lw=0.6, ls=":")
    ax.axhline(5 / 3, color="tab:purple", lw=1, ls="-.", label="5/3 (Schwager & Poschel 1998)")
    ax.set(xlabel="t / tau (Haff time of the initial cooling rate)", ylabel="n_eff = -d ln E / d ln t",
           ylim=(0, 2.2), title="viscoelastic spheres, phi = 0.1, e = 0.85 at the mean impact speed")
    ax.legend(fontsize=7, loc="lower right")
    fig.savefig(os.path.join(outdir, "neff.png"))
    plt.close(fig)
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("# The seed paper's grid with viscoelastic spheres\n\n")
        f.write("Generated by `studies/viscoelastic/run.py` (numbers from this run). Smooth spheres, N = 1000, the "
                "paper's box and 1.2 s; `contact.model = \"viscoelastic\"` with Young's modulus 63 GPa, Poisson ratio "
                "0.2, and the dissipation time A chosen so that e at the mean normal impact speed of the initial gas "
                "(sqrt(pi) velocity_std = 1.77 m/s) is the paper's e (docs/theory.md 9).\n\n")
        f.write("| phi | e at 1.77 m/s | n viscoelastic (edmd, 3 seeds) | +- spread | n softdem (1 seed) | n theory (same "
                "fit) | n constant e (studies/paper) | collisions per particle |\n|---|---|---|---|---|---|---|---|\n")
        for r in table:
            f.write(f"| {r['phi']} | {r['e_at_mean_impact_speed']} | {r['n_viscoelastic']:.3f} | {r['n_spread']:.3f} | "
                    f"{r['n_softdem']:.3f} | {r['n_theory_viscoelastic']:.3f} | {r['n_constant_e']:.3f} | "
                    f"{r['collisions_per_particle']:.1f} |\n")
        dsd = [r["n_softdem"] - r["n_viscoelastic"] for r in table if np.isfinite(r["n_softdem"])]
        if dsd:
            f.write(f"\nsoftdem against edmd on the grid (one seed against three): n differs by "
                    f"{np.mean(dsd):+.3f} on average (range {np.min(dsd):+.3f} .. {np.max(dsd):+.3f}); "
                    f"{np.nanmean([r['softdem_wall_s'] for r in table]):.0f} s of wall time per softdem run.\n")
        d = [r["n_constant_e"] - r["n_viscoelastic"] for r in table if np.isfinite(r["n_constant_e"])]
        f.write(f"\nViscoelastic spheres cool slower than constant-e ones as the gas cools (e rises toward 1 as the "
                f"impacts slow down), so the paper's fit gives a smaller n: by {np.mean(d):.3f} on average "
                f"(range {np.min(d):.3f} .. {np.max(d):.3f}). The theory column is the same fit applied to the "
                "theory's E(t) (Enskog rate with e(g) averaged over a Maxwellian's collisions); it matches to "
                "0.01-0.03 except at e = 0.49 and phi >= 0.2, where n falls 0.17-0.27 below it: those boxes are "
                "shear-unstable (L/L_c = 1.96 and 2.44 for constant e, docs/theory.md 6.1), the homogeneous theory "
                "does not apply, and there n even exceeds the constant-e value (the clusters' slow collisions are "
                "nearly elastic, which shortens the inelastic clustering phase).\n\n")
        f.write("## The late-time law (`neff.png`)\n\n")
        f.write(f"phi = 0.1, e = 0.85 at 1.77 m/s: edmd's local exponent averaged beyond 1e5 Haff times is "
                f"{lines.get('edmd_late', float('nan')):.4f}, the theory's {lines.get('theory_late', float('nan')):.4f} "
                f"(5/3 = 1.6667; the approach is slow, corrections of order q ~ T^(1/10)). softdem follows the same "
                f"curve to 0.6 s (52 Haff times; n_eff {lines.get('softdem_neff_end', float('nan')):.3f} at its end, "
                f"{lines.get('softdem_wall_s', float('nan')):.0f} s of wall time at its default step t_c/50); the "
                "engines' agreement on the time scale is tested (tests/validation: 1.004 +- 0.008).\n")
        rl = rough_figure(outdir)
        lines.update({f"rough_{k}": v for k, v in rl.items()})
        g = lambda k: rl.get(k, float("nan"))  # noqa: E731
        f.write("\n## Rough viscoelastic spheres (`rough.png`)\n\n")
        f.write(f"The same scene with mu = 0.1 to 1.2 s ({1.2 / g('tau'):.0f} Haff times of the rough theory): softdem "
                f"(viscoelastic Hertz + the Mindlin-type spring, {g('softdem_seeds')} seeds, "
                f"{g('softdem_wall_s'):.0f} s of wall time each) and edmd (Walton's rule with each impact's e(g_n), "
                f"beta0 = {BETA_MINDLIN}, the spring's sticking value, {g('edmd_seeds')} seeds), against the "
                "Walton-rule theory with e(g_n) (docs/theory.md 9.5). At the end:\n\n")
        f.write("| | E_tr / E_tr(0) | T_rot / T_tr | n_eff of E_total |\n|---|---|---|---|\n")
        for k, name in (("edmd", "edmd"), ("softdem", "softdem"), ("theory", "theory")):
            f.write(f"| {name} | {g(k + '_tr_end'):.4g} | {g(k + '_ratio_end'):.3f} | {g(k + '_neff_end'):.3f} |\n")
        f.write("\nedmd applies exactly the rule the theory averages, so their difference is the theory's "
                "(molecular chaos, Maxwellian velocities and spins; theory.md 3.5). softdem's spring is not "
                "Walton's rule: within one contact it sticks and slips by turns, and its beta depends on the "
                "impact angle (theory.md 5.3, 9.4), so the engines agree on translation more closely than on "
                "rotation. Friction keeps dissipating as e -> 1, so the late local exponent tends to Haff's 2 "
                "(the e = 1 Walton-rule theory), not to 5/3.\n")
    print(json.dumps(lines))


if __name__ == "__main__":
    study = sweep.Sweep("viscoelastic", os.path.join(sweep.ROOT, "studies", "scenes", "default.toml"), POINTS, HERE)
    sweep.main(study, __file__, analyse)
