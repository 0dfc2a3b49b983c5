"""granular_gas: the granular-gas toolkit's engines in Python (docs/python.md).

Runs edmd (event-driven hard spheres) or softdem (soft-sphere DEM) in this process, exactly as
``edmd run`` / ``softdem run`` do: the same scene validation, the same H5MD output and summary,
bit for bit. Scenes are TOML files in SI units or dicts of the same sections::

    import granular_gas as gg
    run = gg.run("studies/scenes/default.toml", engine="edmd", set={"particles.count": 500})
    print(run.summary["cooling_exponent"]["n"])
    t, e = run.observables["kinetic_energy_translational"].time, run.observables["kinetic_energy_translational"].value

Bad input raises :class:`ConfigError` (a ValueError) naming the key, the value and the allowed
range, before any file is touched; a physical or numerical failure (an unstable step, inelastic
collapse) raises :class:`PhysicsError` after the output up to the failure is written; Ctrl-C
(SIGINT) or SIGTERM stops the run with a checkpoint and raises KeyboardInterrupt.
:func:`read` opens any run's H5MD file (observables, snapshots, parameters) as numpy arrays.
"""
import json
import math
import os
import tempfile

from . import _core
from ._core import ConfigError, PhysicsError
from .h5md import Observable, Run, Snapshots, read

__all__ = ["run", "check", "theory", "keys", "read", "scene_toml", "ConfigError", "PhysicsError", "Run", "Observable",
           "Snapshots", "ENGINES"]

ENGINES = ("edmd", "softdem")


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v) or math.isinf(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string: same escapes as JSON
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ConfigError(f"scene value {v!r} of type {type(v).__name__} is not a TOML scalar or array")


def scene_toml(scene):
    """TOML text of a scene dict: {"particles": {"count": 1000}, "contact": {...}, ...}; the
    sections and keys are those of docs/scene.md (`keys()` lists them)."""
    lines = []
    for section, table in scene.items():
        if not isinstance(table, dict):
            raise ConfigError(f"scene: '{section}' must be a section (a dict of keys), not {table!r}")
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f"{key} = {_toml_value(value)}")
        lines.append("")
    return "\n".join(lines)


def _scene_args(scene):
    if isinstance(scene, dict):
        return "", scene_toml(scene), "<dict>"
    if isinstance(scene, (str, os.PathLike)):
        return os.fspath(scene), "", ""
    raise ConfigError(f"scene: give a scene file path or a dict of sections, not {type(scene).__name__}")


def _sets(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_toml_value(v)}" for k, v in overrides.items()]
    return [str(s) for s in overrides]  # "KEY=VALUE" strings, as on the command line


def _engine(engine):
    if engine not in ENGINES:
        raise ConfigError(f"engine: '{engine}' is not an engine (the engines are {', '.join(ENGINES)})")
    return engine


def run(scene, engine="edmd", set=None, output=None, overwrite=False, quiet=True, threads=1, checkpoint=None,
        checkpoint_every=0.0, checkpoint_wall=0.0, resume=None):
    """Runs a scene with an engine in this process, as ``ENGINE run`` does.

    scene: a TOML file path, or a dict of sections (``{"particles": {"count": 500}}``), or None
    with ``resume``. set: overrides, a dict ``{"contact.restitution": 0.97}`` or a list of
    "KEY=VALUE" strings (``--set``). output: the H5MD file (default: the scene's output.file, in
    the current directory). overwrite: replace an existing output/checkpoint (otherwise refused,
    ConfigError). quiet: no progress lines on stderr. threads: softdem's OpenMP threads.
    checkpoint, checkpoint_every (simulated s), checkpoint_wall (wall s), resume: as on the
    command line (docs/cli.md).

    Returns a :class:`Run` (``.summary``, ``.observables``, ``.snapshots``, ``.parameters``).
    Raises ConfigError for bad input, PhysicsError when the run failed (its output is kept up to
    the failure, ``err.run``), KeyboardInterrupt when stopped by SIGINT/SIGTERM (a checkpoint was
    written; continue with ``resume=``)."""
    # The engine refuses these too, but without the Python names (issue 34: threads=-1 and
    # checkpoint_every=-1 were accepted here).
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        raise ConfigError(f"run: threads must be a whole number >= 1 (got {threads!r})")
    for arg, v in (("checkpoint_every", checkpoint_every), ("checkpoint_wall", checkpoint_wall)):
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
            raise ConfigError(f"run: {arg} must be a finite number of seconds >= 0 (0: off; got {v!r})")
    path, text, name = _scene_args(scene) if scene is not None else ("", "", "")
    fd, summary_path = tempfile.mkstemp(prefix="gg_summary_", suffix=".json")
    os.close(fd)
    os.remove(summary_path)  # the engine refuses to replace a file it was not asked to
    try:
        code = _core.run(_engine(engine), path, text, name, _sets(set), os.fspath(output) if output else "",
                         summary_path, os.fspath(checkpoint) if checkpoint else "", os.fspath(resume) if resume else "",
                         float(checkpoint_every), float(checkpoint_wall), bool(quiet), bool(overwrite), int(threads))
        with open(summary_path) as f:
            summary = json.load(f)
    finally:
        if os.path.exists(summary_path):
            os.remove(summary_path)
    result = Run(summary["output"], summary)
    if code == 0:
        return result
    if summary.get("status") == "interrupted":
        ckpt = os.fspath(checkpoint) if checkpoint else os.fspath(resume) if resume else summary["output"] + ".ckpt"
        err = KeyboardInterrupt(f"{engine}: {summary.get('message', 'interrupted')} at t = {summary.get('t_end')} s; "
                                f"continue with resume={ckpt!r}")
        err.run, err.checkpoint = result, ckpt
        raise err
    err = PhysicsError(f"{engine}: run stopped: {summary.get('message', '')}; output up to the failure in "
                       f"{summary['output']}")
    err.run = result
    raise err


def check(scene, engine="edmd", set=None):
    """Validates a scene as ``ENGINE check`` does (ConfigError if it is not valid) and returns a dict:
    'resolved' (every key, TOML), 'derived' (derived quantities, text), 'engine' (the engine's own
    lines) and 'warnings' (a list)."""
    path, text, name = _scene_args(scene)
    return _core.check(_engine(engine), path, text, name, _sets(set))


def theory(scene, times=(), speeds=(), set=None):
    """The scene's cooling theory (docs/theory.md), the one every ``*_theory`` number of a run comes
    from, as a dict of numpy arrays and numbers:

    'name' (which theory), 'tau' (s, the Haff time of T_tr at the start), 'tau_asymptotic',
    'ratio_asymptotic' (rough spheres: T_rot/T_tr that the cooling approaches), 'tau_viscoelastic'
    (smooth viscoelastic spheres: T = T0 (1 + t/tau_ve)^(-5/3) at late times), 'critical_box_size' (m);
    at ``times`` (s, ascending): 'kinetic_energy_translational', 'kinetic_energy_rotational' (J, the
    whole gas) and 'collisions_per_particle' (the Enskog rate integrated along T_tr(t)); at
    ``speeds`` (normal impact speeds, m/s): 'restitution' (e(v) of a viscoelastic scene, the constant
    e otherwise). Mixtures ([[species]], docs/theory.md 11) add 'temperature_ratio' (Garzo & Dufty's
    HCS T_1/T_0 of two species, None with more and for viscoelastic mixtures, which have no HCS;
    rough mixtures: that of Walton's rule per pair, theory.md 11.6), and per unordered pair of species (0,0), (0,1), ... 'contact_values' (BMCSL) and
    'pair_collision_rates' (Enskog, per particle per s at T0), and 'pressure_bmcsl' (Pa, at T0);
    rough mixtures also 'rotation_ratio' (each species' HCS T_rot/T_tr, inf where rotation freezes).
    Sheared scenes (shear.rate > 0, docs/theory.md 12) add 'shear': for 'enskog_grad' (the default
    theory), 'navier_stokes' (Garzo-Dufty 1999) and 'grad_dilute' (Boltzmann Grad) a dict of
    'theory' (its name), 'reduced_rate' (gamma/nu0), 'temperature_scaled' (T/(m sigma^2 gamma^2)),
    'viscosity_reduced' (eta/eta0), 'viscosity_scaled' (eta sigma/(m gamma)), 'pressure_reduced',
    'n1_reduced', 'n2_reduced' (over n T), 'temperature' (J) and 'viscosity' (Pa s); and
    'enskog_viscosity_elastic' (eta/eta0 of elastic spheres at this phi). None for rough spheres or
    e = 1 (no theory here)."""
    import numpy as np
    path, text, name = _scene_args(scene)
    out = _core.theory(path, text, name, _sets(set), [float(t) for t in times], [float(v) for v in speeds])
    for key in ("kinetic_energy_translational", "kinetic_energy_rotational", "collisions_per_particle", "restitution"):
        out[key] = np.asarray(out[key])
    return out


def keys():
    """Every scene key with its type, default, range, unit and meaning (Markdown table)."""
    return _core.keys()
