#!/usr/bin/python3
"""One-page summary of a run: E(t)/E0 (translational, rotational, total) against the scene's own
cooling theory (Haff's law for smooth spheres, the Walton-rule kinetic theory for rough ones;
docs/theory.md), the local exponent n_eff(t), velocity distributions and g(r).

Usage: /usr/bin/python3 studies/plot_run.py RUN.h5 [OUT] [--format png|pdf|svg]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
import h5py  # noqa: E402
import numpy as np  # noqa: E402

from plotting import haff, local_exponent, plt, series  # noqa: E402


def grid(f, name):
    """A time-independent grid (bin edges, the r grid): /parameters/NAME, or /observables/NAME in
    files written before 2026-12-17."""
    return f[f"parameters/{name}"][:] if f"parameters/{name}" in f else f[f"observables/{name}"][:]


def theory(f, t):
    """The theory's E_tr, E_rot at t and its name: the run's own series if it wrote them, else
    Haff's law with the smooth-sphere tau of /parameters/derived (older files)."""
    obs = f["observables"]
    if "theory_kinetic_energy_translational" in obs:
        g = obs["theory_kinetic_energy_translational"]
        name = g.attrs.get("theory", "theory")
        name = name.decode() if isinstance(name, bytes) else str(name)
        _, rot = series(f, "theory_kinetic_energy_rotational")
        return g["value"][:], rot, name
    derived = f["parameters/derived"][()].decode()
    tau = float(derived.split("Haff time (Maxwellian)")[1].split("=")[1].split()[0])
    _, etr = series(f, "kinetic_energy_translational")
    _, erot = series(f, "kinetic_energy_rotational")
    return etr[0] * haff(t, tau), np.full_like(t, erot[0]), f"Haff's law, tau = {tau:.3g} s (smooth spheres)"


def haff_tau_of(t, e):
    """Haff time from the curve itself: where E/E0 = 1/4 (t = tau for Haff's law)."""
    r = e / e[0]
    k = np.nonzero(r <= 0.25)[0]
    return t[k[0]] if len(k) else t[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="an H5MD file written by edmd or softdem")
    ap.add_argument("out", nargs="?", help="output file (default: RUN with the format's extension)")
    ap.add_argument("--format", choices=["png", "pdf", "svg"], default=None,
                    help="figure format (default: from OUT's extension, else png)")
    a = ap.parse_args()
    fmt = a.format or (os.path.splitext(a.out)[1][1:] if a.out and os.path.splitext(a.out)[1] else "png")
    if fmt not in ("png", "pdf", "svg"):
        ap.error(f"unknown format {fmt!r} (png, pdf or svg)")
    out = a.out or os.path.splitext(a.run)[0] + "." + fmt
    try:
        f = h5py.File(a.run, "r")
    except OSError as err:
        sys.exit(f"plot_run: cannot open {a.run}: {err}")
    with f:
        t, etr = series(f, "kinetic_energy_translational")
        _, erot = series(f, "kinetic_energy_rotational")
        th_tr, th_rot, name = theory(f, t)
        tau = haff_tau_of(t, th_tr)
        e0 = etr[0] + erot[0]
        fig, ax = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
        fig.suptitle(f"{os.path.basename(a.run)}; theory: {name}", fontsize=9)
        m = t > 0
        x = ax[0, 0]
        x.loglog(t[m], (etr[m] + erot[m]) / e0, "C0-", label="total")
        x.loglog(t[m], etr[m] / e0, "C1-", label="translational")
        if np.any(erot > 0):
            x.loglog(t[m], erot[m] / e0, "C2-", label="rotational")
        x.loglog(t[m], th_tr[m] / e0, "C1:", lw=1.2, label="theory, translational")
        if np.any(th_rot > 0):
            x.loglog(t[m], th_rot[m] / e0, "C2:", lw=1.2, label="theory, rotational")
        x.set_xlabel("t [s]")
        x.set_ylabel("E / E0")
        x.legend(fontsize=8)
        x = ax[0, 1]
        tt, n = local_exponent(t, etr + erot)
        x.semilogx(tt / tau, n, "C0-", label="n_eff, total")
        tt, n = local_exponent(t, etr)
        x.semilogx(tt / tau, n, "C1-", label="n_eff, translational")
        tth, nth = local_exponent(t, th_tr)
        x.semilogx(tth / tau, nth, "k:", lw=1.2, label="theory, translational")
        x.set_xlabel(f"t / tau_1/4  (tau_1/4 = {tau:.3g} s: where the theory's E_tr/E0 = 1/4, the Haff time of Haff's law)")
        x.set_ylabel("-d ln E / d ln t")
        x.set_ylim(-0.5, 3)
        x.legend(fontsize=8)
        x = ax[1, 0]
        if "velocity_component_distribution" in f["observables"]:
            edges = grid(f, "velocity_component_edges")
            c = 0.5 * (edges[1:] + edges[:-1])
            tv, fv = series(f, "velocity_component_distribution")
            for i, k in enumerate(np.unique(np.linspace(0, len(tv) - 1, 4).astype(int))):
                x.semilogy(c, np.where(fv[k] > 0, fv[k], np.nan), f"C{i}-", label=f"t = {tv[k]:.3g} s")
            x.semilogy(c, np.exp(-c ** 2 / 2) / np.sqrt(2 * np.pi), "k:", lw=1.2, label="Maxwell")
            x.set_xlabel("v_k / sqrt(T/m)")
            x.set_ylabel("f")
            x.legend(fontsize=8)
        else:
            x.set_axis_off()
            x.text(0.5, 0.5, "no velocity distributions in this run", ha="center", transform=x.transAxes)
        x = ax[1, 1]
        if "pair_distribution" in f["observables"]:
            r = grid(f, "pair_distribution_r")
            d = 2 * f["particles/all/radius"][0]
            tg, g = series(f, "pair_distribution")
            for i, k in enumerate(np.unique(np.linspace(0, len(tg) - 1, 4).astype(int))):
                x.plot(r / d, g[k], f"C{i}-", label=f"t = {tg[k]:.3g} s")
            x.axhline(1.0, color="k", lw=0.6, ls=":", label="g = 1")
            x.set_xlabel("r / d")
            x.set_ylabel("g(r)")
            x.legend(fontsize=8)
        else:
            x.set_axis_off()
            x.text(0.5, 0.5, "no g(r) in this run", ha="center", transform=x.transAxes)
        fig.savefig(out, format=fmt, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
