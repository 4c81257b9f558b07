"""pgdsl: robust decentralized backstepping control of power systems, from Python.

The Rust toolkit's own layers, with pandas results:

- ``read_network(network, dynamics=None)`` -> :class:`Network` (power flow, machines);
- ``design(network, dynamics, infinite=..., loop=...)`` -> :class:`Design` (bounds, gains, mu);
- ``Scenario.load(path)`` / ``Scenario.from_dict(d)`` -> :class:`Scenario`, whose
  ``simulate()``, ``cct()`` and ``screen()`` are ``pgdsl simulate``, ``pgdsl cct`` and
  ``pgdsl screen``; ``sweep(path)`` is ``pgdsl sweep``; ``merge(shards)`` is ``pgdsl merge``;
- ``pgdsl.dask.screen(scenario, client)`` runs a screening on a Dask cluster.

Errors are :class:`PgdslError` (base), :class:`InputError`, :class:`DesignError` and
:class:`SimulationError`, with the tool's messages. Long calls release the GIL, report
progress (``progress=`` a callable ``f(done, total)``, ``True`` for a tqdm bar when tqdm is
installed, ``False`` for none) and stop on Ctrl-C.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from . import _pgdsl
from ._pgdsl import DesignError, InputError, PgdslError, SimulationError

__version__ = _pgdsl.__version__

__all__ = [
    "PgdslError",
    "InputError",
    "DesignError",
    "SimulationError",
    "Network",
    "read_network",
    "Design",
    "design",
    "Scenario",
    "Simulation",
    "sweep",
    "merge",
]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[bool, None, Callable[[int, int], Any]]


def _progress(progress: Progress, what: str) -> Tuple[Optional[Callable[[int, int], Any]], Any]:
    """The callback handed to the extension, and a bar to close afterwards (or None)."""
    if callable(progress):
        return progress, None
    if not progress:
        return None, None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, None
    bar = None

    def update(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, desc=what, unit="")
        bar.n = done
        bar.refresh()

    class _Closer:
        def close(self) -> None:
            if bar is not None:
                bar.close()

    return update, _Closer()


def _call(progress: Progress, what: str, f: Callable[[Optional[Callable[[int, int], Any]]], Any]) -> Any:
    callback, closer = _progress(progress, what)
    try:
        return f(callback)
    finally:
        if closer is not None:
            closer.close()


# pandas 3 parses floats exactly by default (and deprecates asking for it); before 3 it
# must be asked for.
_EXACT: Dict[str, Any] = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def _csv(text: str) -> pd.DataFrame:
    """A CSV of the tool, parsed so that every float is the one written."""
    return pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=[""], **_EXACT)


# --------------------------------------------------------------------------- networks


class Network:
    """A network and its power flow (and, with a ``.dyr``, its machines).

    Attributes:
        power_flow: DataFrame, one row per bus: ``bus, kind, vm, va_deg, p_pu, q_pu``.
        machines: DataFrame, one row per machine (empty without dynamics): ``name, bus, id,
            machine, exciter, stabilizer, governor, h_s, d_pu, x_d_prime_pu, r_a_pu, p_g_pu,
            q_g_pu, v_t_pu`` (system base).
        warnings: what the readers and the power flow said about the files.
    """

    def __init__(self, report: Dict[str, Any]):
        self._report = report
        self.network: str = report["network"]
        self.dynamics: Optional[str] = report["dynamics"]
        self.base_mva: float = report["base_mva"]
        self.power_flow = pd.DataFrame(report["buses"], columns=["bus", "kind", "vm", "va_deg", "p_pu", "q_pu"])
        machine_columns = [
            "name", "bus", "id", "machine", "exciter", "stabilizer", "governor",
            "h_s", "d_pu", "x_d_prime_pu", "r_a_pu", "p_g_pu", "q_g_pu", "v_t_pu",
        ]
        self.machines = pd.DataFrame(report["machines"], columns=machine_columns)
        self.max_mismatch_pu: float = report["max_mismatch_pu"]
        self.iterations: int = report["iterations"]
        self.warnings: List[str] = report["warnings"]

    def __repr__(self) -> str:
        return f"Network({self.network!r}, {len(self.power_flow)} buses, {len(self.machines)} machines)"


def read_network(
    network: PathLike,
    dynamics: Optional[PathLike] = None,
    *,
    infinite: Sequence[str] = (),
    islands: str = "refuse",
    frequency: float = 60.0,
) -> Network:
    """Reads a MATPOWER ``.m`` or PSS/E ``.raw`` network and solves its AC power flow; with a
    ``.dyr``, also its machines and their models. ``infinite``: generators ``"BUS:ID"`` taken as
    infinite buses. ``islands="main"`` studies the main island (and says so in ``warnings``)."""
    report = _pgdsl.read_network(
        os.fspath(network),
        None if dynamics is None else os.fspath(dynamics),
        list(infinite),
        islands,
        frequency,
    )
    return Network(json.loads(report))


# --------------------------------------------------------------------------- design


class Design:
    """A decentralized design of a network (``pgdsl design --network``).

    Attributes:
        bounds: DataFrame, one row per designed machine: ``machine, e_q_prime0, p_max, q_max,
            gamma1, gamma2, g_sin`` (the interconnection bounds (21)/(25); the last three are
            lists over the other machines).
        gains: DataFrame indexed by machine: a linear law's gains (its control at the unit
            states), or a nonlinear law's gradient at the origin, and for "steam_valve_accel"
            the valve command's gains ``dPc_d<state>``; plus ``phi_prime``, ``l``,
            ``lambda_min_q``, ``lambda_max_p``, ``riccati_residual``.
        mu: DataFrame of one row: the L2-gain level mu in both conventions.
        excluded: DataFrame of the machines not designed and why.
        report: the whole report as a dict (as ``pgdsl design --json``).
    """

    def __init__(self, report: Dict[str, Any], toml_text: str):
        self.report = report
        self._toml = toml_text
        self.warnings: List[str] = report["warnings"]
        self.bounds = pd.DataFrame(
            [
                {"machine": m["name"], "e_q_prime0": m["e_q_prime0"], **m["bounds"]}
                for m in report["machines"]
            ],
            columns=["machine", "e_q_prime0", "p_max", "q_max", "gamma1", "gamma2", "g_sin"],
        )
        rows = []
        for sub in report["design"]["subsystems"]:
            row: Dict[str, Any] = {"machine": sub["name"]}
            for key in ("phi_prime", "l", "lambda_min_q", "lambda_max_p", "riccati_residual"):
                row[key] = sub[key]
            if sub.get("gains") is not None:
                row.update({f"gain_{k}": v for k, v in sub["gains"].items()})
            if sub.get("du_dx_origin") is not None:
                row.update({f"du_d{k}": v for k, v in sub["du_dx_origin"]["components"].items()})
            if sub.get("valve_command") is not None:
                row.update({f"dPc_d{k}": v for k, v in sub["valve_command"].items()})
            rows.append(row)
        self.gains = pd.DataFrame(rows).set_index("machine") if rows else pd.DataFrame()
        self.mu = pd.DataFrame([report["design"]["mu"]])
        self.excluded = pd.DataFrame(report["excluded"], columns=["machine", "reason"])

    def to_toml(self) -> str:
        """The design file, as ``pgdsl design --network ... --write FILE`` writes it."""
        return self._toml

    def write(self, path: PathLike) -> Path:
        """Writes the design file to ``path``; a scenario's ``[controller] design`` reads it."""
        p = Path(path)
        p.write_text(self._toml, encoding="utf-8")
        return p

    def __repr__(self) -> str:
        return f"Design({len(self.bounds)} machines, mu = {self.report['design']['mu']['l2']:.4g})"


def design(
    network: PathLike,
    dynamics: PathLike,
    *,
    infinite: Sequence[str] = (),
    loop: str = "excitation",
    machines: Optional[Sequence[str]] = None,
    frequency: float = 60.0,
    islands: str = "refuse",
    topologies: Optional[str] = None,
    e_q_max_factor: float = 1.2,
    field_ceiling: float = 5.0,
    t_d0_uncertainty: float = 0.1,
    method: str = "paper",
    mu: Optional[float] = None,
    valve_lag: Optional[float] = None,
) -> Design:
    """Designs the ``loop`` ("excitation", "steam_valve" or "steam_valve_accel") of every
    machine of a network (or of ``machines``, named ``BUS_ID``), as ``pgdsl design --network
    NETWORK --dynamics DYR``; a "steam_valve_accel" design needs ``valve_lag``, the time
    constant T_f (s) of its valve stage (``--valve-lag``).

    ``method="practical"`` is ``--method practical`` (own-speed term cancelled, constants
    chosen per machine at the L2 level ``mu``, default the paper's); ``topologies`` defaults
    to the method's ("n-1+faults" for the paper's, "n-1-connected" for the practical one)."""
    report, text = _pgdsl.design_network_json(
        os.fspath(network),
        os.fspath(dynamics),
        list(infinite),
        loop,
        None if machines is None else list(machines),
        frequency,
        islands,
        topologies,
        e_q_max_factor,
        field_ceiling,
        t_d0_uncertainty,
        method,
        mu,
        valve_lag,
    )
    return Design(json.loads(report), text)


# --------------------------------------------------------------------------- scenarios


class Simulation:
    """The runs of a scenario (``pgdsl simulate``).

    Attributes:
        traces: dict ``(reading, controller) -> DataFrame`` indexed by ``t``, its columns named
            as the CSV's (``delta_deg_30_1``, ..., ``limits_30_1``, ``delta_coi_deg``, then the
            field laws' own states such as the voltage loop's ``zeta_30_1``); every float is the
            one the CSV holds.
        runs: DataFrame, one row per run: ``reading, controller, label, verdict, stable,
            settled, settling_time_s, t_final_s, wall_time_s, accuracy_warning``.
        metrics: DataFrame, one row per run and machine: ``reading, controller, machine,
            delta0_deg`` and the machine's metrics (``max_abs_delta_dev_deg``, ...).
        certificate: dict ``(reading, controller) -> dict`` (only with ``certificate=True``, for
            the derived laws).
    """

    def __init__(self, runs: List[Dict[str, Any]]):
        self.traces: Dict[Tuple[str, str], pd.DataFrame] = {}
        self.certificate: Dict[Tuple[str, str], Any] = {}
        run_rows = []
        metric_rows = []
        for r in runs:
            key = (r["reading"], r["controller"])
            self.traces[key] = _trace(r["columns"], r["data"])
            report = json.loads(r["report"])
            run_rows.append(
                {
                    "reading": r["reading"],
                    "controller": r["controller"],
                    "label": report["label"],
                    "verdict": r["verdict"],
                    "stable": report["stable"],
                    "settled": report["settled"],
                    "settling_time_s": report["settling_time_s"],
                    "t_final_s": report["t_final_s"],
                    "wall_time_s": report["wall_time_s"],
                    "accuracy_warning": r["accuracy_warning"],
                }
            )
            for m in report["machines"]:
                metric_rows.append({"reading": r["reading"], "controller": r["controller"], "machine": m.pop("name"), **m})
            if report.get("certificate") is not None:
                self.certificate[key] = report["certificate"]
        self.runs = pd.DataFrame(run_rows)
        self.metrics = pd.DataFrame(metric_rows)

    def trace(self, controller: str, reading: Optional[str] = None) -> pd.DataFrame:
        """The trace of ``controller`` (on ``reading``, default the first one)."""
        for (r, c), df in self.traces.items():
            if c == controller and (reading is None or r == reading):
                return df
        raise KeyError(f"no run of {controller!r}" + ("" if reading is None else f" on {reading!r}"))

    def __repr__(self) -> str:
        runs = ", ".join(f"{r}/{c}: {v}" for r, c, v in zip(self.runs.reading, self.runs.controller, self.runs.verdict))
        return f"Simulation({runs})"


def _trace(columns: List[str], data: List[Any]) -> pd.DataFrame:
    values: Dict[str, Any] = {}
    for name, column in zip(columns, data):
        if isinstance(column, (bytes, bytearray)):
            values[name] = np.frombuffer(column, dtype="<f8")
        else:
            values[name] = pd.array(column, dtype="string")
    df = pd.DataFrame(values, columns=columns)
    return df.set_index("t")


class Scenario:
    """A scenario file: a network or the paper's cases, a fault, the controllers to run."""

    def __init__(self, inner: "_pgdsl.Scenario"):
        self._inner = inner

    @classmethod
    def load(cls, path: PathLike) -> "Scenario":
        """Reads a scenario file (e.g. ``data/scenarios/ieee39.toml``)."""
        return cls(_pgdsl.Scenario.load(os.fspath(path)))

    @classmethod
    def from_dict(cls, d: Dict[str, Any], base_dir: PathLike = ".") -> "Scenario":
        """A scenario from a dict with the file's tables and keys (``{"name": ..., "network":
        {"file": ...}, "fault": {...}, "controller": {"run": [...]}}``); relative paths are
        taken relative to ``base_dir``."""
        source = Path(base_dir) / f"{d.get('name', 'scenario')}.toml"
        return cls(_pgdsl.Scenario.from_json(json.dumps(d), os.fspath(source)))

    @classmethod
    def from_toml(cls, text: str, source: PathLike = "scenario.toml") -> "Scenario":
        """A scenario from the text of a file; relative paths are taken from ``source``'s folder."""
        return cls(_pgdsl.Scenario.parse(text, os.fspath(source)))

    name = property(lambda self: self._inner.name)
    title = property(lambda self: self._inner.title)
    source = property(lambda self: Path(self._inner.source))
    horizon = property(lambda self: self._inner.horizon)
    controllers = property(lambda self: list(self._inner.controllers))
    readings = property(lambda self: list(self._inner.readings))
    machines = property(lambda self: list(self._inner.machines))
    warnings = property(lambda self: list(self._inner.warnings))

    def with_controllers(self, controllers: Sequence[str]) -> "Scenario":
        """This scenario with ``controllers`` in place of its ``[controller] run``."""
        return Scenario(self._inner.with_controllers(list(controllers)))

    def _select(self, controllers: Optional[Sequence[str]]) -> "_pgdsl.Scenario":
        return self._inner if controllers is None else self._inner.with_controllers(list(controllers))

    def simulate(
        self,
        controllers: Optional[Sequence[str]] = None,
        *,
        certificate: bool = False,
        progress: Progress = False,
    ) -> Simulation:
        """Every controller (default: the scenario's ``[controller] run``) on every reading."""
        inner = self._select(controllers)
        runs = _call(progress, f"simulate {self.name}", lambda cb: inner.simulate(certificate, cb))
        return Simulation(runs)

    def cct(
        self,
        controllers: Optional[Sequence[str]] = None,
        *,
        tol: float = 1e-3,
        upper: float = 1.0,
        scan: int = 10,
        reclosing: str = "keep_open_interval",
        progress: Progress = True,
    ) -> pd.DataFrame:
        """The critical clearing time of the scenario's fault per reading and controller:
        ``reading, controller, status, cct, unstable_from, tolerance, upper, non_monotonic,
        warnings, wall_time_s`` (and the probes, ``scan`` and ``bisection``, as lists)."""
        inner = self._select(controllers)
        text = _call(progress, f"cct {self.name}", lambda cb: inner.cct(tol, upper, scan, reclosing, cb))
        return pd.DataFrame(json.loads(text))

    def modes(
        self, controllers: Optional[Sequence[str]] = None, *, count: int = 10, period: Optional[float] = None
    ) -> pd.DataFrame:
        """The small-signal modes of each controller's closed loop at the scenario's steady
        state (``pgdsl modes``): one row per mode, the least stable first within each
        controller, with columns ``controller, real, imag, frequency_hz, damping_ratio,
        unstable, participation``. ``participation`` is a list of ``{machine, state, factor}``
        for the ``count`` first modes of each controller, empty for the others.
        ``df.attrs["analyses"]`` holds each controller's ``states``, ``frozen_states`` and
        ``residual``. With ``period``, the laws are sampled every ``period`` s behind a
        zero-order hold (``pgdsl modes --period``): the modes are ``ln z / period`` of the
        one-period map's multipliers, and the attrs hold ``spectral_radius`` and ``inputs`` in
        place of ``residual``."""
        analyses = json.loads(self._select(controllers).modes(count, period))
        rows = [dict(controller=a["controller"], **m) for a in analyses for m in a["modes"]]
        df = pd.DataFrame(
            rows,
            columns=[
                "controller",
                "real",
                "imag",
                "frequency_hz",
                "damping_ratio",
                "unstable",
                "participation",
            ],
        )
        df.attrs["analyses"] = [{k: v for k, v in a.items() if k != "modes"} for a in analyses]
        return df

    def sampling_bound(self, controllers: Optional[Sequence[str]] = None) -> pd.DataFrame:
        """The longest sampling period (zero-order hold) that keeps each controller's closed
        loop stable at its steady state (``pgdsl modes --sampling-bound``): one row per
        controller, ``controller, inputs, stable_up_to, unstable_from, failing_mode``.
        ``inputs`` lists the held commands (empty: nothing is sampled and there is no bound);
        ``stable_up_to`` is None when the loop is unstable at 1e-4 s already, and
        ``unstable_from`` None when it is stable at every period tried, up to 1 s."""
        bounds = json.loads(self._select(controllers).sampling_bound())
        columns = ["controller", "inputs", "stable_up_to", "unstable_from", "failing_mode"]
        return pd.DataFrame(bounds, columns=columns)

    def screen(
        self,
        *,
        lines: Optional[str] = None,
        tol: float = 1e-3,
        upper: float = 1.0,
        scan: int = 10,
        threads: Optional[int] = None,
        shard: Optional[Tuple[int, int]] = None,
        progress: Progress = True,
    ) -> pd.DataFrame:
        """Contingency screening (``pgdsl screen``): the CCT of a bolted fault at each end of
        every circuit (or of ``lines``, e.g. ``"16-17,2-*"``), cleared by tripping it. One row
        per contingency, the columns of ``screen.csv``. ``df.attrs`` holds ``csv`` (the text of
        ``screen.csv``) and ``json``; with ``shard=(k, n)`` only that slice, and
        ``attrs["shard"]`` is the JSON of ``shard-K-of-N.json`` (for :func:`merge`)."""
        text, csv = _call(
            progress,
            f"screen {self.name}",
            lambda cb: self._inner.screen(lines, tol, upper, scan, threads, shard, cb),
        )
        df = _csv(csv)
        df.attrs["csv"] = csv
        if shard is None:
            df.attrs["json"] = text
        else:
            df.attrs["shard"] = text
        return df

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, source={str(self.source)!r})"


def sweep(path: PathLike, *, threads: Optional[int] = None, progress: Progress = True) -> pd.DataFrame:
    """Runs a sweep file (``pgdsl sweep``): one row per cell, the columns of its CSV
    (``df.attrs["csv"]``, ``df.attrs["json"]``)."""
    text, csv = _call(progress, f"sweep {Path(path).stem}", lambda cb: _pgdsl.sweep(os.fspath(path), threads, cb))
    df = _csv(csv)
    df.attrs["csv"] = csv
    df.attrs["json"] = text
    return df


def merge(shards: Iterable[Union[str, pd.DataFrame]]) -> pd.DataFrame:
    """Joins screening shards (the DataFrames of ``Scenario.screen(shard=...)``, or the texts of
    ``shard-K-of-N.json``) as ``pgdsl merge`` does, with its checks; the result equals the
    unsharded screening's, ``attrs["csv"]`` byte for byte."""
    named = []
    for k, s in enumerate(shards):
        text = s.attrs["shard"] if isinstance(s, pd.DataFrame) else s
        named.append((f"shard {k + 1}", text))
    text, csv, warning = _pgdsl.merge_shards(named)
    df = _csv(csv)
    df.attrs["csv"] = csv
    df.attrs["json"] = text
    df.attrs["warnings"] = [] if warning is None else [warning]
    return df
