"""Parameter studies (``mechsim sweep``): one case run at many points on Dask workers.

A sweep is the ``analyses.sweep`` section of a case: a grid (every combination of the values of
some case paths), Monte Carlo points (each path drawn from a seeded distribution), or SALib's
seeded Morris or Sobol design over uniform bounds, whose outputs then get SALib's sensitivity
indices (:attr:`SweepResult.sensitivity`; none for an output when a point of the design failed). Each point
is the parsed case with its values substituted by :func:`mechsim.case.paths.set_values` -- no
YAML is read again, and the substituted case is validated as a loaded one (a point whose case is
invalid is recorded as bad input with its path and value, it does not stop the sweep). A point
runs the analyses the sweep names through :func:`mechsim.pipeline.run_case`, the same code as
``mechsim run``, so a point's numbers are those of running that case alone.

Execution is on ``dask.distributed``: a :class:`~distributed.LocalCluster` of worker processes by
default, or any scheduler (``tcp://HOST:PORT``). A point whose worker is lost is submitted again
(up to ``retries`` times); a point that raises is recorded with its error and the sweep goes on.
Rows are written as they arrive into Parquet chunks (``DIR/chunks/part-NNNNN.parquet``, each
written to a temporary file and renamed), so an interrupted sweep keeps every finished point and
``resume`` runs only the missing ones; the finished table is ``DIR/sweep.parquet`` (one row per
point: ``point``, one column per parameter path [SI], one per output, ``status``, ``message``,
``wall_time_s``).

Status of a point and the exit code of the sweep (the rules of ``mechsim batch``, the most severe
wins): ``ok`` 0, ``failed`` 1 (an analysis failed, or a tuning requirement was not met), ``bad
input`` 2 (the substituted case is invalid), ``crashed`` 3 (an unexpected exception, or the point's
worker was lost more often than the retries allow).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import io
import itertools
import json
import math
import signal
import threading
import time
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .case import Case
from .errors import (EXIT_ANALYSIS_FAILED, EXIT_BAD_INPUT, EXIT_CHECK_FAILED, EXIT_OK, CaseError, MechsimError,
                     Problem)

#: status of a point -> exit-code severity (as mechsim batch)
SEVERITY = {"ok": EXIT_OK, "failed": EXIT_CHECK_FAILED, "bad input": EXIT_BAD_INPUT, "crashed": EXIT_ANALYSIS_FAILED}
KEY = "analyses.sweep"
TABLE = "sweep.parquet"
META = "sweep.json"
CHUNKS = "chunks"


class SweepError(MechsimError):
    """A sweep that cannot start: a scheduler that cannot be reached, a folder holding another
    sweep to resume (exit 2)."""

    exit_code = EXIT_BAD_INPUT


class OutputPathError(LookupError):
    """An output path that leads to nothing in the results (the message lists what exists)."""


# ------------------------------------------------------------------------------------ the plan
@dataclass(frozen=True)
class SweepPlan:
    """The points of a sweep.

    Attributes
    ----------
    case : Case
        The case every point starts from: the original with its ``analyses`` replaced by the
        analyses each point runs (the case's own settings of each, or their defaults).
    kind : str
        ``grid``, ``monte_carlo`` or ``sensitivity``.
    parameters : tuple of str
        The case paths as written.
    units : tuple of str
        The SI unit of each.
    points : tuple of tuple of float
        The values of every point [SI], in point order.
    analyses : tuple of str
    outputs : dict of str to str
        Column name -> result path.
    digest : str
        SHA-256 of the case file and the points (a resumed sweep must have the same).
    sensitivity : SensitivitySpec or None
        The method, samples and bounds of a sensitivity sweep (its points are SALib's samples).
    """

    case: Case
    kind: str
    parameters: tuple[str, ...]
    units: tuple[str, ...]
    points: tuple[tuple[float, ...], ...]
    analyses: tuple[str, ...]
    outputs: dict[str, str]
    digest: str
    sensitivity: Any = None

    def values(self, index: int) -> dict[str, float]:
        return dict(zip(self.parameters, self.points[index]))


def plan_sweep(case: Case) -> SweepPlan:
    """The points of the case's ``analyses.sweep`` (validated), and the case they start from."""
    import numpy as np

    from .case.paths import get_value, unit_of

    sweep = case.analyses.sweep
    if sweep is None:
        raise CaseError([case.problem("analyses", "the case has no analyses.sweep section (what to vary and what to collect)")])
    if sweep.parameters is not None:
        kind = "grid"
        parameters = tuple(sweep.parameters)
        axes = []
        for axis in sweep.parameters.values():
            if axis.values is not None:
                axes.append(tuple(float(v) for v in axis.values))
            elif axis.spacing == "log":
                axes.append(tuple(float(v) for v in np.geomspace(axis.range[0], axis.range[1], axis.count)))
            else:
                axes.append(tuple(float(v) for v in np.linspace(axis.range[0], axis.range[1], axis.count)))
        points = tuple(itertools.product(*axes))  # the first parameter varies slowest
    elif sweep.sensitivity is not None:
        kind = "sensitivity"
        parameters = tuple(sweep.sensitivity.bounds)
        points = tuple(tuple(float(v) for v in row) for row in sensitivity_samples(sweep.sensitivity))
    else:
        kind = "monte_carlo"
        mc = sweep.monte_carlo
        parameters = tuple(mc.distributions)
        columns = []
        for path in parameters:
            dist = mc.distributions[path]
            # one stream per path, keyed by the path: its draws do not depend on the other paths
            key = int.from_bytes(hashlib.sha256(path.encode()).digest()[:8], "little")
            rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(mc.seed, spawn_key=(key,))))
            draws = rng.normal(*dist.normal, mc.samples) if dist.normal is not None else rng.uniform(*dist.uniform, mc.samples)
            if dist.relative:
                draws = draws * float(get_value(case, path))
            columns.append(tuple(float(v) for v in draws))
        points = tuple(zip(*columns))
    units = tuple(unit_of(case.spec, p) for p in parameters)
    base = point_base(case)
    record = json.dumps({"points": points, "parameters": parameters, "analyses": sweep.analyses, "outputs": sweep.outputs})
    digest = hashlib.sha256(f"{case.digest}\n{record}".encode()).hexdigest()
    return SweepPlan(base, kind, parameters, units, points, tuple(sweep.analyses), dict(sweep.outputs), digest,
                     sweep.sensitivity)


def _problem(sensitivity) -> dict:
    """SALib's problem: the case paths and their uniform bounds [SI]."""
    return {"num_vars": len(sensitivity.bounds), "names": list(sensitivity.bounds),
            "bounds": [[float(lo), float(hi)] for lo, hi in sensitivity.bounds.values()]}


def sensitivity_samples(sensitivity):
    """SALib's sample points [SI], one row per point: Morris trajectories (``samples`` x (D + 1)
    rows, ``levels`` grid levels) or Saltelli's scheme on a scrambled Sobol sequence without
    second-order terms (``samples`` x (D + 2) rows), both seeded."""
    from SALib.sample import morris, sobol

    problem = _problem(sensitivity)
    if sensitivity.method == "morris":
        return morris.sample(problem, sensitivity.samples, num_levels=sensitivity.levels or MORRIS_LEVELS, seed=sensitivity.seed)
    return sobol.sample(problem, sensitivity.samples, calc_second_order=False, seed=sensitivity.seed)


#: Morris grid levels when the case gives none (SALib's default)
MORRIS_LEVELS = 4
#: bootstrap resamples of SALib's confidence intervals, and their level
RESAMPLES = 1000
CONFIDENCE = 0.95


def sensitivity_indices(sensitivity, points, values) -> dict:
    """The indices of one output from its value at every sample point, by SALib's analyzers.

    Parameters
    ----------
    sensitivity : SensitivitySpec
    points : array (n, D)
        The sample points [SI], in SALib's order (as :func:`sensitivity_samples` gave them).
    values : array (n,)
        The output at each point; every one must be finite (the estimators need the whole design).

    Returns
    -------
    dict
        Path -> {mu_star, mu_star_conf, sigma, mu} (Morris; elementary effects per unit of the
        path's range, the output's unit) or {S1, S1_conf, ST, ST_conf} (Sobol; half-widths of the
        95 % bootstrap intervals, 1000 resamples, seeded).
    """
    import numpy as np
    from SALib.analyze import morris, sobol

    problem = _problem(sensitivity)
    x = np.asarray(points, dtype=float)
    y = np.asarray(values, dtype=float)
    if sensitivity.method == "morris":
        found = morris.analyze(problem, x, y, num_resamples=RESAMPLES, conf_level=CONFIDENCE,
                               num_levels=sensitivity.levels or MORRIS_LEVELS, seed=sensitivity.seed)
        keys = ("mu_star", "mu_star_conf", "sigma", "mu")
    else:
        found = sobol.analyze(problem, y, calc_second_order=False, num_resamples=RESAMPLES, conf_level=CONFIDENCE,
                              seed=sensitivity.seed)
        keys = ("S1", "S1_conf", "ST", "ST_conf")
    return {path: {k: float(found[k][i]) for k in keys} for i, path in enumerate(problem["names"])}


def point_base(case: Case) -> Case:
    """The case a point starts from: only the analyses the sweep names (with the case's settings,
    or the defaults), without the sweep; checked as a whole (e.g. frequency needs control)."""
    import typing

    from .case import fields
    from .case.checks import check_case
    from .case.schema import AnalysesSpec

    sweep = case.analyses.sweep
    hints = typing.get_type_hints(AnalysesSpec)
    chosen, problems = {}, []
    for name in sweep.analyses:
        declared = getattr(case.analyses, name)
        if declared is None:
            option = next(a for a in typing.get_args(hints[name]) if a is not type(None))
            try:
                declared = option()
            except TypeError:
                problems.append(case.problem(f"{KEY}.analyses", f"{name} has required settings: declare analyses.{name} "
                                                                f"in the case (each point runs it with those)"))
                continue
        chosen[name] = declared
    if problems:
        raise CaseError(problems)
    spec = dataclasses.replace(case.spec, analyses=AnalysesSpec(**chosen))
    ctx = fields.Context(str(case.path) if case.path else "<case>")
    ctx.lines.update(case.locations)
    check_case(spec, ctx, base_dir=case.path.parent if case.path is not None else None)
    if ctx.problems:
        raise CaseError([dataclasses.replace(p, message=f"{p.message} (the analyses every sweep point runs)")
                         for p in ctx.problems])
    return Case(spec=spec, path=case.path, digest=case.digest, locations=dict(case.locations))


# ------------------------------------------------------------------------------------ one point
def result_value(results: dict, path: str) -> float | None:
    """The number at ``path`` in a point's results (``modal.first_flexible.frequency_hz``).

    The first key names the analysis; each further key is, in this order, a key of a mapping, a
    named loop/run/signal of the result (``frequency.speed``, ``simulate.run``), an attribute or
    property (a method without arguments is called: ``first_flexible``), or a key of the object's
    ``to_dict()`` (``frequency.speed.phase_margin_deg``); ``[i]`` selects a list item (from 0) or
    a mapping key. Returns a float, or None where the result has no value (a margin without a
    crossover).

    Raises
    ------
    OutputPathError
        The path leads nowhere, or to something that is not a number; the message lists the keys
        that exist at the step that failed.
    """
    from .case.paths import PathError, split

    try:
        steps = split(path)
    except PathError as error:
        raise OutputPathError(str(error)) from None
    name = steps[0][1]
    if name not in results:
        raise OutputPathError(f"the points ran no {name} analysis")
    obj: Any = results[name]
    where = name
    for kind, token in steps[1:]:
        obj = _item(obj, token, where) if kind == "item" else _key(obj, token, where)
        where = f"{where}[{token}]" if kind == "item" else f"{where}.{token}"
    if obj is None:
        return None
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)) and getattr(obj, "ndim", 1) == 0:
        obj = obj.item()
    if isinstance(obj, (bool, int, float)):
        return float(obj)
    raise OutputPathError(f"{where} is {_what(obj)}, not a number; keys there: {', '.join(_choices(obj)) or 'none'}")


_CONTAINERS = ("loops", "runs", "signals")


def _key(obj: Any, token: str, where: str) -> Any:
    if isinstance(obj, dict):
        if token in obj:
            return obj[token]
        raise OutputPathError(f"{where} has no key {token!r}; keys: {', '.join(map(str, obj)) or 'none'}")
    for container in _CONTAINERS:
        named = getattr(obj, container, None)
        if isinstance(named, dict) and token in named:
            return named[token]
    if not token.startswith("_") and hasattr(obj, token):
        value = getattr(obj, token)
        if callable(value):
            import inspect

            try:
                required = [p for p in inspect.signature(value).parameters.values()
                            if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
            except (TypeError, ValueError):
                required = [None]
            if required:
                raise OutputPathError(f"{where}.{token} is a function that needs arguments")
            value = value()
        return value
    document = obj.to_dict() if hasattr(obj, "to_dict") else None
    if isinstance(document, dict) and token in document:
        return document[token]
    raise OutputPathError(f"{where} has no {token!r}; keys there: {', '.join(_choices(obj)) or 'none'}")


def _item(obj: Any, token: str, where: str) -> Any:
    if isinstance(obj, dict):
        return _key(obj, token, where)
    if isinstance(obj, (list, tuple)):
        if not token.isdigit():
            raise OutputPathError(f"{where} is a list; select an item by its index from 0, e.g. {where}[0]")
        if int(token) >= len(obj):
            raise OutputPathError(f"{where} has {len(obj)} item(s); [{token}] is beyond its end")
        return obj[int(token)]
    for container in _CONTAINERS:
        named = getattr(obj, container, None)
        if isinstance(named, dict) and token in named:
            return named[token]
    raise OutputPathError(f"{where} is {_what(obj)}; [{token}] selects nothing in it")


def _what(obj: Any) -> str:
    if isinstance(obj, (list, tuple)):
        return f"a list of {len(obj)}"
    if isinstance(obj, dict):
        return "a mapping"
    if isinstance(obj, str):
        return f"the text {obj!r}"
    shape = getattr(obj, "shape", None)
    if shape is not None:
        return f"an array of shape {tuple(shape)}"
    return f"a {type(obj).__name__}"


def _choices(obj: Any) -> list[str]:
    """The keys a path may take at ``obj``."""
    if isinstance(obj, dict):
        return [str(k) for k in obj]
    names: list[str] = []
    for container in _CONTAINERS:
        named = getattr(obj, container, None)
        if isinstance(named, dict):
            names += [str(k) for k in named]
    if dataclasses.is_dataclass(obj):
        names += [f.name for f in dataclasses.fields(obj) if f.name not in _CONTAINERS]
    names += [n for n, v in vars(type(obj)).items() if not n.startswith("_") and (isinstance(v, property) or callable(v))
              and n not in ("to_dict", "to_pandas", "tables")]
    document = obj.to_dict() if hasattr(obj, "to_dict") else None
    if isinstance(document, dict):
        names += [str(k) for k in document]
    return list(dict.fromkeys(names))


def run_point(case: Case, parameters: tuple[str, ...], analyses: tuple[str, ...], outputs: dict[str, str], index: int,
              values: tuple[float, ...]) -> dict:
    """Run one point (in a worker): substitute, validate, run the analyses, collect the outputs.

    Returns the point's row; output problems (a path leading nowhere) are under ``"_problems"``,
    not a column: they are the sweep's mistake, not the point's.
    """
    from .pipeline import run_case

    start = time.perf_counter()
    row: dict[str, Any] = {"point": index, **dict(zip(parameters, values)), **{name: math.nan for name in outputs}}
    status, messages, problems = "ok", [], []
    try:
        from .case.paths import set_values

        point = set_values(case, dict(zip(parameters, values)))
        result = run_case(point, only=analyses, keep_going=True)
    except CaseError as error:
        given = ", ".join(f"{p} = {v:.10g}" for p, v in zip(parameters, values))
        status = "bad input"
        messages.append(f"{given}: " + "; ".join(f"{p.path}: {p.message}" if p.path else p.message for p in error.problems))
        result = None
    except MechsimError as error:
        status = "failed" if error.exit_code in (EXIT_CHECK_FAILED, EXIT_ANALYSIS_FAILED) else "bad input"
        messages.append(str(error))
        result = None
    except Exception as error:  # a bug: recorded with where it happened, the sweep goes on
        status = "crashed"
        frame = traceback.extract_tb(error.__traceback__)[-1]
        messages.append(f"{type(error).__name__}: {error} ({Path(frame.filename).name}:{frame.lineno})")
        result = None
    if result is not None:
        for name, message in result.failed.items():
            status = _worse(status, "failed")
            messages.append(f"{name}: {message}")
        tuning = result.results.get("tune")
        if tuning is not None and tuning.unmet:
            status = _worse(status, "failed")
            messages += [f"tuning requirement not met: {u}" for u in tuning.unmet]
        for name, path in outputs.items():
            if path.split(".", 1)[0].split("[", 1)[0] in result.failed:
                continue  # its analysis failed: said above
            try:
                value = result_value(result.results, path)
            except OutputPathError as error:
                problems.append((name, str(error)))
                continue
            except MechsimError as error:  # e.g. first_flexible of a model without a flexible mode
                status = _worse(status, "failed")
                messages.append(f"{name}: {error}")
                continue
            if value is None:
                messages.append(f"{name}: no value ({path} is not defined at this point)")
            else:
                row[name] = value
    row.update(status=status, message="; ".join(messages), wall_time_s=time.perf_counter() - start)
    row["_problems"] = problems
    return row


def run_pickled(case: bytes, *args) -> dict:
    """:func:`run_point` with the case as pickled bytes: Dask passes bytes through untouched, where
    it serialises a Case object at 4x the cost of the no-op task itself (benchmarks/sweep.py)."""
    import pickle

    return run_point(pickle.loads(case), *args)


def _worse(a: str, b: str) -> str:
    return a if SEVERITY[a] >= SEVERITY[b] else b


# ------------------------------------------------------------------------------------ the table
def columns(plan: SweepPlan) -> list[str]:
    return ["point", *plan.parameters, *plan.outputs, "status", "message", "wall_time_s"]


def frame(plan: SweepPlan, rows: list[dict]):
    """Rows as a DataFrame with the table's columns and types."""
    import pandas as pd

    names = columns(plan)
    table = pd.DataFrame([{k: row[k] for k in names} for row in rows], columns=names)
    table["point"] = table["point"].astype("int64")
    for name in (*plan.parameters, *plan.outputs, "wall_time_s"):
        table[name] = table[name].astype("float64")
    for name in ("status", "message"):
        table[name] = table[name].astype(object).astype(str)
    return table


def parquet_bytes(table) -> bytes:
    buffer = io.BytesIO()
    table.to_parquet(buffer, index=False, engine="pyarrow")
    return buffer.getvalue()


class ChunkedTable:
    """The rows of a sweep as Parquet chunks in ``DIR/chunks`` (each written whole, then renamed)."""

    def __init__(self, directory: Path, plan: SweepPlan):
        self.directory = Path(directory)
        self.plan = plan
        self.folder = self.directory / CHUNKS
        self.pending: list[dict] = []
        self.written = 0

    def parts(self) -> list[Path]:
        return sorted(self.folder.glob("part-*.parquet")) if self.folder.is_dir() else []

    def existing(self):
        """Every row written so far (an empty table when none)."""
        import pandas as pd

        parts = [pd.read_parquet(p, engine="pyarrow") for p in self.parts()]
        if not parts:
            return frame(self.plan, [])
        table = pd.concat(parts, ignore_index=True)
        return table.drop_duplicates("point", keep="last").sort_values("point", ignore_index=True)

    def clear(self) -> None:
        for part in self.parts():
            part.unlink()
        (self.directory / TABLE).unlink(missing_ok=True)

    def add(self, row: dict) -> None:
        self.pending.append(row)

    def flush(self) -> None:
        from .io.results import write_bytes_atomic

        if not self.pending:
            return
        parts = self.parts()
        number = int(parts[-1].stem.split("-")[1]) + 1 if parts else 0
        write_bytes_atomic(self.folder / f"part-{number:05d}.parquet", parquet_bytes(frame(self.plan, self.pending)))
        self.written += len(self.pending)
        self.pending = []


# ------------------------------------------------------------------------------------ the result
@dataclass(frozen=True, eq=False)
class SweepResult:
    """A finished sweep.

    Attributes
    ----------
    plan : SweepPlan
    table : pandas.DataFrame
        One row per point, in point order (see the module docstring for the columns).
    table_path : Path
        The Parquet file of ``table``.
    run_points : tuple of int
        The points run by this call (the others came from an interrupted sweep being resumed).
    wall_time_s : float
    workers : int
        Workers of the cluster when the sweep started.
    scheduler : str
        ``local`` or the scheduler's address.
    resubmitted : int
        Points submitted again after their worker was lost.
    """

    plan: SweepPlan
    table: Any
    table_path: Path
    run_points: tuple[int, ...]
    wall_time_s: float
    workers: int
    scheduler: str
    resubmitted: int = 0
    notes: tuple[str, ...] = field(default=())

    @property
    def ran(self) -> int:
        return len(self.run_points)

    @property
    def counts(self) -> dict[str, int]:
        status = list(self.table["status"])
        return {s: status.count(s) for s in SEVERITY}

    @property
    def exit_code(self) -> int:
        return max((SEVERITY[s] for s in set(self.table["status"])), default=EXIT_OK)

    @property
    def failed(self):
        """The rows of the points that did not succeed."""
        return self.table[self.table["status"] != "ok"]

    def to_dict(self) -> dict:
        def clean(value):
            return None if isinstance(value, float) and not math.isfinite(value) else value

        return {"case": self.plan.case.name, "kind": self.plan.kind, "points": len(self.plan.points),
                "failed": int((self.table["status"] != "ok").sum()), "table": str(self.table_path),
                "counts": self.counts, "exit_code": self.exit_code, "ran": self.ran, "resubmitted": self.resubmitted,
                "wall_time_s": self.wall_time_s, "workers": self.workers, "scheduler": self.scheduler,
                "analyses": list(self.plan.analyses), "outputs": dict(self.plan.outputs),
                "parameters": [{"path": p, "unit": u} for p, u in zip(self.plan.parameters, self.plan.units)],
                "statistics": {name: _statistics(self.table, name) for name in self.plan.outputs},
                "failed_points": [{k: clean(v) for k, v in row.items()} for row in self.failed.to_dict("records")],
                "sensitivity": None if self.sensitivity is None else {
                    "method": self.plan.sensitivity.method, "samples": self.plan.sensitivity.samples,
                    "seed": self.plan.sensitivity.seed, "confidence": CONFIDENCE, "resamples": RESAMPLES,
                    "bounds": {p: list(b) for p, b in self.plan.sensitivity.bounds.items()}, "outputs": self.sensitivity},
                "notes": list(self.notes)}

    @functools.cached_property
    def sensitivity(self) -> dict | None:
        """Output name -> {"indices": path -> indices} or {"indices": None, "note": why}, for a
        sensitivity sweep (None otherwise). The estimators need every point of SALib's design: a
        point that did not succeed, or gave no value, leaves the output without indices."""
        if self.plan.sensitivity is None:
            return None
        import numpy as np

        points = np.array(self.plan.points, dtype=float).reshape(len(self.plan.points), len(self.plan.parameters))
        bad = self.table["status"] != "ok"
        out = {}
        for name in self.plan.outputs:
            values = self.table[name].to_numpy(dtype=float)
            if bad.any():
                out[name] = {"indices": None, "note": f"no indices: {int(bad.sum())} of {len(values)} point(s) did not "
                                                      "succeed, and the estimators need every point of the design"}
            elif not np.all(np.isfinite(values)):
                out[name] = {"indices": None, "note": f"no indices: {int((~np.isfinite(values)).sum())} of {len(values)} "
                                                      "point(s) gave no value, and the estimators need every point"}
            else:
                out[name] = {"indices": sensitivity_indices(self.plan.sensitivity, points, values)}
        return out

    def to_pandas(self):
        return self.table.set_index("point")

    def tables(self) -> dict:
        return {"sweep": self.to_pandas()}


def _statistics(table, name: str) -> dict:
    import numpy as np

    values = table.loc[table["status"] == "ok", name].to_numpy(dtype=float)
    values = values[np.isfinite(values)]
    if not values.size:
        return {"count": 0}
    q = np.quantile(values, [0.05, 0.25, 0.5, 0.75, 0.95])
    return {"count": int(values.size), "mean": float(values.mean()), "std": float(values.std(ddof=1)) if values.size > 1 else 0.0,
            "min": float(values.min()), "max": float(values.max()),
            "quantiles": {"5%": float(q[0]), "25%": float(q[1]), "50%": float(q[2]), "75%": float(q[3]), "95%": float(q[4])}}


# ------------------------------------------------------------------------------------ execution
def connect(scheduler: str | None, workers: int | None):
    """A Dask client: a LocalCluster of ``workers`` single-threaded processes (``local``), or the
    scheduler at ``tcp://HOST:PORT``. Returns (client, cluster or None)."""
    import logging
    import os

    from dask.distributed import Client, LocalCluster

    _quiet_dask()
    if scheduler in (None, "", "local"):
        count = workers or max(1, min(os.cpu_count() or 1, 4))
        try:
            cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True, dashboard_address=":0",
                                   silence_logs=logging.ERROR, scheduler_port=0)
        except OSError as error:
            raise SweepError(f"cannot start a local Dask cluster: {error}") from None
        _quiet_dask()
        return Client(cluster), cluster
    if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        raise SweepError(f"--scheduler {scheduler!r}: give local or an address such as tcp://HOST:8786")
    try:
        client = Client(scheduler, timeout="15s")
    except (OSError, TimeoutError) as error:
        raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {error}") from None
    if workers:
        try:
            client.wait_for_workers(workers, timeout=60)
        except (OSError, TimeoutError):
            found = len(client.scheduler_info().get("workers", {}))
            client.close()
            raise SweepError(f"the scheduler at {scheduler} has {found} worker(s) after 60 s, {workers} asked for") from None
    return client, None


def _quiet_dask() -> None:
    """Dask's INFO lines (workers starting and closing) off the progress stream: warnings stay."""
    import logging

    for name in ["distributed", *[n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]]:
        logging.getLogger(name).setLevel(logging.WARNING)
    # "worker process still alive after 4 s, killing" when a LocalCluster closes: its own cleanup
    logging.getLogger("distributed.nanny").setLevel(logging.ERROR)


def dashboard_link(client) -> str | None:
    """The scheduler's dashboard address, when it serves one (it needs bokeh)."""
    try:
        services = client.scheduler_info().get("services", {})
    except (OSError, TimeoutError):
        return None
    return client.dashboard_link if "dashboard" in services else None


def _lost(error: BaseException) -> bool:
    """Whether a task failed because its worker went away (not because the point raised:
    run_point catches everything a point raises)."""
    from distributed.scheduler import KilledWorker

    try:
        from distributed.comm.core import CommClosedError
    except ImportError:  # pragma: no cover - moved in some versions
        CommClosedError = OSError  # noqa: N806
    return isinstance(error, (KilledWorker, CommClosedError, OSError))


def run_sweep(plan: SweepPlan, output_dir: Path, *, scheduler: str | None = None, workers: int | None = None,
              resume: bool = False, retries: int = 3, chunk_rows: int | None = None, chunk_seconds: float = 5.0,
              progress: Callable[[str], None] | None = None, client=None) -> SweepResult:
    """Run the missing points of ``plan`` and write ``output_dir/sweep.parquet``.

    Parameters
    ----------
    scheduler : str, optional
        ``local`` (default: a LocalCluster of ``workers`` processes) or ``tcp://HOST:PORT``.
    resume : bool
        Keep the rows an earlier run of the same sweep wrote into ``output_dir`` and run only the
        others; without it, an earlier table there is replaced.
    retries : int
        Times a point is submitted again when its worker is lost.
    chunk_rows, chunk_seconds
        A chunk is written every ``chunk_rows`` rows (default 200) or when ``chunk_seconds`` passed
        since the last one, and whenever the sweep stops (also on an interruption): a sweep killed
        outright (SIGKILL) loses at most the points of the last ``chunk_seconds``.
    client : distributed.Client, optional
        Use this client instead of connecting (its workers must import mechsim).
    """
    from .io.results import dumps, write_bytes_atomic, write_text_atomic

    output_dir = Path(output_dir)
    table = ChunkedTable(output_dir, plan)
    meta_path = output_dir / META
    meta = {"case": plan.case.name, "digest": plan.digest, "points": len(plan.points), "kind": plan.kind,
            "parameters": list(plan.parameters), "outputs": plan.outputs}
    say = progress or (lambda message: None)
    if resume and meta_path.is_file():
        try:
            earlier = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            raise SweepError(f"{meta_path}: cannot read the sweep to resume: {error}") from None
        if earlier.get("digest") != plan.digest:
            raise SweepError(f"{output_dir} holds another sweep (of {earlier.get('case')!r}, or the case file changed "
                             "since): run without --resume to replace it")
        done = table.existing()
    else:
        if resume:
            say(f"sweep: nothing to resume in {output_dir}; running every point")
        elif table.parts() or (output_dir / TABLE).exists():
            say(f"sweep: replacing the earlier sweep in {output_dir}")
        table.clear()
        done = frame(plan, [])
    write_text_atomic(meta_path, dumps(meta))
    finished = set(int(p) for p in done["point"])
    todo = [i for i in range(len(plan.points)) if i not in finished]
    total = len(plan.points)
    chunk_rows = chunk_rows or 200
    start = time.perf_counter()
    resubmitted = 0
    counts = {s: int((done["status"] == s).sum()) for s in SEVERITY}
    rows: list[dict] = []
    own_client = client is None
    cluster = None
    worker_count = 0
    where = scheduler or "local"
    if todo:
        if own_client:
            client, cluster = connect(scheduler, workers)
        try:
            worker_count = len(client.scheduler_info().get("workers", {}))
            link = dashboard_link(client)
            say(f"sweep: {plan.case.name}: {len(todo)} of {total} point(s) to run on {worker_count} worker(s) "
                f"({where}){f', dashboard {link}' if link else ''}")
            try:
                rows, resubmitted = _execute(client, plan, todo, table, counts, start, chunk_rows, chunk_seconds, retries,
                                             say, len(finished))
            except CaseError:  # an output path that leads nowhere: the sweep is wrong, nothing of it is kept
                table.pending = []
                table.clear()
                meta_path.unlink(missing_ok=True)
                raise
        finally:
            table.flush()  # an interrupted sweep keeps every finished point
            if own_client:
                client.close()
                if cluster is not None:
                    cluster.close()
    else:
        say(f"sweep: {plan.case.name}: all {total} points are in {output_dir} already")
    full = table.existing()
    missing = sorted(set(range(total)) - set(int(p) for p in full["point"]))
    if missing:  # cannot happen: every submitted point gives a row, lost ones a crashed row
        raise MechsimError(f"sweep: {len(missing)} point(s) have no row (first: {missing[:5]}); this is a bug")
    write_bytes_atomic(output_dir / TABLE, parquet_bytes(full))
    notes = ()
    if resubmitted:
        notes = (f"{resubmitted} point submission(s) repeated after a worker was lost",)
    return SweepResult(plan, full, output_dir / TABLE, tuple(sorted(r["point"] for r in rows)), time.perf_counter() - start, worker_count, where,
                       resubmitted, notes)


def _execute(client, plan: SweepPlan, todo: list[int], table: ChunkedTable, counts: dict, start: float, chunk_rows: int,
             chunk_seconds: float, retries: int, say, already: int) -> tuple[list[dict], int]:
    from dask.distributed import as_completed

    import pickle

    session = uuid.uuid4().hex[:8]
    attempts: dict[int, int] = {}
    case = pickle.dumps(plan.case, protocol=pickle.HIGHEST_PROTOCOL)

    def submit(index: int):
        attempts[index] = attempts.get(index, 0) + 1
        return client.submit(run_pickled, case, plan.parameters, plan.analyses, plan.outputs, index, plan.points[index],
                             key=f"mechsim-sweep-{session}-{index}-{attempts[index]}", retries=0)

    futures = {}
    for index in todo:
        futures[submit(index)] = index
    # results come with the futures (fetched by the client's event loop, not one round trip each)
    queue = as_completed(list(futures), with_results=True, raise_errors=False)
    rows: list[dict] = []
    resubmitted = 0
    last_flush = last_say = time.perf_counter()
    total = len(plan.points)
    # Ctrl-C (SIGINT) is noted and acted on here, between two finished points: left to Python's
    # default handler, the KeyboardInterrupt can land inside the Dask client's waiting and be lost
    # (a sweep interrupted after its first point then ran to the end and exited 0)
    interrupted = []
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, lambda signum, frame: interrupted.append(signum))
    try:
        for future, outcome in queue:
            if interrupted:
                raise KeyboardInterrupt  # the pending points are cancelled below
            index = futures.pop(future)
            try:
                if future.status != "finished":  # run_point raises nothing: the task itself was lost
                    raise outcome[1] if isinstance(outcome, tuple) else outcome
                row = outcome
            except Exception as error:
                if _lost(error) and attempts[index] <= retries:
                    resubmitted += 1
                    again = submit(index)
                    futures[again] = index
                    queue.add(again)
                    say(f"sweep: point {index}: its worker was lost ({type(error).__name__}); submitted again")
                    continue
                row = {"point": index, **plan.values(index), **{n: math.nan for n in plan.outputs}, "status": "crashed",
                       "message": f"{type(error).__name__}: {error} (after {attempts[index]} attempt(s))",
                       "wall_time_s": math.nan, "_problems": []}
            finally:
                future.release()
            problems = row.pop("_problems")
            if problems:
                for other in futures:
                    other.cancel()
                raise CaseError([plan.case.problem(f"{KEY}.outputs.{name}", f"{plan.outputs[name]}: {message}")
                                 for name, message in problems])
            rows.append(row)
            table.add(row)
            counts[row["status"]] += 1
            now = time.perf_counter()
            if len(table.pending) >= chunk_rows or now - last_flush >= chunk_seconds:
                table.flush()
                last_flush = now
            if now - last_say >= 1.0 or not futures:
                last_say = now
                done = len(rows)
                eta = (now - start) / done * (len(todo) - done)
                text = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
                say(f"sweep: [{already + done}/{total}] {text}; {now - start:.1f} s, ETA {eta:.0f} s")
    except BaseException:
        for other in futures:
            other.cancel()
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    return rows, resubmitted
