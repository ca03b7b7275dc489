"""case -> system -> analyses -> results. The pipeline wires; it holds no physics.

Each analysis of a case has one runner here, ``runner(case, system, spec, earlier) -> result``
(:data:`ANALYSES`, run in that order); :func:`run_case` runs those a case declares and
:func:`write_outputs` writes them. The public functions of :mod:`mechsim.api` call the same
runners, so a command, a script and ``mechsim run`` compute the same thing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Protocol

from .case import Case
from .errors import AnalysisError, MechsimError

if TYPE_CHECKING:  # the result classes, for the annotations only (importing them pulls numpy and scipy)
    from .analysis.compare import ComparisonResult
    from .analysis.frequency import FrequencyResult
    from .analysis.identify import IdentificationResult
    from .analysis.modal import ModalResult
    from .analysis.simulate import SimulationSet
    from .analysis.tune import TuneResult
    from .models.motor import TorqueSpeedCurves
    from .models.system import System
    from .reduction.base import ReductionSet


class AnalysisResult(Protocol):
    """What every analysis result offers the report and the summary."""

    def to_dict(self) -> dict: ...


@dataclass(frozen=True, eq=False)
class CaseResult:
    """Everything one case produced: the system and one result object per analysis.

    Attributes
    ----------
    case : Case
    system : System
        The model the analyses ran on (:func:`build_system`).
    results : dict of str to result
        By analysis name (``modal``, ``reduce``, ``frequency``, ``tune``, ``simulate``,
        ``torque_speed``, ``compare``, ``identify``), in the order they ran; the typed properties below give
        each one.
    wall_times : dict of str to float
        Wall-clock seconds of each analysis.
    failed : dict of str to str
        Analyses that failed (``run_case(..., keep_going=True)``), with the message.
    """

    case: Case
    system: System
    results: dict[str, AnalysisResult]
    wall_times: dict[str, float] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)

    @property
    def modal(self) -> ModalResult | None:
        return self.results.get("modal")

    @property
    def reduce(self) -> ReductionSet | None:
        return self.results.get("reduce")

    @property
    def frequency(self) -> FrequencyResult | None:
        return self.results.get("frequency")

    @property
    def tune(self) -> TuneResult | None:
        return self.results.get("tune")

    @property
    def simulate(self) -> SimulationSet | None:
        return self.results.get("simulate")

    @property
    def torque_speed(self) -> TorqueSpeedCurves | None:
        return self.results.get("torque_speed")

    @property
    def compare(self) -> ComparisonResult | None:
        return self.results.get("compare")

    @property
    def identify(self) -> IdentificationResult | None:
        return self.results.get("identify")


def build_system(case: Case) -> System:
    """The System of a case (reading the matrices of a state-space or second-order model file
    through mechsim.io)."""
    from .models import build_system as build_from_spec

    if case.model.type == "state_space":
        from .errors import CaseError, DataError
        from .io.models import read_state_space

        spec = case.model
        try:
            matrices = read_state_space(case.resolve(spec.file), spec.a, spec.b, spec.c, spec.d, spec.e)
        except DataError as error:
            raise CaseError([case.problem("model.file", str(error))]) from None
        return build_from_spec(spec, matrices=matrices)
    if case.model.type == "second_order":
        from .errors import CaseError, DataError
        from .io.models import read_second_order

        spec = case.model
        try:
            matrices = read_second_order(case.resolve(spec.file), spec.mass, spec.damping, spec.stiffness, spec.input,
                                         spec.output, spec.output_velocity, spec.rayleigh)
        except DataError as error:
            raise CaseError([case.problem("model.file", str(error))]) from None
        return build_from_spec(spec, matrices=matrices)
    if case.model.type in ("multibody", "stewart"):
        from .errors import CaseError, ModelError

        try:  # tables of prescribed motions are read here; the leg drives take the actuator and control sections
            return build_from_spec(case.model, signal=lambda signal, key: load_signal(case, signal, key),
                                   actuator=case.spec.actuator, control=case.spec.control)
        except ModelError as error:
            if getattr(error, "key_problems", None):
                raise CaseError([case.problem(path, message) for path, message in error.key_problems]) from None
            raise
    if case.model.type == "rail_contact":
        from .errors import CaseError, ModelError

        try:  # profile and table files are read here
            return build_from_spec(case.model, resolve=case.resolve, contact=case.spec.contact)
        except ModelError as error:
            if getattr(error, "key_problems", None):
                raise CaseError([case.problem(path, message) for path, message in error.key_problems]) from None
            raise
    if case.model.type == "rail_vehicle":
        from .errors import CaseError, DataError

        try:
            return build_from_spec(case.model, resolve=case.resolve)
        except (DataError, ValueError) as error:
            raise CaseError([case.problem("model.contact", str(error))]) from None
    return build_from_spec(case.model)


def _modal(case: Case, system: System, spec, earlier: dict) -> ModalResult:
    from .analysis.modal import modal_analysis, modal_analysis_state_space
    from .models.linear import StateSpaceModel

    if not hasattr(system, "linearize"):  # found by the fuzzing: modal of a rail_contact case was an internal error
        from .errors import CaseError

        raise CaseError([case.problem("model.type", f"modal analysis needs a model with dynamics (lumped, state_space, "
                                                    f"second_order, multibody, stewart), not a {case.spec.model.type} model")])
    linear = system.linearize()
    if isinstance(linear, StateSpaceModel):
        return modal_analysis_state_space(linear, modes=spec.modes)
    return modal_analysis(linear, modes=spec.modes, damped=spec.damped, rigid_body_modes=system.rigid_body_modes)


def load_signal(case: Case, spec, key: str):
    """A signal of the case, reading a table's data file through mechsim.io."""
    from .case.schema import TableSignal
    from .errors import CaseError, DataError
    from .io.tables import read_table
    from .models.trajectory import from_spec

    if isinstance(spec, TableSignal):
        try:
            table = read_table(case.resolve(spec.file), spec.time, spec.value)
        except DataError as error:
            raise CaseError([case.problem(f"{key}.file", str(error))]) from None
        return from_spec(spec, table)
    return from_spec(spec)


def _actuated_plant(case: Case, system: System, motor_model: str | None = None):
    """The simulation plant of a lumped case: the drive train with its actuator (if any)."""
    from .models.motor import actuator_model
    from .models.plant import build_plant

    actuator = None
    if case.spec.actuator is not None:
        unit = system.linear.input_units[system.linear.input_names.index(case.spec.actuator.input)]
        actuator = actuator_model(case.spec.actuator, motor_model=motor_model, force_unit=unit)
    return build_plant(system, actuator, case.spec.actuator.input if case.spec.actuator else None)


def simulation_setup(case: Case, system: System, run, index: int = 0):
    """(system to simulate, controller, reference, disturbances, initial state) of one run.

    A lumped drive train is simulated as its plant with the actuator; any other model kind as the
    system itself (``initial`` then names its states)."""
    import numpy as np

    from .errors import CaseError
    from .models.plant import initial_state

    prefix = f"analyses.simulate[{index}]" if isinstance(case.analyses.simulate, tuple) else "analyses.simulate"
    reference = load_signal(case, run.reference, f"{prefix}.reference") if run.reference is not None else None
    disturbances = tuple(
        ("command" if d.command else d.input, load_signal(case, d.signal, f"{prefix}.disturbances[{i}].signal"))
        for i, d in enumerate(run.disturbances)
    )
    if case.model.type == "lumped":
        from .control.cascade import build_controller

        plant = _actuated_plant(case, system, run.motor_model)
        controller = build_controller(case.spec.control, plant) if case.spec.control is not None else None
        return plant, controller, reference, disturbances, initial_state(plant, run.initial.position, run.initial.velocity)
    names = [s.name for s in system.states]
    x0 = np.zeros(len(names))
    for what, values in (("position", run.initial.position), ("velocity", run.initial.velocity)):
        for name, value in values.items():
            if name not in names:
                raise CaseError([case.problem(f"{prefix}.initial.{what}.{name}",
                                              f"unknown state {name!r}; states: {', '.join(names)}")])
            x0[names.index(name)] = value
    return system, None, reference, disturbances, x0


def _simulate(case: Case, system: System, spec, earlier: dict, progress=None) -> SimulationSet:
    from .analysis.simulate import SimulationSet, SolverOptions, simulate
    from .case.schema import simulation_runs
    from .models.trajectory import end_time

    runs = spec if isinstance(spec, tuple) else (spec,)
    names = dict((id(run), name) for name, run in simulation_runs(case.analyses.simulate))
    results = {}
    for index, run in enumerate(runs):
        if case.model.type == "rail_vehicle":
            from .rail.vehicle import simulation_result

            target, _, _, _, x0 = simulation_setup(case, system, run, index)
            name = names.get(id(run)) or run.name or "run"
            if run.duration is None:
                raise AnalysisError("simulate: a rail vehicle run needs a duration")
            results[name] = simulation_result(system, x0, run.duration, run.solver.step or 5e-4, run.output_step, name)
            continue
        target, controller, reference, disturbances, x0 = simulation_setup(case, system, run, index)
        duration = run.duration
        if duration is None:
            duration = end_time(reference) if reference is not None else None
            if duration is None:
                raise AnalysisError("simulate: give a duration (the reference has no natural end)")
        name = names.get(id(run)) or run.name or "run"
        solver = SolverOptions(run.solver.method, run.solver.substeps, run.solver.rtol, run.solver.atol, run.solver.variable_method,
                               run.solver.alpha, run.solver.step)
        results[name] = simulate(target, controller, duration=duration, reference=reference, disturbances=disturbances,
                                 x0=x0, solver=solver, output_step=run.output_step, name=name, progress=progress)
    return SimulationSet(results)


def reduction_problem(system: System, spec) -> tuple[str, str] | None:
    """Why a reduction of ``system`` as ``spec`` asks for the impossible, as (key, sentence), or
    None. Checked before any reduction runs: an order at or above the model's is bad input, and a
    model with no stable part has nothing balanced truncation could reduce."""
    import numpy as np

    from .models.linear import SecondOrderModel

    if not hasattr(system, "linear") and not hasattr(system, "linearize"):  # a wheel/rail contact geometry (fuzzing)
        return "method", "the model has no dynamics to reduce: reduction works on lumped, state_space, second_order, multibody " \
                         "and stewart models"
    linear = getattr(system, "linear", None)
    if linear is None:  # a model kind without a linear model: the reduction says what it needs
        return None
    second_order = isinstance(linear, SecondOrderModel)
    states = 2 * linear.n_dof if second_order else linear.order
    if spec.method in ("balanced", "balanced-dc"):
        if spec.order is not None and spec.order >= states:
            return "order", (f"order {spec.order} is not below the model's {states} states, so there is nothing to reduce; "
                             f"choose an order below {states}")
        damping = None
        if second_order:
            damping = linear.damping.toarray() if hasattr(linear.damping, "toarray") else linear.damping
        if damping is not None and not np.any(damping):
            return "method", ("the model has no damping (no coupling damping, no viscous friction), so every mode is undamped: "
                              "balanced truncation keeps such marginal modes exactly, which leaves it nothing to reduce; add "
                              "damping to the model or use the modal method")
    elif spec.method == "modal" and spec.order is not None:
        modes = linear.n_dof if second_order else states
        what = "modes" if second_order else "states"
        if spec.order >= modes:
            return "order", (f"{spec.order} {what} kept of the model's {modes}: modal truncation would keep every "
                             f"{what[:-1]}; choose from 1 to {modes - 1}" if modes > 1 else
                             f"the model has a single {what[:-1]}: there is nothing for modal truncation to drop")
    elif spec.method == "lumping":
        if second_order and linear.n_dof < 2:
            return "method", "the model has a single degree of freedom: there is nothing to lump"
    return None


def _reduce(case: Case, system: System, specs, earlier: dict) -> ReductionSet:
    from .errors import CaseError
    from .reduction import reduce_system
    from .reduction.base import ReductionOrderError, ReductionSet

    problems = []
    for i, spec in enumerate(specs):
        found = reduction_problem(system, spec)
        if found is not None:
            problems.append(case.problem(f"analyses.reduce[{i}].{found[0]}", found[1]))
    if problems:
        raise CaseError(problems)
    results = []
    for i, spec in enumerate(specs):
        try:
            results.append(reduce_system(system, case.model, spec))
        except ReductionOrderError as error:  # an order the model cannot have is the case's mistake: its key
            raise CaseError([case.problem(f"analyses.reduce[{i}].order", str(error))]) from None
    return ReductionSet(tuple(results))


def control_setup(case: Case, system: System):
    """Plant and controller of a case (without simulation signals), for loop analyses."""
    from .errors import CaseError

    if case.spec.control is None or case.spec.actuator is None:
        raise CaseError([case.problem("analyses", "frequency analysis and tuning need actuator and control sections")])
    if case.model.type != "lumped":  # the Stewart platform's leg drives: coupled through the multibody model
        raise CaseError([case.problem("analyses", f"the loops of a {case.model.type} model's drives are not analysed yet "
                                                  "(frequency analysis and tuning work on lumped drive trains)")])
    from .control.cascade import build_controller

    plant = _actuated_plant(case, system)
    return plant, build_controller(case.spec.control, plant)


def _frequency(case: Case, system: System, spec, earlier: dict) -> FrequencyResult:
    from .analysis.frequency import frequency_analysis

    plant, controller = control_setup(case, system)
    return frequency_analysis(plant, controller, loops=spec.loops)


def tune_options(spec):
    import math

    from .analysis.tune import TuneOptions

    return TuneOptions(spec.method, spec.c_speed, spec.c_position, math.degrees(spec.phase_margin_speed),
                       math.degrees(spec.phase_margin_position), spec.gain_margin_db, spec.speed_overshoot,
                       tuple(spec.integral_overshoot), spec.position_overshoot, math.degrees(spec.min_phase_margin))


def _tune(case: Case, system: System, spec, earlier: dict) -> TuneResult:
    from .analysis.modal import modal_analysis
    from .analysis.tune import tune

    plant, controller = control_setup(case, system)
    modal = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, damped=False)
    return tune(plant, controller, modal, tune_options(spec))


def _torque_speed(case: Case, system: System, spec, earlier: dict) -> TorqueSpeedCurves:
    from .models.motor import torque_speed

    return torque_speed(case.spec.actuator, spec.voltages, spec.max_torque, spec.points)


def measurement_sources(spec) -> list:
    """The case's measured signals as importer sources."""
    from .io.measurements import Source

    return [Source(name, m.source, m.unit, m.scale, m.offset) for name, m in spec.signals.items()]


def read_case_measurement(case: Case, spec=None):
    """Read the measurement a case names, or another measurement section of it (``spec``); the
    importer checks plausibility and raises DataError."""
    from .io.measurements import pdo_mapping, read_measurement

    spec = spec if spec is not None else case.spec.measurement
    return read_measurement(case.resolve(spec.file), measurement_sources(spec), database=case.resolve(spec.dbc) if spec.dbc else None,
                            pdos=pdo_mapping(spec.pdo), time=spec.time, separator=spec.separator, decimal=spec.decimal,
                            allow_gaps=spec.allow_gaps, time_base=spec.base_signal, merge=spec.merge,
                            allow_truncated=spec.allow_truncated)


def acceptance_limits(case: Case) -> dict:
    from .analysis.compare import Limits, Tube

    out = {}
    for name, a in case.spec.acceptance.items():
        tube = Tube(a.tube.time, a.tube.value, a.tube.relative_value, a.tube.max_outside) if a.tube is not None else None
        out[name] = Limits(a.max_relative_error, a.max_rmse, a.max_nrmse, a.max_abs_error, a.min_fit_percent, a.min_correlation, tube)
    return out


def _compare(case: Case, system: System, spec, earlier: dict) -> ComparisonResult:
    from .analysis.compare import Preparation, compare, prepare
    from .errors import CaseError
    from .units import UnitError, format_dimension, unit_factor

    simulation = earlier.get("simulate")
    if simulation is None:
        raise AnalysisError("compare needs the simulation run: run analyses.simulate too")
    run_name = spec.run or next(iter(simulation.runs))
    run = simulation.runs[run_name]
    measurement = read_case_measurement(case)
    problems, measured, simulated = [], {}, {}
    for name, source in spec.signals.items():
        key = f"measurement.signals.{name}"
        if name not in run.signals:
            problems.append(case.problem(key, f"the simulation has no signal {name!r}; signals: {', '.join(run.signals)}"))
            continue
        unit = run.unit(name)
        try:
            simulated_dimension = unit_factor(unit)[1]
        except UnitError:
            simulated_dimension = None
        dimension = measurement.dimensions.get(name)
        if dimension is not None and source.derive != "none":
            dimension = dimension[:2] + (dimension[2] - (1 if source.derive == "velocity" else 2),) + dimension[3:]
        if dimension is not None and simulated_dimension is not None and dimension != simulated_dimension:
            problems.append(case.problem(key, f"measured in {format_dimension(dimension)} but simulated in {unit}; "
                                              "set unit (and derive) to match"))
            continue
        how = Preparation(source.filter.order if source.filter else None, source.filter.cutoff if source.filter else None, source.derive)
        measured[name] = (prepare(measurement.time, measurement.signals[name], how), unit)
        simulated[name] = (run[name], unit)
    if problems:
        raise CaseError(problems)
    trigger = (spec.trigger.signal, spec.trigger.level, spec.trigger.edge, spec.trigger.at) if spec.trigger else None
    result = compare(measurement.time, measured, run.time, simulated, run=run_name, file=spec.file, time_offset=spec.time_offset,
                     align=spec.align, align_signal=spec.align_signal, max_shift=spec.max_shift, trigger=trigger,
                     window=spec.window, grid=spec.grid, acceptance=acceptance_limits(case), min_overlap=spec.min_overlap)
    import dataclasses

    resolved = outside_case_folder(case, spec.file)
    notes = measurement.notes + ((f"measurement read from {resolved}, outside the case's folder",) if resolved else ())
    return dataclasses.replace(result, notes=notes + result.notes, resolved_file=resolved)


def outside_case_folder(case: Case, relative: str) -> str | None:
    """The resolved path of a file the case names, when it lies outside the case's folder (an
    absolute path, or ``..`` out of it): reports say where such data came from."""
    import os

    target = os.path.realpath(case.resolve(relative))
    folder = os.path.realpath(case.base_dir)
    return None if os.path.commonpath([target, folder]) == folder else target


def _identify(case: Case, system: System, spec, earlier: dict, method: str | None = None,
              friction: str | None = None) -> IdentificationResult:
    from .identification import identify

    return identify(case, spec, method=method, friction=friction)


def _kinematics(case: Case, system: System, spec, earlier: dict):
    from .analysis.kinematics import stewart_kinematics

    platform = getattr(system, "platform", None)
    if platform is None:
        raise AnalysisError("kinematics needs a Stewart platform (model type stewart)")
    return stewart_kinematics(platform, position=spec.position, orientation=spec.orientation, lengths=spec.lengths,
                              all_solutions=spec.all)


def _contact_geometry(case: Case, system, spec, earlier: dict):
    from .errors import CaseError, DataError
    from .rail.contact_case import contact_geometry

    if not hasattr(system, "from_table"):
        raise AnalysisError("contact geometry needs a wheel/rail pair (model type rail_contact)")
    try:
        return contact_geometry(system, spec, resolve=case.resolve)
    except DataError as error:  # a reference table that changed since validation
        raise CaseError([case.problem("analyses.contact_geometry", str(error))]) from None


def _critical_speed(case: Case, system: System, spec, earlier: dict):
    from .rail.stability import critical_speed_analysis

    if case.model.type != "rail_vehicle":
        raise AnalysisError("critical_speed needs a rail vehicle (model type rail_vehicle)")
    return critical_speed_analysis(system, spec)


def _curving(case: Case, system: System, spec, earlier: dict):
    import dataclasses

    from .models.rail_vehicle import contact_model
    from .rail.curving import CurvingResult, curving_run

    if case.model.type != "rail_vehicle":
        raise AnalysisError("curving needs a rail vehicle (model type rail_vehicle)")
    runs = {}
    for i, run in enumerate(spec.runs):
        vehicle = system
        if run.table is not None:
            contact = dataclasses.replace(case.model.contact, table=run.table)
            vehicle = system.at_speed(run.speed, contact=contact_model(dataclasses.replace(case.model, contact=contact),
                                                                       case.resolve))
        name = run.name or f"curve{i + 1}"
        runs[name] = curving_run(vehicle, name=name, radius=run.radius, cant=run.cant, speed=run.speed,
                                 transition=spec.transition, straight=spec.straight, step=spec.step, settle=spec.settle,
                                 record_every=max(1, round(spec.output_step / spec.step)), direction=run.direction)
    return CurvingResult(runs)


# analysis key -> runner(case, system, spec, earlier results) -> result; run in this order
ANALYSES: dict[str, Callable[..., AnalysisResult]] = {
    "contact_geometry": _contact_geometry,
    "kinematics": _kinematics,
    "critical_speed": _critical_speed,
    "curving": _curving,
    "modal": _modal,
    "reduce": _reduce,
    "frequency": _frequency,
    "tune": _tune,
    "simulate": _simulate,
    "torque_speed": _torque_speed,
    "compare": _compare,
    "identify": _identify,
}


def analysis_spec(case: Case, name: str):
    """The case's settings of one analysis (None: not declared). A measurement declares compare."""
    if name == "compare":
        return case.spec.measurement
    return getattr(case.analyses, name, None)


def run_analysis(name: str, case: Case, system: System, spec, earlier: dict | None = None, **options) -> AnalysisResult:
    """One analysis of a case with the given settings (numerical failures become AnalysisError)."""
    return run_step(name, lambda: ANALYSES[name](case, system, spec, earlier if earlier is not None else {}, **options))


def run_step(name: str, step: Callable[[], AnalysisResult]) -> AnalysisResult:
    """Run one analysis: numerical failures inside libraries become an AnalysisError saying which
    analysis failed, and their RuntimeWarnings (overflow, invalid values) do not reach the user
    as raw lines: a result built on such a warning is not trusted."""
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            return step()
    except MechsimError:
        raise
    except (ArithmeticError, ValueError, RuntimeError, MemoryError, RuntimeWarning) as exc:  # numerical failures inside libraries
        raise AnalysisError(f"{name} analysis failed: {describe_failure(exc)}") from exc


def describe_failure(exc: BaseException) -> str:
    """A numerical library's failure in words a user can act on, then the library's own words
    (labelled with the library, for a bug report)."""
    text = str(exc)
    words = None
    if isinstance(exc, MemoryError):
        words = "it needs more memory than this machine has; the model or the run is too large (check sizes and durations)"
    elif isinstance(exc, (OverflowError, FloatingPointError)) or "overflow" in text or "out of range" in text:
        words = "a number overflowed (the model's magnitudes are too far apart or too large); check its values and units"
    elif "invalid value" in text or "infs or NaNs" in text or "NaN" in text:
        words = ("the computation produced values that are not numbers (an overflow or 0/0 on the way); check the model's "
                 "values and units")
    elif "divide by zero" in text or "division by zero" in text or "singular" in text.lower():
        words = "a matrix of the model is singular (a zero mass, a free body with no stiffness where one is needed, or a zero gain)"
    elif "zero-size array" in text or "empty" in text:
        words = "a step had nothing to work on (an empty set of modes, poles or samples)"
    if words is None:
        return text
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    library = tb.tb_frame.f_globals.get("__name__", "").split(".")[0] if tb is not None else ""
    return f"{words} ({library or 'python'}: {type(exc).__name__}: {text})" if text else words


def run_case(case: Case, *, only: tuple[str, ...] | None = None, progress: Callable[[str], None] | None = None,
             keep_going: bool = False) -> CaseResult:
    """Run every analysis the case declares (or only those named in ``only``).

    With ``keep_going`` an analysis that fails (:class:`AnalysisError`) is recorded in
    ``CaseResult.failed`` and the others still run, so the results that exist are reported;
    bad input still stops everything."""
    system = build_system(case)
    results: dict[str, AnalysisResult] = {}
    wall: dict[str, float] = {}
    failed: dict[str, str] = {}
    for name in ANALYSES:
        spec = analysis_spec(case, name)
        if spec is None or (only is not None and name not in only):
            continue
        if progress:
            progress(name)
        start = time.perf_counter()
        try:
            results[name] = run_analysis(name, case, system, spec, results)
        except AnalysisError as error:
            if not keep_going:
                raise
            failed[name] = str(error)
        wall[name] = time.perf_counter() - start
    return CaseResult(case=case, system=system, results=results, wall_times=wall, failed=failed)


def summary(case_result: CaseResult) -> dict:
    """The machine-readable summary of a run (``summary.json``)."""
    from . import __version__

    case = case_result.case
    document: dict = {
        "case": case.name,
        "status": "passed",
        "mechsim_version": __version__,
        "case_file": str(case.path) if case.path else None,
        "case_digest": case.digest,
        "analyses": {},
        "wall_time_s": dict(case_result.wall_times),
    }
    for name, result in case_result.results.items():
        document["analyses"][name] = result.to_dict()
    failures = []
    comparison = case_result.compare
    if comparison is not None:
        document["comparison"] = {name: s.to_dict() for name, s in comparison.signals.items()}
        if comparison.coverage is not None:
            document["coverage"] = comparison.coverage.to_dict()
        failures += [c.message for c in comparison.failures()]
    tuning = case_result.tune
    if tuning is not None:
        failures += [f"tuning requirement not met: {f}" for f in tuning.unmet]
    contact = case_result.results.get("contact_geometry")
    if contact is not None:
        failures += contact.failures()
    document["failures"] = failures
    document["status"] = "failed" if failures else "passed"
    if case_result.failed:
        document["failed_analyses"] = dict(case_result.failed)
        document["status"] = "error"
    return document


def write_outputs(case_result: CaseResult, output_dir, *, pdf: bool = False) -> dict:
    """Write summary.json, result tables, report.html (and report.pdf) into ``output_dir``, all
    or nothing: the folder is staged beside the target and renamed into place."""
    from pathlib import Path

    from .io.results import csv_text, dumps, staged_directory
    from .report.render import build_figures, render_html, render_pdf

    document = summary(case_result)
    figures = build_figures(case_result)
    html = render_html(case_result, figures)
    document["report"] = {"html": "report.html", "pdf": "report.pdf" if pdf else None}
    pdf_bytes = render_pdf(html) if pdf else None
    with staged_directory(Path(output_dir)) as staging:
        (staging / "summary.json").write_text(dumps(document), encoding="utf-8")
        for name, result in case_result.results.items():
            tables = result.tables() if hasattr(result, "tables") else {name: result.to_pandas()}
            for table_name, table in tables.items():
                (staging / f"{table_name}.csv").write_text(csv_text(table), encoding="utf-8")
        (staging / "report.html").write_text(html, encoding="utf-8")
        if pdf_bytes is not None:
            (staging / "report.pdf").write_bytes(pdf_bytes)
    return document
