"""Reader for the toolkit's H5MD files (docs/output.md): observables, snapshots and parameters as
numpy arrays, in SI units. Works on any run's file, finished, failed or still being written (every
sample is flushed)."""
import json

import h5py
import numpy as np


class Observable:
    """One time series: ``time`` (s), ``step``, ``value`` (first axis: samples) and ``unit``."""

    def __init__(self, time, step, value, unit, attrs):
        self.time, self.step, self.value, self.unit, self.attrs = time, step, value, unit, attrs

    def __len__(self):
        return len(self.time)

    def __repr__(self):
        return f"Observable({len(self.time)} samples, value shape {self.value.shape}, unit {self.unit!r})"


class Snapshots:
    """The particle snapshots (``output.snapshots``): ``time`` (s), ``step``, ``position`` (m,
    [frame, N, 3], wrapped into the box), ``image`` (unwrapped = position + image * box),
    ``velocity`` (m/s), ``angular_velocity`` (1/s, rotating scenes, else None), ``box`` (m, the
    cube's edge per frame), and the time-independent ``radius`` (m), ``mass`` (kg), ``id``."""

    def __init__(self, group):
        def series(name):
            return group[name]["value"][()] if name in group else None
        self.position = series("position")
        self.time = group["position/time"][()]
        self.step = group["position/step"][()]
        self.image = series("image")
        self.velocity = series("velocity")
        self.angular_velocity = series("angular_velocity")
        self.box = group["box/edges/value"][()][:, 0]
        self.radius = group["radius"][()] if "radius" in group else None
        self.mass = group["mass"][()] if "mass" in group else None
        self.id = group["id"][()] if "id" in group else None

    def __len__(self):
        return len(self.time)

    def unwrapped(self, frame=-1):
        """Unwrapped positions of one frame (m)."""
        return self.position[frame] + self.image[frame] * self.box[frame]

    def __repr__(self):
        n = self.position.shape[1] if self.position is not None else 0
        return f"Snapshots({len(self.time)} frames of {n} spheres)"


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class Run:
    """A run's output. ``path``; ``summary`` (the run summary, a dict, as stored in the file's
    /parameters/summary when the run ended, or as returned by :func:`granular_gas.run`); ``observables`` (name -> :class:`Observable`; files written before
    2026-12-17 also hold the time-independent grids here, as numpy arrays); ``snapshots``
    (:class:`Snapshots`); ``parameters`` (scene_verbatim, scene_resolved, derived, overrides,
    status, the distributions' grids velocity_component_edges, speed_edges, pair_distribution_r
    as numpy arrays, and the attributes seed, engine, version, git_revision). Loaded on first use;
    ``status`` is the run's outcome."""

    def __init__(self, path, summary=None):
        self.path = path
        self._summary = summary
        self._observables = self._snapshots = self._parameters = None

    @property
    def summary(self):
        """The run summary (a dict): the one the engine wrote into /parameters/summary when the run
        ended (stopped runs too), or None for a run still going or one killed before its end."""
        if self._summary is None:
            text = self.parameters.get("summary")
            if text:
                self._summary = json.loads(text)
        return self._summary

    @summary.setter
    def summary(self, value):
        self._summary = value

    @property
    def observables(self):
        if self._observables is None:
            out = {}
            with h5py.File(self.path, "r") as f:
                for name, item in f["observables"].items():
                    if isinstance(item, h5py.Dataset):
                        out[name] = item[()]
                    else:
                        v = item["value"]
                        out[name] = Observable(item["time"][()], item["step"][()], v[()],
                                               _text(v.attrs.get("unit", "")),
                                               {k: _text(a) if isinstance(a, (bytes, str)) else a
                                                for k, a in v.attrs.items()})
            self._observables = out
        return self._observables

    @property
    def snapshots(self):
        if self._snapshots is None:
            with h5py.File(self.path, "r") as f:
                self._snapshots = Snapshots(f["particles/all"])
        return self._snapshots

    @property
    def parameters(self):
        if self._parameters is None:
            out = {}
            with h5py.File(self.path, "r") as f:
                g = f["parameters"]
                for name, item in g.items():
                    v = item[()]
                    out[name] = _text(v) if isinstance(v, (bytes, str)) else v
                for k, a in g.attrs.items():
                    out[k] = _text(a) if isinstance(a, (bytes, str)) else a.item() if hasattr(a, "item") else a
            self._parameters = out
        return self._parameters

    @property
    def status(self):
        return self.parameters.get("status", "")

    def __repr__(self):
        return f"Run({self.path!r}, status {self.status!r})"


def read(path):
    """Opens a run's H5MD file (see :class:`Run`)."""
    with h5py.File(path, "r"):
        pass  # fails here, with h5py's message, on a file that is not HDF5
    return Run(path)


def summary_of(path):
    """The summary JSON a run wrote with --summary FILE."""
    with open(path) as f:
        return json.load(f)
