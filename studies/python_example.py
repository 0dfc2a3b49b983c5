#!/usr/bin/python3
"""The default scene through both engines from Python, the way a notebook would use the toolkit
(docs/python.md): run, read the observables as numpy arrays, compare with the scene's own theory.

Usage: PYTHONPATH=build/python /usr/bin/python3 studies/python_example.py [OUT_DIR]
Writes OUT_DIR/python_example.png (default out/python_example) and prints n and tau_fit per engine.
"""
import os
import sys

import granular_gas as gg

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "lib"))
from plotting import plt  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "out", "python_example")
os.makedirs(out, exist_ok=True)
scene = os.path.join(HERE, "scenes", "default.toml")
fig, ax = plt.subplots(figsize=(6, 4.5))
for engine, color in (("edmd", "C0"), ("softdem", "C3")):
    # Smooth spheres, 500 of them, 0.3 s: a few seconds per engine (softdem at the scene's pinned
    # softdem.dt = 4e-7 s, the paper's step; "softdem.dt": "" would unset it for the default t_c/50).
    run = gg.run(scene, engine=engine, output=os.path.join(out, f"{engine}.h5"), overwrite=True,
                 set={"particles.count": 500, "contact.friction": 0, "run.duration": 0.3})
    e = run.observables["kinetic_energy_translational"]
    theory = run.observables["theory_kinetic_energy_translational"]
    s = run.summary
    print(f"{engine}: n = {s['cooling_exponent']['n']:.3f} (theory {s['cooling_exponent_theory']:.3f}), "
          f"tau_fit = {s['haff_tau_fit']:.4g} s (theory {s['haff_tau_theory']:.4g} s, {s['theory']})")
    ax.loglog(e.time[1:], e.value[1:] / e.value[0], color=color, label=f"{engine}")
ax.loglog(theory.time[1:], theory.value[1:] / theory.value[0], "k--", lw=0.8,
          label=f"theory: {theory.attrs.get('theory', '')}"[:80])
ax.set_xlabel("t [s]")
ax.set_ylabel("E_tr(t) / E_tr(0)")
ax.set_title("default scene, 500 smooth spheres, through granular_gas", fontsize=8)
ax.legend(fontsize=7)
fig.savefig(os.path.join(out, "python_example.png"))
print(f"python_example: {os.path.join(out, 'python_example.png')}")
