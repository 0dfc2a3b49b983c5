#!/usr/bin/python3
"""One-page summary of a run: E(t)/E0 (translational, rotational, total) against Haff's law,
the local exponent n_eff(t) against 2t/(t + tau), velocity distributions and g(r).

Usage: /usr/bin/python3 studies/plot_run.py RUN.h5 [OUT.png]
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
import h5py  # noqa: E402
import numpy as np  # noqa: E402

from plotting import haff, local_exponent, plt, series  # noqa: E402


def main(path, out):
    with h5py.File(path, "r") as f:
        t, etr = series(f, "kinetic_energy_translational")
        _, erot = series(f, "kinetic_energy_rotational")
        tau = float(f["parameters/derived"][()].decode().split("Haff time (Maxwellian)")[1].split("=")[1].split()[0])
        e0 = etr[0] + erot[0]
        fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
        a = ax[0, 0]
        m = t > 0
        a.loglog(t[m], (etr[m] + erot[m]) / e0, label="total")
        a.loglog(t[m], etr[m] / e0, "--", label="translational")
        if np.any(erot > 0):
            a.loglog(t[m], erot[m] / e0, ":", label="rotational")
        a.loglog(t[m], haff(t[m], tau) * etr[0] / e0, "k-", lw=0.8, label=f"Haff, tau = {tau:.3g} s")
        a.set_xlabel("t [s]")
        a.set_ylabel("E / E0")
        a.legend()
        a.set_title(os.path.basename(path))
        a = ax[0, 1]
        tt, n = local_exponent(t, etr + erot)
        a.semilogx(tt / tau, n, label="n_eff, total")
        tt, n = local_exponent(t, etr)
        a.semilogx(tt / tau, n, "--", label="n_eff, translational")
        x = np.logspace(np.log10(tt[0] / tau), np.log10(tt[-1] / tau), 200)
        a.semilogx(x, 2 * x / (1 + x), "k-", lw=0.8, label="Haff: 2t/(t + tau)")
        a.set_xlabel("t / tau")
        a.set_ylabel("-d ln E / d ln t")
        a.set_ylim(-0.5, 3)
        a.legend()
        a = ax[1, 0]
        if "velocity_component_distribution" in f["observables"]:
            edges = f["observables/velocity_component_edges"][:]
            c = 0.5 * (edges[1:] + edges[:-1])
            tv, fv = series(f, "velocity_component_distribution")
            for k in np.unique(np.linspace(0, len(tv) - 1, 4).astype(int)):
                a.semilogy(c, np.where(fv[k] > 0, fv[k], np.nan), label=f"t = {tv[k]:.3g} s")
            a.semilogy(c, np.exp(-c ** 2 / 2) / np.sqrt(2 * np.pi), "k-", lw=0.8, label="Maxwell")
            a.set_xlabel("v_k / sqrt(T/m)")
            a.set_ylabel("f")
            a.legend()
        a = ax[1, 1]
        if "pair_distribution" in f["observables"]:
            r = f["observables/pair_distribution_r"][:]
            d = 2 * f["particles/all/radius"][0]
            tg, g = series(f, "pair_distribution")
            for k in np.unique(np.linspace(0, len(tg) - 1, 4).astype(int)):
                a.plot(r / d, g[k], label=f"t = {tg[k]:.3g} s")
            a.set_xlabel("r / d")
            a.set_ylabel("g(r)")
            a.legend()
        fig.savefig(out)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else os.path.splitext(sys.argv[1])[0] + ".png")
