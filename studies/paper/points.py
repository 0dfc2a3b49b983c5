"""The seed paper's grid (shared by run.py and the report)."""
SOLID_FRACTIONS = [0.05, 0.1, 0.2, 0.4]
RESTITUTIONS = [0.49, 0.85, 0.97]
FRICTIONS = [0.1, 0.0, 0.2]  # 0.1 is the paper's main case; 0 and 0.2 its side study
EDMD_SEEDS = [1, 2, 3]


def contact_duration(e):
    """Walton-Braun contact duration (pi/2)(1 + e) sqrt(m*/K1) for the default scene's Hertz-matched
    K1 = 5.72198e5 N/m and m* = m/2 = 6.54e-7 kg (edmd check prints the same)."""
    return 1.5707963267948966 * (1 + e) * (6.54e-7 / 5.72198e5) ** 0.5


def points():
    pts = []
    for mu in FRICTIONS:
        for phi in SOLID_FRACTIONS:
            for e in RESTITUTIONS:
                # Distributions every 2nd sample (block of 2, ~6 % of t late in the run), so that the
                # paper's averaging windows of Figs. 1-3 each have their own block.
                base = {"box.solid_fraction": phi, "contact.restitution": e, "contact.friction": mu,
                        "observers.every": 2}
                for seed in EDMD_SEEDS if mu == 0.1 else [1]:
                    # The TC duration is the soft contact's duration: the hard-sphere counterpart of
                    # the DEM model, and the guard against inelastic collapse (docs/theory.md 4.2).
                    pts.append({"engine": "edmd", **base, "initial.seed": seed, "edmd.tc": f"{contact_duration(e):.4e}"})
                if mu == 0.1 or e == 0.85:
                    pts.append({"engine": "softdem", **base, "initial.seed": 1})
    return pts
