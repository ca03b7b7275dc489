"""Time-domain simulation of a system with its (sampled or continuous) controller.

``simulate(system, controller, ...)`` returns a :class:`SimulationResult` with named, unit-bearing
signals. The solvers (:mod:`mechsim.solvers`) consume the System protocol:

* a sampled controller on a piecewise-affine plant runs in the compiled sampled-data loop
  (:mod:`mechsim.solvers.sampled`: exact zero-order-hold propagation with located events, or RK4
  when the plant has smooth non-linear elements);
* a continuous controller, an open-loop run, ``solver.method: variable``, or a system that is not
  piecewise affine: the reference solver (:mod:`mechsim.solvers.reference`, SciPy's variable-step
  integrators restarted at every mode event).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError, ModelError
from ..models.trajectory import Constant



def signals_frame(time: np.ndarray, signals):
    """Named signals as a DataFrame: one column ``"name [unit]"`` per signal (objects with
    ``name``, ``unit`` and ``values``), indexed by ``"time [s]"``."""
    import pandas as pd

    data = {"time [s]": time}
    for signal in signals:
        data[f"{signal.name} [{signal.unit}]"] = signal.values
    return pd.DataFrame(data).set_index("time [s]")

@dataclass(frozen=True, eq=False)
class Signal:
    """One named signal: SI ``unit``, ``values`` on the result's time base, what it is."""

    name: str
    unit: str
    values: np.ndarray
    description: str = ""

    @property
    def rms(self) -> float:
        """Root mean square of the recorded samples [unit]."""
        return float(np.sqrt(np.mean(np.square(self.values)))) if self.values.size else math.nan

    @property
    def peak(self) -> float:
        """Largest magnitude of the recorded samples [unit]."""
        return float(np.max(np.abs(self.values))) if self.values.size else math.nan


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Named signals on a common time base (python-control ``TimeResponseData`` in spirit).

    ``result["x:load"]`` is an array; ``result.signals`` keeps units and descriptions;
    ``to_pandas()`` gives one column ``"name [unit]"`` per signal.

    Attributes
    ----------
    name : str
        The run's name.
    time : ndarray
        Instants of the records [s].
    signals : dict of str to Signal
    simulated_time_s, wall_time_s : float
        Simulated span [s]; wall-clock time of setup and integration [s] (without loading the
        compiled code, ``jit_time_s``, and without naming the signals, ``postprocessing_time_s``).
    steps, events : int
        Samples (or right-hand-side evaluations of a variable-step solver); mode events.
    method : str
        The solver, in words.
    sample_time : float or None
        The controller's base period [s] (None: continuous).
    substeps : int or None
        RK4 sub-steps per sample (None: not RK4).
    notes : tuple of str
    integration_time_s : float
        The part of ``wall_time_s`` spent integrating [s].
    modes_built : int
        Element modes whose exact hold maps this run built (the others were cached on the plant).
    """

    name: str
    time: np.ndarray
    signals: dict[str, Signal]
    simulated_time_s: float
    wall_time_s: float
    steps: int
    events: int
    method: str
    sample_time: float | None
    substeps: int | None
    notes: tuple[str, ...] = field(default=())
    jit_time_s: float = 0.0
    postprocessing_time_s: float = 0.0
    integration_time_s: float = 0.0
    modes_built: int = 0

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name].values
        except KeyError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.signals)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    @property
    def real_time_factor(self) -> float:
        return self.simulated_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def unit(self, name: str) -> str:
        return self.signals[name].unit

    def to_pandas(self):
        """One column ``"name [unit]"`` per signal, indexed by ``"time [s]"``."""
        return signals_frame(self.time, self.signals.values())

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "signals": [{"name": s.name, "unit": s.unit, "description": s.description} for s in self.signals.values()],
            "simulated_time_s": self.simulated_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "jit_time_s": self.jit_time_s,
            "postprocessing_time_s": self.postprocessing_time_s,
            "integration_time_s": self.integration_time_s,
            "modes_built": self.modes_built,
            "steps": self.steps,
            "events": self.events,
            "method": self.method,
            "sample_time_s": self.sample_time,
            "substeps": self.substeps,
            "final": {s.name: float(s.values[-1]) for s in self.signals.values() if s.values.size},
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class SolverOptions:
    """``method``: auto | zoh | rk4 | variable (the reference solver); ``substeps`` of RK4;
    tolerances and SciPy method of the variable-step solver."""

    method: str = "auto"
    substeps: int | None = None
    rtol: float = 1e-8
    atol: float = 1e-12
    variable_method: str = "LSODA"
    alpha: float = -0.1  # HHT-alpha of a system with its own integrator (multibody)
    step: float | None = None  # its fixed step [s]


def signals_on_ticks(h: float, count: int, reference, disturbances, input_names: tuple[str, ...]):
    """Reference (count, 3: value, rate, acceleration), disturbance inputs (count, n_d) and command
    offset (count,) at t_k = k h."""
    t = np.arange(count) * h
    ref = np.column_stack(reference.sample(t))
    dist = np.zeros((count, len(input_names)))
    offset = np.zeros(count)
    for target, signal in disturbances:
        values = signal.sample(t)[0]
        if target == "command":
            offset += values
        else:
            if target not in input_names:
                raise ModelError(f"disturbance input {target!r} is not a free model input; free inputs: {', '.join(input_names) or 'none'}")
            dist[:, input_names.index(target)] += values
    return ref, dist, offset


def simulate(
    system,
    controller=None,
    *,
    duration: float,
    reference=None,
    disturbances: tuple = (),
    x0: np.ndarray | None = None,
    solver: SolverOptions = SolverOptions(),
    output_step: float | None = None,
    name: str = "run",
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate ``duration`` seconds.

    Parameters
    ----------
    system : System
        A :class:`~mechsim.models.plant.Plant` (:func:`mechsim.models.plant.build_plant`) or any
        system of the :class:`~mechsim.models.system.System` protocol.
    controller : CascadeController or None
        Sampled (``sample_time`` set), continuous, or None for an open-loop run in which the
        reference drives the first input (the actuator command).
    reference : signal, optional
        Set-point of the outermost loop (see :mod:`mechsim.models.trajectory`).
    disturbances : tuple of (target, signal)
        ``target`` is a free input name, or ``"command"`` for an offset added to the command.
    x0 : ndarray, optional
        Initial state (default: at rest at zero).
    solver : SolverOptions
    output_step : float, optional
        Recording interval [s]; a multiple of the controller period (default: every sample).
    progress : callable, optional
        Called with the fraction done, only for runs expected to take more than about 2 s.

    Returns
    -------
    SimulationResult
    """
    if duration <= 0:
        raise AnalysisError("simulation duration must be positive")
    reference = reference if reference is not None else Constant(0.0)
    order = len(system.states)
    x0 = np.zeros(order) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (order,):
        raise AnalysisError(f"initial state must have {order} entries")
    sampled = controller is not None and not controller.continuous
    method = solver.method
    affine = hasattr(system, "affine")
    input_names = tuple(s.name for s in system.inputs[1:])
    jit_seconds = _load_compiled(sampled or method in ("zoh", "rk4"))
    start = time.perf_counter()
    if hasattr(system, "integrate"):  # a system with its own integrator (a multibody DAE)
        run = system.integrate(controller, duration=duration, reference=reference, disturbances=disturbances, x0=x0,
                               solver=solver, output_step=output_step, name=name, progress=progress)
        sample_time = controller.base_period if sampled else getattr(system, "sample_time", None)
    elif method in ("zoh", "rk4") and not affine:
        raise AnalysisError(f"method {method!r} needs a piecewise-affine plant; use 'variable' (the reference solver)")
    elif sampled or method in ("zoh", "rk4"):
        h = controller.base_period if sampled else output_step
        if h is None:
            raise AnalysisError(f"method {method!r} without a sampled controller needs output_step (the hold period)")
        n_total = int(round(duration / h))
        if n_total < 1:
            raise AnalysisError(f"duration {duration:g} s is shorter than one sample ({h:g} s)")
        record_every = 1 if (output_step is None or not sampled) else max(1, int(round(output_step / h)))
        _check_memory(name, duration, h, n_total, record_every, order, len(input_names))
        ref, dist, offset = signals_on_ticks(h, n_total + 1, reference, disturbances, input_names)
        if method == "variable" or not affine:
            from ..control.limits import limits_record
            from ..solvers.reference import run_sampled_reference

            run = run_sampled_reference(system, controller, h=h, n_total=n_total, reference=ref, disturbance=dist,
                                        offset=offset, x0=x0, limits=limits_record(getattr(system, "actuator", None)),
                                        rows=_rows(controller, order), speed_row=_speed_row(system, order), rtol=solver.rtol,
                                        atol=solver.atol, method=solver.variable_method, record_every=record_every, name=name)
        else:
            from ..solvers.sampled import run_sampled

            run = run_sampled(system, controller, h=h, n_total=n_total, reference=ref, disturbance=dist, offset=offset, x0=x0,
                              method=method, substeps=solver.substeps, record_every=record_every, name=name, progress=progress)
        sample_time = h
    else:
        from ..control.limits import limits_record
        from ..solvers.reference import run_continuous

        run = run_continuous(system, controller, duration=duration, reference=reference, disturbances=disturbances, x0=x0,
                             limits=limits_record(getattr(system, "actuator", None)), rows=_rows(controller, order),
                             speed_row=_speed_row(system, order), input_names=input_names, rtol=solver.rtol, atol=solver.atol,
                             method=solver.variable_method, output_step=output_step, name=name)
        sample_time = None
    integrated = time.perf_counter()
    _check_finite(system, run, name)
    signals: dict[str, Signal] = {}
    for key, unit, values, description in system.signals(run.time, run.x, run.w, run.modes):
        signals[key] = Signal(key, unit, np.asarray(values, dtype=float), description)
    if controller is not None:
        units = {s.name: s.unit for s in system.outputs}
        command_unit = system.inputs[0].unit
        for key, unit, values, description in controller.signals(run.internals, run.reference, units, command_unit):
            signals[key] = Signal(key, unit, np.asarray(values, dtype=float), description)
    elif not hasattr(system, "integrate"):  # a system with its own integrator names its own signals
        signals["reference"] = Signal("reference", "", np.asarray(run.reference[:, 0], dtype=float), "open-loop command signal")
    return SimulationResult(name=name, time=np.asarray(run.time, float), signals=signals, simulated_time_s=float(duration),
                            wall_time_s=integrated - start, steps=int(run.steps), events=int(run.events), method=run.method,
                            sample_time=sample_time, substeps=run.substeps, notes=tuple(run.notes),
                            jit_time_s=jit_seconds, postprocessing_time_s=time.perf_counter() - integrated,
                            integration_time_s=run.integration_seconds, modes_built=run.modes_built)


def _check_finite(system, run, name: str) -> None:
    """A run whose states became NaN or infinite is an analysis failure at the first such sample,
    never a result: found by the fuzzing, a Stewart platform whose base joints nearly coincide
    ran on in HHT with NaN from t = 3.71 s to the end, exit 0, and its report drew NaN axes."""
    states = np.asarray(run.x, dtype=float)
    if states.size == 0 or np.isfinite(states).all():
        return
    row, column = np.argwhere(~np.isfinite(states.reshape(states.shape[0], -1)))[0]
    names = [getattr(s, "name", str(s)) for s in getattr(system, "states", ())]
    which = names[column] if states.ndim == 2 and column < len(names) else f"state {column}"
    raise AnalysisError(f"{name}: the solution is not finite from t = {float(run.time[row]):.6g} s on ({which} = "
                        f"{states.reshape(states.shape[0], -1)[row, column]}; {run.method}): the model left what the "
                        "solver can follow (a singular configuration, a diverging step); check the model's values and units")


def available_memory() -> int | None:
    """Bytes of memory the system can give this process now (Linux MemAvailable), or None."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os

        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _check_memory(name: str, duration: float, h: float, n_total: int, record_every: int, states: int, inputs: int) -> None:
    """Refuse, before allocating, a run whose samples do not fit in the memory available: the
    inputs on every tick (reference, disturbances, command offset), the records and the named
    signals made from them (about three copies of the records), in float64."""
    ticks = (n_total + 1) * (5 + inputs)
    records = (n_total // record_every + 1) * (3 * (2 * states + inputs + 1) + 24)
    need = 8 * (ticks + records)
    free = available_memory()
    if free is not None and need > free:
        raise AnalysisError(f"simulate {name}: {duration:g} s in steps of {h:g} s is {n_total:.3g} samples, about "
                            f"{need / 1e9:.3g} GB of signals, more than the {free / 1e9:.3g} GB of memory available; "
                            "shorten duration, or record less often with output_step")


def _load_compiled(sampled: bool) -> float:
    """Load the compiled code a path calls, before the clock starts (seconds spent)."""
    if not sampled:
        return 0.0
    from ..solvers.sampled import ensure_loaded

    return ensure_loaded()


def _rows(controller, order: int) -> np.ndarray:
    return controller.rows if controller is not None else np.zeros((3, order))


def _speed_row(system, order: int) -> np.ndarray:
    row = getattr(system, "speed_row", None)
    return row if row is not None else np.zeros(order)


@dataclass(frozen=True, eq=False)
class SimulationSet:
    """The runs of a case's ``simulate`` analysis, by name."""

    runs: dict[str, SimulationResult]

    def to_dict(self) -> dict:
        return {name: run.to_dict() for name, run in self.runs.items()}

    def tables(self) -> dict:
        return {f"simulate_{name}": run.to_pandas() for name, run in self.runs.items()}
