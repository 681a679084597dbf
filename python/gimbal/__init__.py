"""gimbal: line-of-sight stabilization controllers for two-axis gimbals, from Python.

The gimbal Rust library (FTB state-feedback design by LMIs, certified; nonlinear simulation;
verification; code export) with numpy in and out. Every function does what the ``gimbal``
command's subcommand of the same name does, with the same validation and the same messages;
errors are raised as :class:`InputError` (the CLI's exit code 1), :class:`Infeasible` (2),
:class:`NumericalError` (3) or :class:`InternalError` (a bug, 101). SI units throughout (s, rad,
rad/s, N m, kg m^2); input keys ending in ``_deg`` or ``_deg_s`` are in degrees, as in the files.

Long calls release the GIL and stop on Ctrl-C (``KeyboardInterrupt``). See docs/python.md.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import GimbalError, Infeasible, InputError, InternalError, NumericalError

__all__ = [
    "Gimbal",
    "Design",
    "VertexModel",
    "VertexLoop",
    "Run",
    "design",
    "simulate",
    "study",
    "verify",
    "export",
    "GimbalError",
    "InputError",
    "Infeasible",
    "NumericalError",
    "InternalError",
]

__version__ = _native.version()

# The CLI's exit code of each kind of error (README, "Exit codes").
GimbalError.exit_code = None
InputError.exit_code = 1
Infeasible.exit_code = 2
NumericalError.exit_code = 3
InternalError.exit_code = 101

PathLike = Union[str, "os.PathLike[str]"]


def _optional(module: str, what: str):
    try:
        return __import__(module)
    except ImportError as e:
        raise ImportError(f"{what} needs the `{module}` package: pip install {module}") from e


class Gimbal:
    """A gimbal's parameters (the paper's Table 1 layout), SI units.

    ``Gimbal.paper()``, ``Gimbal.from_toml(path)`` (a gimbal file), or keyword arguments with the
    tables of a gimbal file::

        Gimbal(name="my-seeker",
               inner={"jxx": 0.05, "jyy": 0.325, "jzz": 0.2},      # kg m^2
               outer={"jxx": 0.1, "jyy": 0.4, "jzz": 0.6},
               elevation={"viscous": 0.56, "coulomb": 0.75, "cable": 0.1},  # N m s/rad, N m, N m/rad
               azimuth={"viscous": 0.56, "coulomb": 0.75, "cable": 0.1})

    validated as a gimbal file is (the messages name ``Gimbal(...)`` and the field). In a design
    spec or scenario dict, ``"gimbal": g`` names its file (or ``paper``); save a keyword gimbal
    first (:meth:`save`).
    """

    def __init__(self, *, inner: Dict[str, float], outer: Dict[str, float], elevation: Dict[str, float],
                 azimuth: Dict[str, float], name: Optional[str] = None, _native_gimbal=None):
        if _native_gimbal is None:
            table = {"name": name, "inner": inner, "outer": outer, "elevation": elevation, "azimuth": azimuth}
            _native_gimbal = _native.NativeGimbal.from_dict(table, "Gimbal(...)")
        self._g = _native_gimbal
        self._params = json.loads(self._g.to_json())

    @classmethod
    def _wrap(cls, g) -> "Gimbal":
        self = cls.__new__(cls)
        self._g = g
        self._params = json.loads(g.to_json())
        return self

    @classmethod
    def paper(cls) -> "Gimbal":
        """The paper's gimbal (Table 1)."""
        return cls._wrap(_native.NativeGimbal.paper())

    @classmethod
    def from_toml(cls, path: PathLike) -> "Gimbal":
        """A gimbal file (README, "Your own gimbal")."""
        return cls._wrap(_native.NativeGimbal.from_toml(os.fspath(path)))

    @property
    def name(self) -> str:
        return self._params["name"]

    @property
    def params(self) -> Dict[str, Any]:
        """The parameters: ``inner``/``outer`` inertias (kg m^2), ``elevation``/``azimuth`` joints."""
        return json.loads(json.dumps(self._params))

    @property
    def reference(self) -> Optional[str]:
        """``"paper"``, the file's path, or ``None`` (made from keyword arguments)."""
        return self._g.reference

    @property
    def identity(self) -> str:
        """The name and parameter hash, as every output names the gimbal."""
        return self._g.identity()

    def to_toml(self) -> str:
        """The gimbal file's text."""
        p = self._params
        lines = [f"name = {json.dumps(p['name'])}"]
        for sec in ("inner", "outer"):
            lines += [f"[{sec}]"] + [f"j{k} = {p[sec][k]!r}" for k in ("xx", "yy", "zz")]
        for sec in ("elevation", "azimuth"):
            lines += [f"[{sec}]"] + [f"{k} = {p[sec][k]!r}" for k in ("viscous", "coulomb", "cable")]
        return "\n".join(lines) + "\n"

    def save(self, path: PathLike) -> "Gimbal":
        """Writes the gimbal file and returns the gimbal as read back from it (its reference)."""
        Path(path).write_text(self.to_toml())
        return Gimbal.from_toml(path)

    def __repr__(self) -> str:
        return f"Gimbal({self.identity})"


class VertexModel(NamedTuple):
    """The design model at one vertex: ``x' = A x + B u + G w``, ``z = C x`` (x: the tracking
    state, u: motor torques [T_el, T_az] in N m, w: the disturbance torques, z: the LOS-rate
    errors omega_ey, omega_ez in rad/s)."""

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray

    @property
    def ss(self):
        """The model as a ``control.StateSpace`` from ``[u; w]`` to ``z`` (needs python-control)."""
        control = _optional("control", "VertexModel.ss")
        B = np.hstack([self.B, self.G])
        return control.StateSpace(self.A, B, self.C, np.zeros((self.C.shape[0], B.shape[1])))


def _mat(m) -> np.ndarray:
    rows, cols, v = m
    return np.array(v, dtype=float).reshape(rows, cols)


def _ss_mats(s):
    return tuple(_mat(m) for m in s)


class VertexLoop:
    """The LOS rate loop of a design at one vertex, as gimbal's frequency view builds it
    (``gimbal.metrics.frequency``): ``plant`` from the torques to the measured rates,
    ``controller`` from the rates to the torques (``u = K y``), both as (A, B, C, D) numpy tuples,
    and gimbal's own ``analysis`` (per axis: crossover_hz, phase_margin_deg, gain_margin_db,
    bandwidth_hz, ...)."""

    def __init__(self, plant, controller, analysis, response=None):
        self.plant = plant
        self.controller = controller
        self.analysis = analysis
        self._response = response

    def response(self, f_hz) -> np.ndarray:
        """gimbal's loop gains ``L_i`` at the frequencies ``f_hz`` (Hz): complex, shape (n, 2)
        (pitch, yaw); NaN at a pole."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        r = np.array(self._response([float(v) for v in f]), dtype=float).reshape(len(f), 4)
        return np.stack([r[:, 0] + 1j * r[:, 1], r[:, 2] + 1j * r[:, 3]], axis=1)

    def axis_analysis(self, axis: int) -> Dict[str, Any]:
        """gimbal's analysis of axis 0 (pitch) or 1 (yaw)."""
        return self.analysis["axes"][axis]

    def loop_gain_matrices(self, axis: int):
        """(A, B, C, D) of the loop gain ``L_i`` of axis ``i`` (0 pitch, 1 yaw), broken at the plant
        input of that axis with the other loop closed (``L_i = -(M_ii + M_ij M_ji / (1 - M_jj))``,
        ``M = K P``: gimbal's convention, that of loopmargin)."""
        Ap, Bp, Cp, Dp = self.plant
        Ak, Bk, Ck, Dk = self.controller
        if np.any(Dp):
            raise ValueError("the plant has a feedthrough: the loop is not strictly proper")
        i, j = axis, 1 - axis
        ei = np.zeros((2, 1))
        ei[i] = 1.0
        Ej = np.zeros((2, 2))
        Ej[j, j] = 1.0
        np_, nk = Ap.shape[0], Ak.shape[0]
        A = np.block([[Ap + Bp @ Ej @ Dk @ Cp, Bp @ Ej @ Ck], [Bk @ Cp, Ak]])
        B = np.vstack([Bp @ ei, np.zeros((nk, 1))])
        C = -np.hstack([ei.T @ Dk @ Cp, ei.T @ Ck])
        D = np.zeros((1, 1))
        assert A.shape == (np_ + nk, np_ + nk)
        return A, B, C, D

    def loop_gain(self, axis: int):
        """``L_i`` as a SISO ``control.StateSpace`` (needs python-control), for ``control.bode``,
        ``control.margin``."""
        control = _optional("control", "VertexLoop.loop_gain")
        return control.StateSpace(*self.loop_gain_matrices(axis))

    @property
    def plant_ss(self):
        """The plant as a ``control.StateSpace``."""
        return _optional("control", "VertexLoop.plant_ss").StateSpace(*self.plant)

    @property
    def controller_ss(self):
        """The controller as a ``control.StateSpace``."""
        return _optional("control", "VertexLoop.controller_ss").StateSpace(*self.controller)


class Design:
    """A certified FTB design (the design JSON, as ``gimbal design --out`` writes it)."""

    def __init__(self, native):
        self._d = native

    @classmethod
    def load(cls, path: PathLike) -> "Design":
        """Reads a design JSON; its certificate is re-verified (as ``gimbal simulate --design``)."""
        return cls(_native.NativeDesign.load(os.fspath(path)))

    @classmethod
    def from_json(cls, text: str) -> "Design":
        """Parses design JSON text; its certificate is re-verified."""
        return cls(_native.NativeDesign.from_json(text))

    def to_json(self) -> str:
        """The design JSON (byte for byte what ``gimbal design --out`` writes for it)."""
        return self._d.to_json()

    def save(self, path: PathLike) -> None:
        """Writes the design JSON."""
        Path(path).write_text(self.to_json())

    @property
    def gains(self) -> np.ndarray:
        """The vertex gains K_j, shape (vertices, 2, 4): ``u = K(p) x``, N m per unit of x."""
        n, flat = self._d.gains()
        return np.array(flat, dtype=float).reshape(n, 2, 4)

    @property
    def vertices(self) -> List[Dict[str, Any]]:
        """The polytope's vertices (omega_ax, omega_ay in rad/s, theta in rad), in gain order."""
        return json.loads(self._d.vertices_json())

    @property
    def certificate(self) -> Dict[str, Any]:
        """The certificate (c2, the Lyapunov matrices, every condition's margin, ...)."""
        return json.loads(self._d.certificate_json())

    @property
    def settings(self) -> Dict[str, Any]:
        """The settings it was made with (c1, c2, T, d, alpha, R, the box, the gimbal, ...)."""
        return json.loads(self._d.settings_json())

    @property
    def report(self) -> Optional[str]:
        """What ``gimbal design`` prints (for a design made by :func:`design`)."""
        return self._d.report

    @property
    def source(self) -> Optional[str]:
        """The design file it was read from, if any."""
        s = self._d.source
        return None if s is None else os.fspath(s)

    def vertex_state_space(self, j: int) -> VertexModel:
        """The design model at vertex ``j`` (0-based): A, B, G, C; ``.ss`` gives a
        ``control.StateSpace``."""
        return VertexModel(*_ss_mats(self._d.vertex_state_space(j)))

    def vertex_loop(self, j: int) -> VertexLoop:
        """The rate loop of this design's controller at vertex ``j`` (0-based) and gimbal's own
        frequency-domain analysis of it."""
        plant, controller, analysis = self._d.vertex_loop(j)
        return VertexLoop(_ss_mats(plant), _ss_mats(controller), json.loads(analysis),
                          lambda f: self._d.vertex_loop_response(j, f))

    def __repr__(self) -> str:
        s = self.settings
        return f"Design({len(self.vertices)} vertices, c2 = {self.certificate.get('c2')}, gimbal {s['gimbal']})"


def _natives(v):
    """A dict or list with every Gimbal replaced by the native object the Rust side reads."""
    if isinstance(v, Gimbal):
        return v._g
    if isinstance(v, dict):
        return {k: _natives(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_natives(x) for x in v]
    return v


def design(spec: Union[None, Dict[str, Any], PathLike] = None) -> Design:
    """``gimbal design``: the FTB synthesis of the LMIs (39)-(45), certified.

    ``spec``: ``None`` or ``{}`` for the paper's setting (as ``gimbal design`` without
    ``--config``), a dict with the keys of a design file (``{"c2": 120, "alpha": 0.3}``; a relative
    gimbal path is taken from the working directory), or the path of a design file (TOML).
    Raises :class:`Infeasible` when no certified controller exists.
    """
    if isinstance(spec, dict):
        spec = _natives(spec)
    elif spec is not None:
        spec = os.fspath(spec)
    return Design(_native.design(spec))


class Run(dict):
    """One simulation: the CSV's columns as numpy arrays (``run["w_ey"]``), in ``columns`` order,
    plus ``metrics`` (the closed-loop metrics record, as ``simulate --metrics`` writes it; ``None``
    open loop) and ``about`` (scenario, controller, design, plant)."""

    columns: List[str]
    metrics: Optional[Dict[str, Any]]
    about: str

    def to_frame(self):
        """A pandas DataFrame of the columns; ``attrs`` holds ``metrics`` and ``about``."""
        pd = _optional("pandas", "Run.to_frame")
        df = pd.DataFrame({c: self[c] for c in self.columns})
        df.attrs["metrics"] = self.metrics
        df.attrs["about"] = self.about
        return df


def _have(module: str) -> bool:
    try:
        __import__(module)
        return True
    except ImportError:
        return False


def simulate(scenario: Union[Dict[str, Any], PathLike], controller: Optional[str] = None,
             design: Union[None, Design, PathLike] = None, *, weights: Optional[str] = None,
             sample_rate_hz: Optional[float] = None, plant_mismatch: Optional[str] = None,
             dt: Optional[float] = None, frame: Optional[bool] = None):
    """``gimbal simulate``: an open-loop scenario, or a closed-loop experiment.

    ``scenario``: a built-in experiment (``"paper-pitch"``, ``"paper-yaw"``), the path of a
    scenario file, or a dict with its keys. ``controller``: ``"pi"``, ``"pi-matched"`` or
    ``"ftb"``; ``design``: a :class:`Design` or a design JSON path (default: the paper's eq-48
    gains); ``weights`` (``"exact"``/``"paper"``), ``sample_rate_hz``, ``plant_mismatch``
    (``"refuse"``/``"allow"``) and ``dt`` as the CLI's flags.

    Returns the columns of the CSV the CLI writes (the same numbers, ``t`` rounded as there) with
    the metrics: a pandas DataFrame (metrics and description in ``.attrs``) when pandas is
    installed and ``frame`` is not False, else a :class:`Run` (a dict of numpy arrays).
    """
    scenario = _natives(scenario) if isinstance(scenario, dict) else os.fspath(scenario)
    native_design = None
    if isinstance(design, Design):
        native_design = design._d
    elif design is not None:
        native_design = os.fspath(design)
    names, rows, data, metrics, about = _native.simulate(
        scenario, controller, native_design, weights, sample_rate_hz, plant_mismatch, dt)
    cols = np.frombuffer(data, dtype="<f8").reshape(len(names), rows)
    run = Run((n, cols[i].copy()) for i, n in enumerate(names))
    run.columns = list(names)
    run.metrics = None if metrics is None else json.loads(metrics)
    run.about = about
    if frame or (frame is None and _have("pandas")):
        return run.to_frame()
    return run


def study(config: PathLike, out: PathLike, *, threads: Optional[int] = None, dt: Optional[float] = None,
          csv_every: Optional[int] = None) -> Dict[str, Any]:
    """``gimbal study --config CONFIG --out OUT``: report.html, summary.json, the designs and one
    CSV per run into ``out``. Returns ``{"summary": <summary.json>, "files": [...]}``."""
    files = _native.study(os.fspath(config), os.fspath(out), threads, dt, csv_every)
    summary = json.loads((Path(out) / "summary.json").read_text())
    return {"summary": summary, "files": [os.fspath(f) for f in files]}


def _table(path: Path):
    if _have("pandas"):
        import pandas as pd

        return pd.read_csv(path)
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    return data


def _design_of(design: Union[Design, PathLike]) -> Design:
    return design if isinstance(design, Design) else Design.load(design)


def verify(design: Union[Design, PathLike], runs: int = 1000, seed: int = 1, *, out: Optional[PathLike] = None,
           dt: float = 1e-4, grid: int = 41, theta_grid: int = 21, plant: str = "covered",
           initial: str = "surface",
           kinds: Sequence[str] = ("sine", "step", "pulse", "noise", "worst-case"),
           scale_gains: Optional[float] = None, claim_c2: Optional[float] = None) -> Dict[str, Any]:
    """``gimbal verify``: the grid check of the design's LMIs and ``runs`` Monte-Carlo runs on the
    nonlinear plant (seeded from ``seed`` and the run index only).

    Writes grid.csv, runs.csv, summary.json, manifest.json, the histogram and report.html into
    ``out`` (a temporary directory, removed afterwards, when ``None``). Returns
    ``{"summary": ..., "grid": ..., "runs": ...}`` (tables as DataFrames with pandas, else numpy
    structured arrays). A failing verdict raises :class:`NumericalError` with the CLI's message;
    its ``summary`` attribute holds the summary.
    """
    d = _design_of(design)

    def go(dir_: Path):
        summary, failed = _native.verify(d._d, os.fspath(dir_), runs, seed, dt, grid, theta_grid, plant,
                                         initial, list(kinds), scale_gains, claim_c2)
        result = {"summary": json.loads(summary), "grid": _table(dir_ / "grid.csv"),
                  "runs": _table(dir_ / "runs.csv")}
        if failed is not None:
            e = NumericalError(failed)
            e.summary = result["summary"]
            e.result = result
            raise e
        return result

    if out is not None:
        return go(Path(out))
    with tempfile.TemporaryDirectory(prefix="gimbal-verify-") as tmp:
        return go(Path(tmp) / "verify")


def export(design: Union[Design, PathLike], sample_rate_hz: float, out: PathLike, *, precision: str = "f64",
           controller: str = "ftb", scenario: PathLike = "paper-pitch",
           torque_max: Union[None, float, Sequence[float]] = None,
           gyro_range_deg_s: float = 2000.0) -> Dict[str, Any]:
    """``gimbal export``: the design (or the paper's PI, ``controller="pi"``) as a C99 module and a
    ``no_std`` Rust crate with golden vectors, into ``out``. ``torque_max`` (N m, one value or
    ``(T_el, T_az)``; default the design's budget) saturates the torque with anti-windup; a gyro
    reading beyond ``gyro_range_deg_s`` (deg/s) or non-finite is a fault. Returns what was measured
    (rows, per-step operation counts, sizes, the sampled loop's spectral radius per vertex, ...)."""
    d = _design_of(design)
    if torque_max is not None:
        torque_max = [float(torque_max)] if isinstance(torque_max, (int, float)) else [float(t) for t in torque_max]
    summary = _native.export(d._d, float(sample_rate_hz), os.fspath(out), precision, controller,
                             os.fspath(scenario), torque_max, float(gyro_range_deg_s))
    return json.loads(summary)
