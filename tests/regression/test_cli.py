#!/usr/bin/python3
"""Command-line contract of an engine: exit codes, error messages, files (docs/cli.md).

Usage: test_cli.py ENGINE_BINARY SOURCE_DIR. Prints 'N passed, N failed' and exits non-zero on failure.
"""
import json
import os
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

engine, source = sys.argv[1], sys.argv[2]
name = os.path.basename(engine)
scene = os.path.join(source, "studies", "scenes", "default.toml")
tmp = tempfile.mkdtemp(prefix=f"gg_cli_{name}_")
check = Checks()


def run(*args):
    return subprocess.run([engine, *args], capture_output=True, text=True, timeout=300)



# check prints the resolved scene and derived quantities
r = run("check", scene)
check("check exit 0", r.returncode == 0, r.stderr)
check("check box side", "0.0173647 m (17.365 mm) = 17.365 diameters" in r.stdout, r.stdout[-2000:])
check("check Haff tau", "tau   = 0.0122534 s" in r.stdout, r.stdout[-2000:])

# bad input: exit 2 with key, value and range
bad = {
    "contact.restitution=1.5": ["contact.restitution", "1.5", "(0.0, 1.0]"],
    "box.solid_fraction=0.9": ["box.solid_fraction", "0.9"],
    "particles.count=1": ["particles.count", "[2, 100000000]"],
    "contact.restitutoin=0.5": ["unknown key", "contact.restitution"],
    "softdem.dt=-1": ["softdem.dt", "-1"],
}
for assignment, fragments in bad.items():
    r = run("run", scene, "--set", assignment, "--output", os.path.join(tmp, "bad.h5"))
    check(f"{assignment} exit 2", r.returncode == 2, f"rc={r.returncode} {r.stderr}")
    for f in fragments:
        check(f"{assignment} names {f}", f in r.stderr, r.stderr)
    check(f"{assignment} runs nothing", not os.path.exists(os.path.join(tmp, "bad.h5")))
with open(os.path.join(tmp, "bad.toml"), "w") as fh:
    fh.write("[contact]\nrestitution = 1.5\n")
r = run("check", os.path.join(tmp, "bad.toml"))
check("file restitution 1.5 exit 2", r.returncode == 2 and "contact.restitution" in r.stderr and "1.5" in r.stderr, r.stderr)
r = run("run", "/nonexistent.toml")
check("missing scene exit 2", r.returncode == 2 and "/nonexistent.toml" in r.stderr, r.stderr)
r = run("run", scene, "--output", "/nonexistent-dir/out.h5")
check("unwritable output exit 2", r.returncode == 2 and "output.file" in r.stderr, r.stderr)
r = run("frobnicate")
check("bad subcommand exit 2", r.returncode == 2 and "unknown subcommand 'frobnicate'" in r.stderr, r.stderr)
# softdem impact: a binary collision at the scene's step, as a table and as JSON; bad input exit 2
if name == "softdem":
    r = run("impact", scene, "--angles", "0", "45", "--phases", "8", "--json")
    j = json.loads(r.stdout) if r.returncode == 0 else {}
    rows = j.get("rows", [])
    check("impact --json", r.returncode == 0 and len(rows) == 2 and abs(rows[0]["restitution_model"] - 0.85) < 1e-6
          and rows[0]["restitution_worst_error"] > 1e-3, r.stdout + r.stderr)  # dt = 4e-7 s: 7.8 steps per contact
    r = run("impact", scene, "--set", "softdem.dt=6e-8", "--angles", "30")
    check("impact table", r.returncode == 0 and "beta_model" in r.stdout and "50" in r.stdout, r.stdout + r.stderr)
    for bad, why in ((["--angles", "95"], "--angles 95"), (["--set", "softdem.dt=1e-5"], "stability limit"), (["--phases", "0"], "phases"),
                     (["--set", "contact.restitution=2"], "contact.restitution")):
        r = run("impact", scene, *bad)
        check(f"impact {' '.join(bad)} refused", r.returncode == 2 and why in r.stderr, r.stderr)
else:
    r = run("impact", scene)
    check("edmd has no impact", r.returncode == 2 and "unknown subcommand 'impact'" in r.stderr, r.stderr)
r = run("--version")
check("--version", r.returncode == 0 and name in r.stdout and "granular-gas" in r.stdout, r.stdout + r.stderr)
# --set trims spaces around '='; suggestions only for near misses
r = run("check", scene, "--set", " contact.restitution = 0.9 ")
check("--set trims spaces", r.returncode == 0 and "restitution = 0.9" in r.stdout, r.stderr)
r = run("check", scene, "--set", "zzzzzz.qqqq=1")
check("no suggestion for a far key", r.returncode == 2 and "did you mean" not in r.stderr and "[contact]" in r.stderr,
      r.stderr)
# a solid fraction that placement cannot reach is refused by check, and run writes nothing
r = run("check", scene, "--set", "box.solid_fraction=0.7")
check("check refuses an unplaceable fraction", r.returncode == 2 and "box.solid_fraction" in r.stderr, r.stderr)
r = run("run", scene, "--set", "box.solid_fraction=0.7", "--output", os.path.join(tmp, "dense.h5"))
check("run refuses an unplaceable fraction, no file", r.returncode == 2 and not os.path.exists(
    os.path.join(tmp, "dense.h5")), r.stderr)
# --threads: edmd is serial and says so; 0 threads is out of range for both
r = run("run", scene, "--threads", "0", "--output", os.path.join(tmp, "bad.h5"))
check("--threads 0 exit 2", r.returncode == 2 and "--threads" in r.stderr, r.stderr)
if name == "edmd":
    r = run("run", scene, "--threads", "2", "--output", os.path.join(tmp, "bad.h5"))
    check("edmd --threads 2 exit 2", r.returncode == 2 and "--threads 2" in r.stderr and "one thread" not in r.stdout,
          r.stderr)
    check("edmd --threads 2 runs nothing", not os.path.exists(os.path.join(tmp, "bad.h5")))

# a short real run: summary fields and a readable H5MD file
out = os.path.join(tmp, "run.h5")
r = run("run", scene, "--set", "run.duration=0.05", "--set", "particles.count=300", "--output", out,
        "--summary", "-", "--quiet")
check("run exit 0", r.returncode == 0, r.stderr)
try:
    summary = json.loads(r.stdout)
except json.JSONDecodeError:
    summary = {}
for key in ["engine", "status", "particles", "solid_fraction", "restitution", "friction", "t_end", "events",
            "collisions", "collisions_per_particle", "collisions_per_particle_theory", "steps", "wall_seconds", "sampling_seconds", "energy_initial", "energy_final",
            "translational_energy_final", "rotational_energy_final", "haff_tau_theory", "haff_tau_fit",
            "cooling_exponent", "output"]:
    check(f"summary has {key}", key in summary, str(summary)[:300])
check("summary status ok", summary.get("status") == "ok")
check("sampling time is part of the wall time",
      0 < summary.get("sampling_seconds", -1) <= summary.get("wall_seconds", 0), str(summary)[:300])
check("summary counts checkpoints", summary.get("checkpoints") == 0, str(summary.get("checkpoints")))
# An elastic gas does not cool: no Haff time from the edge of the fit's search range.
r = run("run", scene, "--set", "run.duration=0.02", "--set", "particles.count=300", "--set", "contact.restitution=1",
        "--set", "contact.friction=0", "--output", os.path.join(tmp, "elastic.h5"), "--summary", "-")
try:
    elastic = json.loads(r.stdout)
except json.JSONDecodeError:
    elastic = {}
check("elastic run: no Haff fit", r.returncode == 0 and elastic.get("haff_tau_fit") is None
      and "no cooling" in elastic.get("haff_fit_note", "") and "no cooling" in r.stderr,
      f"{elastic.get('haff_tau_fit')} {r.stderr[-300:]}")
# The theory printed beside a frictional run is the rough-sphere one (docs/theory.md 3.5), not
# Haff's smooth-sphere law, and it agrees with the measurement: default scene (mu = 0.1), 0.1 s
# (~15 tau). edmd measured tau_fit / tau_theory = 1.018, 1.042, 1.044 for seeds 1-3 (the theory
# assumes molecular chaos and Maxwellian velocities: a few %; one run of 1000 spheres scatters by
# ~1 %); tolerance 6 %. Against the smooth-sphere tau the same runs give 0.65.
r = run("run", scene, "--set", "run.duration=0.1", "--output", os.path.join(tmp, "rough.h5"), "--summary", "-")
try:
    rough = json.loads(r.stdout)
except json.JSONDecodeError:
    rough = {}
ratio = (rough.get("haff_tau_fit") or 0) / (rough.get("haff_tau_theory") or 1)
check("frictional run: rough theory named", "rough spheres: Walton-rule kinetic theory" in rough.get("theory", "")
      and "Walton-rule kinetic theory" in r.stderr, rough.get("theory", "") + r.stderr[-400:])
check("frictional run: tau_fit within 6 % of the rough theory", abs(ratio - 1) < 0.06, f"ratio {ratio:.4f}")
check("frictional run: no Sonine tau for rough spheres", rough.get("haff_tau_sonine", 0) is None)
check("frictional run: poor power-law fit warned", any("not one power law" in w for w in rough.get("warnings", [])),
      str(rough.get("warnings")))
with h5py.File(os.path.join(tmp, "rough.h5"), "r") as f:
    g = f["observables/theory_kinetic_energy_translational"]
    th = g["value"][:]
    et = f["observables/kinetic_energy_translational/value"][:]
    check("theory series stored beside the data", len(th) == len(et) and "Walton" in str(g.attrs["theory"])
          and abs(th[0] / et[0] - 1) < 1e-12, str(g.attrs.get("theory")))
    check("local exponent is a series", "time" in f["observables/local_exponent_total"])
    check("radius and mass carry units", f["particles/all/radius"].attrs["unit"] in ("m", b"m")
          and f["particles/all/mass"].attrs["unit"] in ("kg", b"kg"))
if name == "softdem":
    # The paper's step resolves a contact with 7.8 steps: check and run warn with the error.
    r = run("check", scene)
    check("softdem check warns about the step", r.returncode == 0 and "warning: softdem.dt" in r.stderr
          and "realised restitution" in r.stderr, r.stderr)
    r = run("check", scene, "--set", "softdem.dt=5e-8")
    check("softdem check: no warning at t_c/62", r.returncode == 0 and "warning" not in r.stderr, r.stderr)
# export: the snapshots as extended XYZ and a LAMMPS dump, read back and compared with the H5MD file.
src = os.path.join(tmp, "rough.h5")
xyz, dump = os.path.join(tmp, "rough.xyz"), os.path.join(tmp, "rough.lammpstrj")
r = run("export", src)
check("export xyz", r.returncode == 0 and os.path.exists(xyz), r.stderr)
r = run("export", src, "--format", "lammps-dump", "--frames", "-1")
check("export lammps dump", r.returncode == 0 and os.path.exists(dump), r.stderr)
with h5py.File(src, "r") as f:
    pos = f["particles/all/position/value"][:]
    vel = f["particles/all/velocity/value"][:]
    img = f["particles/all/image/value"][:]
    box = f["particles/all/box/edges/value"][:]
    tt = f["particles/all/position/time"][:]
    rad = f["particles/all/radius"][:]
with open(xyz) as fh:
    lines = fh.read().splitlines()
n = pos.shape[1]
frames = len(lines) // (n + 2)
ok = frames == pos.shape[0]
for k in range(min(frames, pos.shape[0])):
    head = lines[k * (n + 2) + 1]
    lattice = [float(x) for x in re.search(r'Lattice="([^"]*)"', head).group(1).split()]
    time_k = float(re.search(r"Time=(\S+)", head).group(1))
    rows = np.array([line.split()[1:] for line in lines[k * (n + 2) + 2:(k + 1) * (n + 2)]], dtype=float)
    ok = ok and time_k == tt[k] and lattice[0] == box[k][0] and lattice[4] == box[k][1] and lattice[8] == box[k][2]
    ok = ok and np.array_equal(rows[:, 0:3], pos[k]) and np.array_equal(rows[:, 3], rad) \
        and np.array_equal(rows[:, 5:8], vel[k])
check("export xyz round trip (positions, radius, velocities, box to the last bit)", ok, lines[1][:200])
with open(dump) as fh:
    d = fh.read().splitlines()
atoms = np.array([line.split() for line in d[11:11 + n]], dtype=float)
check("export dump round trip", d[0] == "ITEM: TIMESTEP" and int(d[5]) == n
      and np.array_equal(atoms[:, 2:5], pos[-1]) and np.array_equal(atoms[:, 5:8], img[-1])
      and np.array_equal(atoms[:, 0], np.arange(1, n + 1)), "\n".join(d[:12]))
r = run("export", src, "--frames", "7")
check("export frame out of range exit 2", r.returncode == 2 and "out of range" in r.stderr, r.stderr)
r = run("export", src)
check("export refuses an existing file", r.returncode == 2 and "--overwrite" in r.stderr, r.stderr)
r = run("export", os.path.join(tmp, "nothere.h5"))
check("export of a missing file exit 2", r.returncode == 2, r.stderr)
# A run too short for the power-law fit says so, without an inverted window.
r = run("run", scene, "--set", "run.duration=1e-5", "--set", "particles.count=300",
        "--output", os.path.join(tmp, "tiny.h5"))
check("too short for a fit", r.returncode == 0 and "n = n/a" in r.stderr and "fit over" not in r.stderr, r.stderr)
with h5py.File(out, "r") as f:
    check("h5md version", list(f["h5md"].attrs["version"]) == [1, 1])
    t = f["observables/kinetic_energy_translational/time"][:]
    e = f["observables/kinetic_energy_translational/value"][:]
    check("energy series", len(t) > 10 and np.all(np.diff(t) > 0) and abs(t[-1] - 0.05) < 1e-12, str(t[-3:]))
    check("energy decays", e[-1] < e[0])
    check("initial energy", abs(e[0] - 1.5 * 300 * 1.308e-6) < 1e-12 * e[0], str(e[0]))
    check("positions in box", f["particles/all/position/value"].shape == (2, 300, 3))
    check("scene stored", "particles" in f["parameters/scene_verbatim"][()].decode())
    check("status stored", f["parameters/status"][()].decode() == "ok")
    b = f["observables/energy_balance/value"][:]
    # edmd: round-off; softdem: integration error at the paper's dt = t_c/7.8 (measured 9e-4)
    tol = 1e-10 if name == "edmd" else 5e-3
    check("energy balance", np.max(np.abs(b / b[0] - 1)) < tol, str(np.max(np.abs(b / b[0] - 1))))

# Mixtures ([[species]]): both engines run them and write each sphere's species, radius and mass;
# the species' keys are checked by name.
mix = os.path.join(tmp, "mix.toml")
with open(mix, "w") as fh:
    fh.write("[box]\nsolid_fraction = 0.1\n[contact]\nrestitution = 0.9\n[run]\ncollisions_per_particle = "
             + ("20" if name == "edmd" else "4") + "\n"
             "[[species]]\nname = \"small\"\ncount = 200\ndiameter = 1e-3\ndensity = 2500\n"
             "[[species]]\nname = \"large\"\ncount = 100\ndiameter = 2e-3\ndensity = 2500\n")
mix_out = os.path.join(tmp, "mix.h5")
r = run("run", mix, "--output", mix_out, "--summary", os.path.join(tmp, "mix.json"))
if True:
    check("mixture run exit 0", r.returncode == 0, r.stderr)
    with h5py.File(mix_out, "r") as f:
        sp = f["particles/all/species"][:]
        rad = f["particles/all/radius"][:]
        mass = f["particles/all/mass"][:]
        check("mixture species per sphere", list(np.bincount(sp)) == [200, 100], str(np.bincount(sp)))
        check("mixture radius per sphere", np.all(rad[sp == 0] == 0.5e-3) and np.all(rad[sp == 1] == 1e-3), str(rad[:3]))
        check("mixture mass ratio 8", abs(mass[sp == 1][0] / mass[sp == 0][0] - 8) < 1e-12, str(mass[:3]))
        check("mixture species names", f["parameters/species_names"][()].decode() == "small\nlarge\n")
        ts = f["observables/temperature_species/value"][:]
        check("per-species temperatures start equal", ts.shape[1] == 2 and abs(ts[0, 1] / ts[0, 0] - 1) < 1e-12, str(ts[0]))
        check("temperature ratio series", "temperature_ratio" in f["observables"])
        check("pair collisions add up", abs(f["observables/collisions_species_pairs/value"][-1].sum()
                                           - f["observables/collisions/value"][-1]) < 0.5)
        check("no one-mass observers, per-species distributions instead", "sonine_a2" not in f["observables"]
              and "speed_distribution" not in f["observables"] and "speed_distribution_species" in f["observables"]
              and f["observables/sonine_a2_species/value"].shape[1] == 2)
        b = f["observables/energy_balance/value"][:]
        # edmd: round-off; softdem: the integration error at t_c/50 of the shortest pair contact
        check("mixture energy balance", np.max(np.abs(b / b[0] - 1)) < (1e-10 if name == "edmd" else 1e-3),
              str(np.max(np.abs(b / b[0] - 1))))
    summary = json.load(open(os.path.join(tmp, "mix.json")))
    check("mixture theory named", "Garzo & Dufty" in summary.get("theory", ""), summary.get("theory"))
    mx = summary.get("mixture", {})
    if name == "edmd":
        check("summary's mixture ratio beside its theory", mx.get("ratio") == "T_large/T_small" and mx.get("samples", 0) > 0
              and 0.9 < mx.get("temperature_ratio", 0) / mx.get("theory", 1) < 1.1, str(mx))
    else:  # 4 collisions per particle: no samples from 20 on, said as null
        check("summary's mixture ratio without samples is null", mx.get("samples") == 0 and mx.get("temperature_ratio") is None,
              str(mx))
    check("the mixture summary says whether its gas stayed homogeneous", "homogeneous" in mx and "note" in mx, str(mx))
    check("mixture energies weigh the masses", abs(summary["energy_initial"] - 1.5 * 300 * 2500 * 3.14159265 / 6 * 1e-9
                                                   ) < 1e-6 * summary["energy_initial"], str(summary["energy_initial"]))
    r = run("check", mix)
    check("check prints the species' theory", r.returncode == 0 and "HCS temperature ratio T_large/T_small" in r.stdout
          and "pair 'small'-'large'" in r.stdout and "t_c = " in r.stdout, r.stdout[-1500:])
    r = run("export", mix_out, "--output", os.path.join(tmp, "mix.xyz"))
    lines = open(os.path.join(tmp, "mix.xyz")).read().splitlines() if r.returncode == 0 else []
    check("export names the species", len(lines) > 2 and lines[2].startswith("small ") and lines[-1].startswith("large "),
          r.stderr + (lines[2] if len(lines) > 2 else ""))
# Rough mixtures (theory.md 11.6): friction per pair (here contact.friction for all), rotation
# per species in the output, the theory named in the summary.
rough_out = os.path.join(tmp, "mix_rough.h5")
r = run("run", mix, "--set", "contact.friction=0.2", "--output", rough_out, "--summary", os.path.join(tmp, "mix_rough.json"))
check("rough mixture run exit 0", r.returncode == 0, r.stderr)
if r.returncode == 0:
    with h5py.File(rough_out, "r") as f:
        rot = f["observables/temperature_rotational_species/value"][:]
        check("rough mixture: per-species rotational temperatures", rot.shape[1] == 2 and np.all(rot[-1] > 0), str(rot[-1]))
        b = f["observables/energy_balance/value"][:]
        check("rough mixture energy balance", np.max(np.abs(b / b[0] - 1)) < (1e-10 if name == "edmd" else 1e-3),
              str(np.max(np.abs(b / b[0] - 1))))
    summary = json.load(open(os.path.join(tmp, "mix_rough.json")))
    check("rough mixture theory named", "Walton's rule per pair" in summary.get("theory", ""), summary.get("theory"))
r = run("check", mix, "--set", "contact.friction=0.2")
check("check prints the rough mixture's theory", r.returncode == 0 and "T_rot/T_tr" in r.stdout
      and "friction 0.2" in r.stdout, r.stdout[-1500:])
for assignment, fragments in {"species[1].count=0": ["species[1].count", "[1, 1e8]"],
                              "species[2].mass=1": ["species[2]", "has 2 [[species]]"],
                              "thermostat.kind=white_noise": ["thermostat.kind", "[[species]]"]}.items():
    r = run("run", mix, "--set", assignment, "--output", os.path.join(tmp, "bad.h5"))
    check(f"mixture {assignment} exit 2", r.returncode == 2 and all(f in r.stderr for f in fragments), r.stderr)

# Viscoelastic mixtures (theory.md 11.7): each pair's Hertz contact and e(g_n), in both engines; with
# friction refused by key.
r = run("run", mix, "--set", "contact.model=viscoelastic", "--output", os.path.join(tmp, "mix_ve.h5"),
        "--summary", os.path.join(tmp, "mix_ve.json"))
check("viscoelastic mixture run exit 0", r.returncode == 0, r.stderr)
if r.returncode == 0:
    summary = json.load(open(os.path.join(tmp, "mix_ve.json")))
    check("viscoelastic mixture theory named", "e(g_n)" in summary.get("theory", ""), summary.get("theory"))
r = run("run", mix, "--set", "contact.model=viscoelastic", "--set", "contact.friction=0.2", "--output",
        os.path.join(tmp, "mix_ve_rough.h5"))
check("rough viscoelastic mixture refused", r.returncode == 2 and "contact.model" in r.stderr and "friction" in r.stderr,
      r.stderr)

# Uniform shear flow (docs/theory.md 12): a sheared run in each engine, its summary's rheology
# beside the named theories, the energy books closed by the boundaries' work; bad input exit 2.
shear = ["--set", "shear.rate=600", "--set", "contact.friction=0", "--set", "contact.restitution=0.8",
         "--set", "run.duration=0.03", "--set", "softdem.dt=1e-7", "--set", "output.sampling=linear",
         "--set", "output.energy_samples=100", "--set", "particles.count=300"]
r = run("run", scene, *shear, "--output", os.path.join(tmp, "shear.h5"), "--summary", os.path.join(tmp, "shear.json"))
check("sheared run exit 0", r.returncode == 0, r.stderr)
if r.returncode == 0:
    summary = json.load(open(os.path.join(tmp, "shear.json")))
    sh = summary.get("shear", {})
    check("shear summary names its theories", sh.get("theory") == "Enskog-Grad (theory.md 12.4)"
          and sh.get("navier_stokes", {}).get("theory") == "Enskog Navier-Stokes (Garzo-Dufty 1999)", str(sh)[:400])
    check("shear summary has the rheology", all(k in sh for k in ("temperature", "viscosity", "normal_stress_difference_1",
                                                                   "profile_chi2", "temperature_scaled")), str(sh)[:400])
    check("done line reports the steady shear", "steady shear from" in r.stderr and "Enskog-Grad" in r.stderr, r.stderr)
    with h5py.File(os.path.join(tmp, "shear.h5"), "r") as f:
        o = f["observables"]
        check("shear observables written", all(k in o for k in ("pressure_tensor", "shear_viscosity", "velocity_profile",
                                                               "boundary_work", "normal_stress_difference_2")), str(list(o)))
        b = o["energy_balance/value"][:]
        w = o["boundary_work/value"][:]
        check("sheared energy books close with the boundary work",
              w[-1] > 0 and np.max(np.abs(b - b[0])) < (1e-9 if name == "edmd" else 2e-3) * w[-1],
              f"{np.max(np.abs(b - b[0]))} vs work {w[-1]}")
        check("pressure tensor has 6 components", o["pressure_tensor/value"].shape[1] == 6)
r = run("check", scene, *shear, "--set", "contact.friction=0.2")
check("check names no shear theory for rough spheres", r.returncode == 0 and "no theory here for rough spheres" in r.stdout
      and "Enskog-Grad" not in r.stdout, r.stdout[-2000:])
r = run("check", scene, *shear)
check("check prints the steady shear theory", r.returncode == 0 and "Enskog-Grad" in r.stdout and "Lees-Edwards" in r.stdout,
      r.stdout[-2000:])
for assignment, fragments in {"thermostat.kind=white_noise": ["thermostat.kind", "shear.rate"],
                              "contact.model=viscoelastic": ["contact.model", "shear.rate"],
                              "run.energy_ratio=0.1": ["run.energy_ratio", "shear.rate"],
                              "observers.structure=true": ["observers.structure", "shear.rate"],
                              "edmd.elastic_below=0.01": ["edmd.elastic_below", "shear.rate"],
                              "observers.velocity_tails=true": ["observers.velocity_tails", "shear.rate"],
                              "shear.rate=-3": ["shear.rate", "-3"],
                              "shear.average_from=5": ["shear.average_from", "run.duration"]}.items():
    r = run("run", scene, *shear, "--set", assignment, "--output", os.path.join(tmp, "bad.h5"))
    check(f"shear {assignment} exit 2", r.returncode == 2 and all(f in r.stderr for f in fragments), r.stderr)
    check(f"shear {assignment} runs nothing", not os.path.exists(os.path.join(tmp, "bad.h5")))
r = run("run", scene, "--set", "shear.average_from=0.1", "--output", os.path.join(tmp, "bad.h5"))
check("shear.average_from without shear exit 2", r.returncode == 2 and "shear.average_from" in r.stderr, r.stderr)
r = run("run", mix, "--set", "shear.rate=100", "--output", os.path.join(tmp, "bad.h5"))
check("sheared mixture exit 2", r.returncode == 2 and "[[species]]" in r.stderr and "shear.rate" in r.stderr, r.stderr)
if name == "edmd":
    r = run("run", scene, "--set", "shear.rate=100", "--set", "particles.count=8", "--set", "box.solid_fraction=0.3",
            "--output", os.path.join(tmp, "bad.h5"))
    check("edmd sheared box under 4 diameters exit 2", r.returncode == 2 and "4 diameters" in r.stderr, r.stderr)

# Viscous heating is the boundaries' work (docs/theory.md 12.2): over the steady window, the slope of
# boundary_work equals gamma V <-P_xy>, the stress the observer measures (its collisional part averaged
# over each interval, its kinetic part sampled). Tolerance: 4 standard errors of <-P_xy> from 10 batch means.
r = run("run", scene, "--set", "shear.rate=400", "--set", "contact.friction=0", "--set", "contact.restitution=0.9",
        "--set", "run.duration=0.1", "--set", "softdem.dt=6e-8", "--set", "output.sampling=linear",
        "--set", "output.energy_samples=400", "--output", os.path.join(tmp, "heat.h5"))
check("sheared heating run exit 0", r.returncode == 0, r.stderr)
if r.returncode == 0:
    with h5py.File(os.path.join(tmp, "heat.h5"), "r") as f:
        o = f["observables"]
        t, w = o["boundary_work/time"][:], o["boundary_work/value"][:]
        tau = o["shear_stress/value"][:]
        side = float(np.ravel(f["particles/all/box/edges/value"][()])[0])
    i0 = int(np.searchsorted(t, 0.03))
    window = tau[i0 + 1:]  # each sample's collisional stress averages the interval that ends there
    batches = np.array_split(window, 10)
    mean = float(np.mean(window))
    se = float(np.std([b.mean() for b in batches], ddof=1) / np.sqrt(10))
    heating = (w[-1] - w[i0]) / (t[-1] - t[i0]) / (400.0 * side ** 3)
    check("viscous heating equals the boundary work", abs(heating - mean) < 4 * se, f"{heating} vs {mean} +- {se}")

# Issue 33: what independent use found (third round), each as a check that failed before.
# --set KEY= unsets a key (its default or derived value applies): the default scene pins softdem.dt.
r = run("check", scene, "--set", "softdem.dt=")
check("--set softdem.dt= unsets the pinned step", r.returncode == 0 and "dt = 4e-07" not in r.stdout
      and "dt = 4e-7" not in r.stdout, r.stdout[:3000] + r.stderr)
# keys and the unknown-key message name the tables of mixtures
r = run("keys")
check("keys lists [[species]], [[species_pairs]] and [polydisperse]", r.returncode == 0
      and all(k in r.stdout for k in ("species[K].diameter", "species_pairs[K].restitution", "polydisperse.width")),
      r.stdout[-1500:])
r = run("check", scene, "--set", "nosuchsection.key=1")
check("unknown key message names the tables", r.returncode == 2 and "[[species]]" in r.stderr
      and "[polydisperse]" in r.stderr, r.stderr)
# --quiet silences the progress only: the done line and the warnings stay
r = run("run", scene, "--set", "run.duration=0.05", "--output", os.path.join(tmp, "quiet.h5"), "--quiet",
        "--summary", os.path.join(tmp, "quiet.json"))
check("--quiet keeps the done line", r.returncode == 0 and f"{name}: done:" in r.stderr, r.stderr)
# the summary is stored in the output
if r.returncode == 0:
    with h5py.File(os.path.join(tmp, "quiet.h5"), "r") as f:
        stored = f["parameters/summary"][()]
    stored = json.loads(stored.decode() if isinstance(stored, bytes) else stored)
    written = json.load(open(os.path.join(tmp, "quiet.json")))
    check("/parameters/summary is the run summary", stored == written, str(stored)[:300])
# a driven run's done line reports the steady state against the driven theory, not a cooling fit
r = run("run", scene, "--set", "thermostat.kind=white_noise", "--set", "contact.friction=0", "--set", "run.duration=0.02",
        "--set", "output.sampling=linear", "--set", "particles.count=300", "--set", "softdem.dt=6e-8",
        "--output", os.path.join(tmp, "driven.h5"), "--quiet")
check("driven done line reports T and a2", r.returncode == 0 and "driven steady state" in r.stderr and "a2 =" in r.stderr
      and "tau_fit" not in r.stderr, r.stderr)
# check of a sheared scene names no cooling theory
r = run("check", scene, *shear)
check("sheared check prints no Haff time", r.returncode == 0 and "Haff time (Maxwellian)" not in r.stdout
      and "run duration / tau" not in r.stdout and "a sheared gas heats to a steady state" in r.stdout, r.stdout[-2500:])
check("sheared check marks the closure approximate", "approximate" in r.stdout, r.stdout[-2500:])
if os.path.exists(os.path.join(tmp, "shear.json")):
    sh = json.load(open(os.path.join(tmp, "shear.json"))).get("shear", {})
    check("shear summary prints no N2 theory (the closure has none)", sh.get("normal_stress_difference_2", {}).get("theory", 0)
          is None, str(sh.get("normal_stress_difference_2")))
    check("shear summary states the closure's accuracy", "approximate" in sh.get("theory_accuracy", ""), str(sh)[:300])
# a cooling run in a shear-unstable box warns (L/L_c = 1.13 for 1500 rough spheres of the default scene)
r = run("run", scene, "--set", "particles.count=1500", "--set", "run.duration=0.02", "--set", "softdem.dt=6e-8",
        "--output", os.path.join(tmp, "unstable.h5"), "--summary", os.path.join(tmp, "unstable.json"))
if r.returncode == 0:
    w = json.load(open(os.path.join(tmp, "unstable.json")))["warnings"]
    check("shear-unstable box warned of", any("shear-unstable" in x or "transverse velocity mode" in x for x in w), str(w))
else:
    check("shear-unstable run exit 0", False, r.stderr)
if name == "softdem":
    # a step of 1.96 per contact is refused, naming the step, the bias and the key that accepts it
    stiff = ["--set", "softdem.young_modulus=6.3e13", "--set", "softdem.dt=1e-7"]
    r = run("check", scene, *stiff)
    check("1.96 steps per contact refused", r.returncode == 2 and "softdem.dt" in r.stderr and "1.96 steps" in r.stderr
          and "softdem.coarse_step" in r.stderr, r.stderr)
    r = run("check", scene, *stiff, "--set", "softdem.coarse_step=true")
    check("softdem.coarse_step accepts it", r.returncode == 0, r.stderr)
    # soft contacts under shear are warned of (issue 33: T* +14 % at a Young modulus / 1000, e exact)
    r = run("check", scene, *shear, "--set", "softdem.young_modulus=6.3e7", "--set", "softdem.dt=")
    check("soft contacts under shear warned of", r.returncode == 0 and "under shear the contacts" in r.stdout + r.stderr,
          r.stderr[-1500:])
    # an overlap beyond softdem.max_overlap at a resolved step: the advice is stiffer springs or a larger
    # max_overlap, and the impact speed is named
    r = run("run", scene, "--set", "softdem.max_overlap=0.005", "--set", "softdem.dt=", "--set", "run.duration=0.02",
            "--output", os.path.join(tmp, "overlap.h5"))
    check("overlap exit 3 names the impact and the remedy", r.returncode == 3 and "m/s" in r.stderr
          and "stiffer springs" in r.stderr and "softdem.max_overlap" in r.stderr and "softer springs" not in r.stderr,
          r.stderr)

# Issue 34 (hostile input, third round), the items fixed so far.
# Steady states and viscoelastic gases are not judged by Haff's depth law; a freely cooling e = 0.85 gas is.
for extra, what in ((["--set", "thermostat.kind=white_noise", "--set", "contact.friction=0"], "driven"),
                    (["--set", "shear.rate=400", "--set", "contact.friction=0"], "sheared"),
                    (["--set", "contact.model=viscoelastic", "--set", "contact.friction=0"], "viscoelastic")):
    r = run("check", scene, *extra, "--set", "run.collisions_per_particle=10000", "--set", "softdem.dt=")
    check(f"{what} run of 10000 collisions per particle accepted", r.returncode == 0, r.stderr[-600:])
r = run("check", scene, "--set", "run.collisions_per_particle=10000")
check("cooling run of 10000 collisions per particle still refused", r.returncode == 2 and "too deep" in r.stderr, r.stderr)
if name == "softdem":
    for key in ("softdem.young_modulus=1e300", "softdem.loading_stiffness=1e300"):
        r = run("check", scene, "--set", key, "--set", "softdem.dt=")
        check(f"{key}: a run of ~1e120 steps refused", r.returncode == 2 and "steps" in r.stderr and "softdem.dt" in r.stderr,
              r.stderr)
# An export is written whole or not at all: a crafted file with fewer velocity frames than positions
# fails (exit != 0) and leaves the file an --overwrite would have replaced as it was, and no part file.
r = run("run", scene, "--set", "run.duration=0.02", "--set", "output.snapshots=3", "--set", "softdem.dt=",
        "--output", os.path.join(tmp, "exp.h5"))
if r.returncode == 0:
    good = os.path.join(tmp, "exp.xyz")
    r = run("export", os.path.join(tmp, "exp.h5"), "--output", good)
    before = open(good).read()
    crafted = os.path.join(tmp, "exp_crafted.h5")
    with open(os.path.join(tmp, "exp.h5"), "rb") as a, open(crafted, "wb") as b:
        b.write(a.read())
    with h5py.File(crafted, "r+") as f:
        v = f["particles/all/velocity/value"]
        v.resize(1, axis=0)
    r = run("export", crafted, "--output", good, "--overwrite")
    check("export of a crafted file fails", r.returncode != 0, r.stderr)
    check("a failed export leaves the file it would have replaced", open(good).read() == before)
    check("a failed export leaves no part file", not os.path.exists(good + ".part"))
else:
    check("export run exit 0", False, r.stderr)

# Bad input that ended with exit 1 or passed: a mixture beyond its theory, NaN intervals, a line break in --set.
r = run("check", mix, "--set", "species[1].diameter=1e-6")
check("mixture beyond its theory: exit 2 naming the species", r.returncode == 2 and "species[1]" in r.stderr
      and "diameter" in r.stderr, f"rc={r.returncode} {r.stderr}")
for flag in ("--checkpoint-every", "--checkpoint-wall"):
    r = run("run", scene, flag, "nan", "--output", os.path.join(tmp, "nan.h5"))
    check(f"{flag} nan exit 2", r.returncode == 2 and flag in r.stderr and not os.path.exists(os.path.join(tmp, "nan.h5")),
          f"rc={r.returncode} {r.stderr}")
r = run("check", scene, "--set", "contact.restitution=0.5\nrun.duration=7")
check("a line break inside --set exit 2", r.returncode == 2 and "line break" in r.stderr, r.stderr)

# Paths checked before anything runs; unbounded inputs refused; names without control characters.
for flag in ("--summary", "--checkpoint"):
    r = run("run", scene, flag, "/nonexistent-dir/x", "--output", os.path.join(tmp, "nodir.h5"))
    check(f"{flag} in a missing folder refused first", r.returncode == 2 and "/nonexistent-dir" in r.stderr
          and not os.path.exists(os.path.join(tmp, "nodir.h5")), f"rc={r.returncode} {r.stderr}")
r = subprocess.run([engine, "check", "/dev/zero"], capture_output=True, text=True, timeout=60)
check("/dev/zero as a scene refused", r.returncode == 2 and "/dev/zero" in r.stderr, r.stderr)
r = subprocess.run([engine, "run", "--resume", "/dev/zero"], capture_output=True, text=True, timeout=60)
check("/dev/zero as a checkpoint refused", r.returncode == 2 and "regular file" in r.stderr, r.stderr)
r = run("check", mix, "--set", "species[0].name=a\nb")
check("a species name with a line break refused", r.returncode == 2, r.stderr)
with open(os.path.join(tmp, "nul.toml"), "w") as fh:
    fh.write(open(mix).read().replace('name = "small"', 'name = "sm\\u0000all"'))
r = run("check", os.path.join(tmp, "nul.toml"))
check("a species name with NUL refused", r.returncode == 2 and "control characters" in r.stderr, r.stderr)

r = run("check", scene, "--set", "output.first_sample=5", "--set", "run.duration=1")
check("a first sample after the end refused", r.returncode == 2 and "output.first_sample" in r.stderr, r.stderr)

check.finish()
