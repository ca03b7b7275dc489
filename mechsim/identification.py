"""The case side of ``mechsim identify``: unknowns as case paths, the measured records, and the
model evaluations that the estimators of :mod:`mechsim.analysis.identify` call.

The unknowns are values of the case (``analyses.identify.parameters``, each a path of
:mod:`mechsim.case.paths`); every model evaluation substitutes a parameter vector into the case
(:func:`substituted`, validated like a loaded case) and builds what the method needs from it --
the drive train's inverse dynamic model (IDIM-LS), the simulation of the experiment's run
(output error), the linear model's frequency response (FRF). So every kind of value a case
holds can be identified the same way, and what is identified is exactly what a written-back case
(``mechsim identify -o``) computes.

A record is a measurement section (the case's ``measurement``, or
``analyses.identify.validation.measurement``) with the simulation run of that experiment
(its ``run``): the run's disturbances are the known inputs of the inverse model, and output error
simulates it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .analysis.identify import (EstimatedParameter, FitRecord, IdentificationResult, check_identifiable, correlation_note, decimate,
                                decimation_kept, derivatives, estimate_frf, frf_weights, inverse_dynamics,
                                linear_least_squares, model_frf, nonlinear_least_squares, residual_correlation, resonances)
from .case import Case
from .errors import AnalysisError, CaseError

IDENTIFY = "analyses.identify"


@dataclass(frozen=True)
class Unknown:
    """One unknown: where it is in the case and where the estimation may take it.

    ``initial``, ``lower``, ``upper`` in SI (``unit``); ``canonical`` and ``tied`` are index-form
    paths (the keys of ``Case.locations``)."""

    path: str
    canonical: str
    tied: tuple[str, ...]
    initial: float
    lower: float
    upper: float
    unit: str
    key: str  # where it is declared: analyses.identify.parameters[i]


@dataclass(frozen=True, eq=False)
class Record:
    """A measurement read for the identification, with its experiment's simulation run."""

    name: str  # estimation | validation
    key: str  # the measurement section's case path
    spec: Any  # MeasurementSpec
    measurement: Any  # mechsim.io.measurements.Measurement
    run_name: str


# ----------------------------------------------------------------------------- unknowns
def unknowns(case: Case, spec) -> tuple[Unknown, ...]:
    """The unknowns of ``analyses.identify`` with their start values and bounds (case values and
    the keys' own limits where the section gives none)."""
    from .case.paths import PathError, get_value, resolve, unit_of

    out = []
    problems = []
    for i, p in enumerate(spec.parameters):
        key = f"{IDENTIFY}.parameters[{i}]"
        try:
            where = resolve(case.spec, p.path)
            tied = tuple(resolve(case.spec, t).canonical for t in p.tied)
        except PathError as error:
            problems.append(case.problem(f"{key}.path", str(error)))
            continue
        value = get_value(case, p.path)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(case.problem(f"{key}.path", f"{p.path} is {value!r}, not a number to estimate"))
            continue
        meta = where.metadata
        lower, upper = (p.bounds if p.bounds is not None else
                        (meta.get("minimum") if meta.get("minimum") is not None else -math.inf,
                         meta.get("maximum") if meta.get("maximum") is not None else math.inf))
        initial = float(p.initial) if p.initial is not None else float(value)
        out.append(Unknown(p.path, where.canonical, tied, initial, float(lower), float(upper), unit_of(case.spec, p.path), key))
    if problems:
        raise CaseError(problems)
    return tuple(out)


def substituted(case: Case, unknown: tuple[Unknown, ...], theta) -> Case:
    """The case with ``theta`` [SI] at every unknown's path (and its tied paths)."""
    from .case.paths import set_values

    values = {}
    for u, value in zip(unknown, theta):
        for path in (u.canonical,) + u.tied:
            values[path] = float(value)
    return set_values(case, values)


# ----------------------------------------------------------------------------- records
def records(case: Case, spec) -> tuple[Record, Record | None]:
    """The estimation record (the case's measurement) and the validation record, read."""
    from .case.schema import simulation_runs
    from .errors import DataError
    from .pipeline import read_case_measurement

    out = []
    for name, key, section in (("estimation", "measurement", case.spec.measurement),
                               ("validation", f"{IDENTIFY}.validation.measurement",
                                spec.validation.measurement if spec.validation is not None else None)):
        if section is None:
            out.append(None)
            continue
        try:
            measurement = read_case_measurement(case, section)
        except DataError as error:
            raise CaseError([case.problem(f"{key}.file", str(error))]) from None
        runs = [n for n, _ in simulation_runs(case.analyses.simulate)]
        run_name = section.run or (runs[0] if runs else "")
        out.append(Record(name, key, section, measurement, run_name))
    if out[0] is None:
        raise CaseError([case.problem(IDENTIFY, "identification needs the measured data: add a measurement section")])
    return out[0], out[1]


def _run(case: Case, record: Record):
    """(run spec, index, prefix) of a record's simulation run in a (substituted) case."""
    from .case.schema import simulation_runs

    runs = simulation_runs(case.analyses.simulate)
    for index, (name, run) in enumerate(runs):
        if name == record.run_name:
            listed = isinstance(case.analyses.simulate, tuple)
            return run, index, f"analyses.simulate[{index}]" if listed else "analyses.simulate"
    raise CaseError([case.problem(f"{record.key}.run", f"no simulation run {record.run_name!r} for this record; "
                                  f"runs: {', '.join(n for n, _ in runs) or 'none (add analyses.simulate)'}")])


def _signal_names(case: Case, spec, record: Record, method: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(position signals, force signals) an IDIM-LS record uses, or (compared, ()) for output error."""
    model = case.model
    positions = [y.name for y in model.outputs if y.position_of is not None]
    inputs = [u.name for u in model.inputs]
    measured = list(record.spec.signals)
    if spec.signals is not None:
        chosen = list(spec.signals)
        missing = [s for s in chosen if s not in measured]
        if missing:
            raise CaseError([case.problem(f"{IDENTIFY}.signals", f"{', '.join(missing)} not in {record.key}.signals "
                                          f"({', '.join(measured)})")])
    else:
        chosen = ([s for s in measured if (s in positions and record.spec.signals[s].derive == "none") or s in inputs]
                  if method == "idim-ls" else [s for s in measured if s in inputs])
    if method != "idim-ls":
        if not chosen:
            raise CaseError([case.problem(f"{IDENTIFY}.signals", "output error compares measured signals with the simulation: "
                                          "name them (default: the measured model inputs, of which there are none)")])
        return tuple(chosen), ()
    pos, force = [], []
    for name in chosen:
        if name in positions and record.spec.signals[name].derive == "none":
            pos.append(name)
        elif name in inputs:
            force.append(name)
        else:
            raise CaseError([case.problem(f"{IDENTIFY}.signals", f"{name!r} is neither a measured position output nor a model "
                                          "input: IDIM-LS uses positions (it differentiates them) and forces")])
    return tuple(pos), tuple(force)


# ----------------------------------------------------------------------------- IDIM-LS
@dataclass(frozen=True, eq=False)
class InverseModelData:
    """A record prepared for the inverse model: samples of q, q', q'' of every degree of freedom
    and the measured input forces (after filtering, differentiation and the dropped edges)."""

    record: Record
    time: np.ndarray  # s, on the simulation time base (measured time + time_offset)
    q: np.ndarray  # (samples, dof) [m or rad]
    v: np.ndarray
    a: np.ndarray
    measured_inputs: dict  # model input name -> (samples,) [N or N*m]
    decimate: int
    convention: str = "scipy"  # of the filters' edges and the decimation (IdentifyProcessingSpec.convention)


def inverse_model_data(case: Case, spec, record: Record, system) -> InverseModelData:
    """Positions of every degree of freedom from the measured position outputs, filtered and
    differentiated; the measured forces named as model inputs."""
    from .units import UnitError, format_dimension, unit_factor

    positions, forces = _signal_names(case, spec, record, "idim-ls")
    linear = system.linear
    measurement = record.measurement
    problems = []
    for name in positions + forces:
        dimension = measurement.dimensions.get(name)
        if name in positions:
            unit = linear.output_units[linear.output_names.index(name)]
        else:
            unit = linear.input_units[linear.input_names.index(name)]
        try:
            wanted = unit_factor(unit)[1]
        except UnitError:
            continue
        if dimension is not None and dimension != wanted:
            problems.append(case.problem(f"{record.key}.signals.{name}", f"measured in {format_dimension(dimension)}, "
                                         f"but the model's {name} is in {unit}; set unit (or scale) to match"))
    if problems:
        raise CaseError(problems)
    if not positions:
        raise CaseError([case.problem(f"{IDENTIFY}.signals", "IDIM-LS needs measured positions (signals named as position outputs)")])
    rows = np.array([linear.output_position[linear.output_names.index(name)] for name in positions])
    if np.linalg.matrix_rank(rows) < linear.n_dof:
        raise CaseError([case.problem(f"{IDENTIFY}.method", f"IDIM-LS needs the positions of all {linear.n_dof} degrees of freedom "
                                      f"({', '.join(linear.dof_names)}); the measured {', '.join(positions)} give "
                                      f"{np.linalg.matrix_rank(rows)}: measure more positions, or use output-error or frf")])
    actuator = case.spec.actuator
    if actuator is not None and actuator.input not in forces:
        raise CaseError([case.problem(f"{IDENTIFY}.signals", f"IDIM-LS needs the measured force of the actuator input "
                                      f"{actuator.input!r} (a measurement signal of that name)")])
    time = measurement.time + record.spec.time_offset
    measured = np.column_stack([measurement.signals[name] for name in positions])
    q_measured = np.linalg.lstsq(rows, measured.T, rcond=None)[0].T
    processing = spec.processing
    try:
        q, v, a = derivatives(time, q_measured, processing.filter.order if processing.filter else None,
                              processing.filter.cutoff if processing.filter else None, convention=processing.convention,
                              time_base=processing.time_base)
    except AnalysisError as error:
        raise CaseError([case.problem(f"{IDENTIFY}.processing", f"{record.key}: {error}")]) from None
    stop = time.size - processing.skip_end
    keep = slice(processing.skip_start, stop)
    if stop - processing.skip_start < 10 * max(processing.decimate, 1) + len(spec.parameters):
        raise CaseError([case.problem(f"{IDENTIFY}.processing", f"{record.key}: {time.size} samples, too few after dropping "
                                      f"{processing.skip_start} + {processing.skip_end} and decimating by {processing.decimate}")])
    return InverseModelData(record, time[keep], q[keep], v[keep], a[keep],
                            {name: measurement.signals[name][keep] for name in forces}, processing.decimate,
                            processing.convention)



def _inputs(case: Case, system, data: InverseModelData) -> np.ndarray:
    """Every model input at the record's samples: the measured ones, and the run's disturbances
    (on inputs that are not measured; command disturbances act before the measured force)."""
    from .pipeline import load_signal

    linear = system.linear
    out = np.zeros((data.time.size, len(linear.input_names)))
    for name, values in data.measured_inputs.items():
        out[:, linear.input_names.index(name)] = values
    run, _, prefix = _run(case, data.record)
    for j, d in enumerate(run.disturbances):
        if d.input is None or d.input in data.measured_inputs:
            continue
        signal = load_signal(case, d.signal, f"{prefix}.disturbances[{j}].signal")
        out[:, linear.input_names.index(d.input)] += signal.sample(data.time)[0]
    return out


def idm_residual(case: Case, data: InverseModelData) -> np.ndarray:
    """The inverse model's residual (samples, dof) of a (substituted) case on a record [N or N*m]."""
    from .models.plant import build_plant
    from .pipeline import build_system

    system = build_system(case)
    return inverse_dynamics(build_plant(system, None, None), data.q, data.v, data.a, _inputs(case, system, data))


def _step(u: Unknown) -> float:
    h = 0.25 * abs(u.initial) if u.initial != 0 else 0.25
    return -h if u.initial + 2 * h > u.upper else h


def observation(case: Case, unknown: tuple[Unknown, ...], data: InverseModelData, *, check_linear: bool = True):
    """``(W, r0)``: the inverse model's residual is ``r(theta) = r0 + W (theta - theta0)`` with
    ``W`` (samples, dof, p), exact because the model is linear in these parameters; each column is
    the difference of two evaluations, and ``check_linear`` makes a third one to prove linearity."""
    theta0 = np.array([u.initial for u in unknown])
    r0 = idm_residual(substituted(case, unknown, theta0), data)
    w = np.empty(r0.shape + (len(unknown),))
    for j, u in enumerate(unknown):
        h = _step(u)
        theta = theta0.copy()
        theta[j] += h
        column = (idm_residual(substituted(case, unknown, theta), data) - r0) / h
        if check_linear:
            theta[j] += h
            twice = idm_residual(substituted(case, unknown, theta), data) - r0
            scale = float(np.max(np.abs(twice))) or 1.0
            if float(np.max(np.abs(twice - 2 * h * column))) > 1e-8 * scale:
                raise CaseError([case.problem(f"{u.key}.path", f"the inverse dynamic model is not linear in {u.path}: IDIM-LS "
                                              "cannot estimate it (use method output-error)")])
        w[..., j] = column
    return w, r0


def _friction_direction(case: Case, system, canonical: str) -> np.ndarray | None:
    """The relative-velocity row of the friction a path ``model.friction[i].viscous|coulomb`` names."""
    import re

    match = re.fullmatch(r"model\.friction\[(\d+)\]\.(viscous|coulomb)", canonical)
    if match is None:
        return None
    f = case.model.friction[int(match.group(1))]
    topology = system.topology
    pair = (f.body, "ground") if f.body is not None else f.between
    return topology.body_vector(pair[0]) - topology.body_vector(pair[1])


def _split_asymmetric(case: Case, system, unknown, w: np.ndarray, data: InverseModelData):
    """Columns of friction coefficients split into positive- and negative-velocity ones (EMPS paper
    eq. 12); returns (W, names, initial values, bounds, units, writable flags)."""
    columns, names, initial, lower, upper, units, writable = [], [], [], [], [], [], []
    for j, u in enumerate(unknown):
        direction = _friction_direction(case, system, u.canonical)
        if direction is None:
            columns.append(w[..., j])
            names.append(u.path)
            writable.append(True)
            initial.append(u.initial), lower.append(u.lower), upper.append(u.upper), units.append(u.unit)
            continue
        rate = data.v @ direction
        for sign, mask in (("+", rate > 0), ("-", rate < 0)):
            columns.append(w[..., j] * mask[:, None])
            names.append(u.path + sign)
            writable.append(False)
            initial.append(u.initial), lower.append(u.lower), upper.append(u.upper), units.append(u.unit)
    return np.stack(columns, axis=-1), tuple(names), initial, lower, upper, units, writable


def _stack(values: np.ndarray, factor: int, convention: str) -> tuple[np.ndarray, np.ndarray]:
    """(samples, dof, ...) -> decimated rows (dof * samples_d, ...) and the block label of each row."""
    reduced = decimate(values, factor, convention)
    rows = np.moveaxis(reduced, 1, 0)
    blocks = np.repeat(np.arange(rows.shape[0]), rows.shape[1])
    return rows.reshape((rows.shape[0] * rows.shape[1],) + rows.shape[2:]), blocks


@dataclass(frozen=True, eq=False)
class _Equations:
    """The stacked, decimated IDIM equations ``W theta ~ y`` of one record, degree of freedom by
    degree of freedom (``blocks``)."""

    w: np.ndarray  # (rows, p)
    y: np.ndarray  # (rows,)  W theta ~ y
    measured: np.ndarray  # (rows,) the measured generalised forces
    blocks: np.ndarray
    time: np.ndarray  # decimated time
    dof: int


def _friction_rates(system, data: InverseModelData) -> np.ndarray:
    """(samples, contacts): the sliding speed of every friction contact of the drive train (its
    friction entries and the transmissions with a loss)."""
    rows = [c.direction for c in system.coulomb if c.name.startswith("loss_")]
    spec = system.spec
    topology = system.topology
    for f in spec.friction:
        pair = (f.body, "ground") if f.body is not None else f.between
        rows.append(topology.body_vector(pair[0]) - topology.body_vector(pair[1]))
    return data.v @ np.array(rows).T if rows else np.zeros((data.v.shape[0], 0))


def _equations(case, system, unknown, data, friction: str, check_linear: bool = True, min_speed: float | None = None):
    w, r0 = observation(case, unknown, data, check_linear=check_linear)
    theta0 = np.array([u.initial for u in unknown])
    known = r0 - w @ theta0  # the part of the residual that no unknown touches
    meta = None
    if friction == "asymmetric":
        w, *meta = _split_asymmetric(case, system, unknown, w, data)
    # the columns as the inverse model gives them, before the decimation filter's rounding
    check_identifiable(w.reshape(-1, w.shape[-1]), tuple(meta[0]) if meta else tuple(u.path for u in unknown))
    linear = system.linear
    measured = data.measured_inputs
    generalised = np.zeros_like(r0)
    for name, values in measured.items():
        generalised += np.outer(values, linear.input_matrix[:, linear.input_names.index(name)])
    w_rows, blocks = _stack(w, data.decimate, data.convention)
    known_rows, _ = _stack(known, data.decimate, data.convention)
    measured_rows, _ = _stack(generalised, data.decimate, data.convention)
    time = data.time[decimation_kept(data.time.size, data.decimate, data.convention)]  # the samples decimate keeps
    equations = _Equations(w_rows, -known_rows, measured_rows, blocks, time, r0.shape[1])
    if min_speed is not None:
        rates = decimate(_friction_rates(system, data), data.decimate, data.convention)
        keep = np.all(np.abs(rates) >= min_speed, axis=1)
        if keep.sum() < 2 * w.shape[-1] + 2:
            raise AnalysisError(f"min_speed {min_speed:g}: only {int(keep.sum())} samples left where every friction contact slides faster")
        rows = np.tile(keep, r0.shape[1])
        equations = _Equations(w_rows[rows], -known_rows[rows], measured_rows[rows], blocks[rows], time[keep], r0.shape[1])
    return equations, meta


def _fit_record(name: str, record: Record, system, equations: _Equations, estimate: np.ndarray, start: np.ndarray,
                cond: float | None) -> FitRecord:
    """The measured generalised forces and the model's with the estimates, per degree of freedom."""
    linear = system.linear
    residual = equations.y - equations.w @ estimate
    estimated = equations.measured - residual
    start_residual = equations.y - equations.w @ start
    n = equations.dof
    norm = float(np.linalg.norm(equations.measured))
    shape = (n, equations.time.size)
    return FitRecord(
        name, record.measurement.file, equations.time, "time [s]", tuple(f"force on {d}" for d in linear.dof_names),
        tuple("N" if k == "linear" else "N*m" for k in linear.dof_kinds),
        equations.measured.reshape(shape).T, estimated.reshape(shape).T,
        float(np.linalg.norm(residual)) / norm, float(np.linalg.norm(residual)), cond,
        float(np.linalg.norm(start_residual)) / norm)


def idim_ls(case: Case, spec, *, estimation: Record, validation: Record | None, friction: str | None = None,
            weighting: str | None = None) -> IdentificationResult:
    """IDIM-LS on the case's records (module docstring of :mod:`mechsim.analysis.identify`)."""
    from .pipeline import build_system

    friction = friction or spec.friction
    weighting = weighting or spec.weighting
    unknown = unknowns(case, spec)
    start_case = substituted(case, unknown, [u.initial for u in unknown])
    system = build_system(start_case)
    data = inverse_model_data(case, spec, estimation, system)
    min_speed = spec.processing.min_speed
    equations, meta = _equations(case, system, unknown, data, friction, min_speed=min_speed)
    if meta is None:
        names = tuple(u.path for u in unknown)
        initial = [u.initial for u in unknown]
        lower, upper = [u.lower for u in unknown], [u.upper for u in unknown]
        units, writable = [u.unit for u in unknown], [True] * len(unknown)
    else:
        names, initial, lower, upper, units, writable = meta
    fit = linear_least_squares(equations.w, equations.y, names=names, blocks=equations.blocks, weighted=weighting == "weighted")
    start = np.array(initial, dtype=float)
    estimation_fit = _fit_record("estimation", estimation, system, equations, fit.estimate, start, fit.condition_number)
    validation_fit = None
    if validation is not None:
        vdata = inverse_model_data(case, spec, validation, system)
        vequations, _ = _equations(case, system, unknown, vdata, friction, check_linear=False, min_speed=min_speed)
        cond = float(np.linalg.cond(vequations.w))
        validation_fit = _fit_record("validation", validation, system, vequations, fit.estimate, start, cond)
    std = np.sqrt(np.diag(fit.covariance))
    parameters = tuple(EstimatedParameter(n, float(v), float(s), float(i), float(lo), float(hi), unit, ok)
                       for n, v, s, i, lo, hi, unit, ok in zip(names, fit.estimate, std, initial, lower, upper, units, writable))
    notes = _bound_notes(parameters)
    if weighting == "ordinary" and equations.dof > 1:
        spread = [float(np.std(fit.residual[equations.blocks == j])) for j in range(equations.dof)]
        if max(spread) > 1.5 * min(spread):  # the pooled standard deviation then misstates one by 20 % or more
            notes += ("the degrees of freedom's residuals differ (standard deviations "
                      + ", ".join(f"{d} {s:.3g}" for d, s in zip(system.linear.dof_names, spread))
                      + "): ordinary least squares pools them, so its standard deviations are off; use weighting: weighted",)
    rho = residual_correlation(fit.residual, equations.blocks)
    if correlation_note(rho):
        notes += (correlation_note(rho),)
    options = {"processing": dataclasses.asdict(spec.processing), "weighting": weighting, "friction": friction,
               "residual_autocorrelation": rho,
               "signals": list(data.measured_inputs) + ["positions of " + ", ".join(system.linear.dof_names)]}
    if fit.weights is not None:
        options["block_weights"] = dict(zip(system.linear.dof_names, map(float, fit.weights)))
    return IdentificationResult("idim-ls", parameters, fit.covariance, fit.condition_number, estimation_fit.relative_error,
                                estimation_fit.residual_norm, fit.sigma, int(equations.y.size), estimation_fit, validation_fit,
                                options, evaluations=2 * len(unknown) + 1, notes=notes)


def _bound_notes(parameters) -> tuple[str, ...]:
    return tuple(f"{p.path} = {p.value:.6g} {p.unit} lies outside its bounds [{p.lower:.6g}, {p.upper:.6g}]"
                 for p in parameters if not p.within_bounds)


# ----------------------------------------------------------------------------- output error
def _prepared(record: Record, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    from .analysis.compare import Preparation, prepare

    out = {}
    for name in names:
        source = record.spec.signals[name]
        how = Preparation(source.filter.order if source.filter else None, source.filter.cutoff if source.filter else None,
                          source.derive)
        out[name] = prepare(record.measurement.time, record.measurement.signals[name], how)
    return out


def simulated_record(case: Case, record: Record, names: tuple[str, ...]):
    """Simulate a record's run in a (substituted) case; the named signals on the record's samples
    that the simulation spans (as ``mechsim compare`` puts them on the measured time base):
    ``(mask of those samples, {name: values})``."""
    from .pipeline import build_system, run_analysis

    run, _, _ = _run(case, record)
    result = run_analysis("simulate", case, build_system(case), run).runs
    simulation = next(iter(result.values()))
    time = record.measurement.time + record.spec.time_offset
    start, stop = max(time[0], simulation.time[0]), min(time[-1], simulation.time[-1])
    if record.spec.window is not None:
        start, stop = max(start, record.spec.window[0]), min(stop, record.spec.window[1])
    tolerance = 1e-9 * max(1.0, abs(stop))
    keep = (time >= start - tolerance) & (time <= stop + tolerance)
    missing = [n for n in names if n not in simulation.signals]
    if missing:
        raise CaseError([case.problem(f"{record.key}.signals.{missing[0]}", f"the simulation has no signal {missing[0]!r}; "
                                      f"signals: {', '.join(simulation.signals)}")])
    return keep, {n: np.interp(time[keep], simulation.time, simulation[n]) for n in names}


def _oe_record(name: str, record: Record, names, measured, keep, simulated, start_simulated) -> FitRecord:
    time = record.measurement.time + record.spec.time_offset
    y = np.column_stack([measured[n][keep] for n in names])
    s = np.column_stack([simulated[n] for n in names])
    s0 = np.column_stack([start_simulated[n] for n in names]) if start_simulated is not None else None
    norms = np.linalg.norm(y, axis=0)
    scaled = (y - s) / norms
    relative = float(np.linalg.norm(scaled)) / math.sqrt(len(names))
    initial = float(np.linalg.norm((y - s0) / norms)) / math.sqrt(len(names)) if s0 is not None else None
    units = tuple(_unit(record, n) for n in names)
    return FitRecord(name, record.measurement.file, time[keep], "time [s]", tuple(names), units, y, s, relative,
                     float(np.linalg.norm(y - s)) if len(names) == 1 else relative, None, initial)


def _unit(record: Record, name: str) -> str:
    from .units import format_dimension

    dimension = record.measurement.dimensions.get(name)
    if dimension is None:
        return "SI"
    derive = record.spec.signals[name].derive
    if derive != "none":
        dimension = dimension[:2] + (dimension[2] - (1 if derive == "velocity" else 2),) + dimension[3:]
    return format_dimension(dimension)


def _validation_notes(validation: FitRecord, estimation: FitRecord) -> list[str]:
    """A fit that lowers the estimation record's error and raises the validation record's is said
    so: the refinement fits that record, not the system."""
    if validation.initial_relative_error is None or validation.relative_error <= validation.initial_relative_error:
        return []
    return [f"the fit lowered the estimation record's relative error ({100 * estimation.initial_relative_error:.4g} % -> "
            f"{100 * estimation.relative_error:.4g} %) but raised the validation record's ({100 * validation.initial_relative_error:.4g} % "
            f"-> {100 * validation.relative_error:.4g} %): the change of the estimates is not confirmed by the second record"]


def output_error(case: Case, spec, *, estimation: Record, validation: Record | None) -> IdentificationResult:
    """Output error (DIDIM) on the case's records: see :mod:`mechsim.analysis.identify`."""
    unknown = unknowns(case, spec)
    settings = spec.output_error
    names, _ = _signal_names(case, spec, estimation, "output-error")
    notes = []
    start = np.array([u.initial for u in unknown])
    if settings.start == "idim-ls":
        try:
            first = idim_ls(case, dataclasses.replace(spec, signals=None), estimation=estimation, validation=None,
                            friction="symmetric")
        except CaseError as error:
            raise CaseError(list(error.problems) + [case.problem(f"{IDENTIFY}.output_error.start",
                                                                 "the start from IDIM-LS failed: see above, or set start: initial")]) from None
        start = np.array([p.value for p in first.parameters])
        notes.append("started from the IDIM-LS estimates: " + ", ".join(f"{p.path} = {p.value:.6g} {p.unit}" for p in first.parameters))
    for record in (estimation, validation):
        if record is not None and (record.spec.align != "none" or record.spec.trigger is not None):
            raise CaseError([case.problem(f"{record.key}.{'trigger' if record.spec.trigger else 'align'}",
                                          "output error compares at the measurement's time_offset; align and trigger would move "
                                          "the time base with every simulation: set time_offset instead")])
    lower = np.array([u.lower for u in unknown])
    upper = np.array([u.upper for u in unknown])
    outside = (start <= lower) | (start >= upper)
    if np.any(outside):
        notes.append("start values moved inside their bounds: " + ", ".join(u.path for u, o in zip(unknown, outside) if o))
        span = upper - lower
        inset = np.where(np.isfinite(span), 1e-6 * span, 1e-6 * np.maximum(np.abs(start), 1.0))
        start = np.clip(start, lower + inset, upper - inset)
    measured = _prepared(estimation, names)
    keep0, _ = simulated_record(substituted(case, unknown, start), estimation, names)
    norms = {n: float(np.linalg.norm(measured[n][keep0])) for n in names}
    scale = 1.0 / math.sqrt(len(names))

    def residual(theta: np.ndarray) -> np.ndarray:
        keep, simulated = simulated_record(substituted(case, unknown, theta), estimation, names)
        if not np.array_equal(keep, keep0):
            raise AnalysisError("the simulated span changed with the parameters; give the run a fixed duration")
        return np.concatenate([(measured[n][keep] - simulated[n]) / norms[n] * scale for n in names])

    fit = nonlinear_least_squares(residual, start, lower, upper, names=tuple(u.path for u in unknown), step=settings.step,
                                  tolerance=settings.tolerance, max_evaluations=settings.max_evaluations)
    if not fit.converged:
        notes.append(f"the fit stopped after {fit.evaluations} simulations without meeting its tolerance ({fit.message})")
    _, simulated = simulated_record(substituted(case, unknown, fit.estimate), estimation, names)
    _, start_simulated = simulated_record(substituted(case, unknown, start), estimation, names)
    estimation_fit = _oe_record("estimation", estimation, names, measured, keep0, simulated, start_simulated)
    validation_fit = None
    if validation is not None:
        vmeasured = _prepared(validation, names)
        vkeep, vsimulated = simulated_record(substituted(case, unknown, fit.estimate), validation, names)
        _, vstart = simulated_record(substituted(case, unknown, start), validation, names)
        validation_fit = _oe_record("validation", validation, names, vmeasured, vkeep, vsimulated, vstart)
        notes.extend(_validation_notes(validation_fit, estimation_fit))
    std = np.sqrt(np.diag(fit.covariance))
    parameters = tuple(EstimatedParameter(u.path, float(v), float(s), float(i), u.lower, u.upper, u.unit)
                       for u, v, s, i in zip(unknown, fit.estimate, std, start))
    sizes = [int(keep0.sum())] * len(names)
    rho = residual_correlation(fit.residual, np.repeat(np.arange(len(names)), sizes))
    if correlation_note(rho):
        notes.append(correlation_note(rho))
    at_bound = [p.path for p in parameters if np.isclose(p.value, p.lower, rtol=1e-9) or np.isclose(p.value, p.upper, rtol=1e-9)]
    if at_bound:
        notes.append(f"{', '.join(at_bound)} ended on a bound: its standard deviation does not describe the uncertainty")
    options = {"signals": list(names), "start": settings.start, "step": settings.step, "tolerance": settings.tolerance,
               "run": estimation.run_name, "converged": fit.converged, "residual_autocorrelation": rho}
    return IdentificationResult("output-error", parameters, fit.covariance, fit.condition_number, estimation_fit.relative_error,
                                float(np.linalg.norm(fit.residual)), fit.sigma, int(fit.residual.size), estimation_fit,
                                validation_fit, options, evaluations=fit.evaluations, notes=tuple(notes))


# ----------------------------------------------------------------------------- FRF
def _frf_data(case: Case, spec, record: Record):
    settings = spec.frf
    for key in ("input", "output"):
        name = getattr(settings, key)
        if name not in record.spec.signals:
            raise CaseError([case.problem(f"{IDENTIFY}.frf.{key}", f"{name!r} is not in {record.key}.signals "
                                          f"({', '.join(record.spec.signals)})")])
    measured = _prepared(record, (settings.input, settings.output))
    time = record.measurement.time
    estimate = estimate_frf(time, measured[settings.input], measured[settings.output], segment=settings.segment,
                            overlap=settings.overlap, window=settings.window, skip=settings.skip)
    low, high = settings.band if settings.band is not None else (1.0 / estimate.segment_s, 0.4 / estimate.sample_time_s)
    f = estimate.frequency_hz
    use = (f >= low) & (f <= high) & (f > 0) & (estimate.coherence >= settings.min_coherence) & np.isfinite(estimate.response)
    if use.sum() < 2 * len(spec.parameters) + 2:
        raise AnalysisError(f"{record.key}: only {int(use.sum())} frequency bins in [{low:g}, {high:g}] Hz with a coherence of "
                            f"at least {settings.min_coherence:g}")
    return estimate, use


def frf_fit(case: Case, spec, *, estimation: Record, validation: Record | None) -> IdentificationResult:
    """Physical parameters from a measured frequency response (module docstring of
    :mod:`mechsim.analysis.identify`)."""
    from .analysis.modal import modal_analysis
    from .pipeline import build_system

    settings = spec.frf
    unknown = unknowns(case, spec)
    estimate, use = _frf_data(case, spec, estimation)
    frequency = estimate.frequency_hz[use]
    measured = estimate.response[use]
    weights = frf_weights(estimate.select(use))

    def response(theta) -> np.ndarray:
        return model_frf(build_system(substituted(case, unknown, theta)).linear, settings.input, settings.output, frequency)

    def residual(theta: np.ndarray) -> np.ndarray:
        e = weights * (response(theta) - measured)
        return np.concatenate([e.real, e.imag])

    start = np.array([u.initial for u in unknown])
    lower, upper = np.array([u.lower for u in unknown]), np.array([u.upper for u in unknown])
    fit = nonlinear_least_squares(residual, start, lower, upper, names=tuple(u.path for u in unknown), step=None,
                                  tolerance=1e-10, max_evaluations=200 * (len(unknown) + 1))
    notes = []
    if not fit.converged:
        notes.append(f"the fit stopped after {fit.evaluations} evaluations without meeting its tolerance ({fit.message})")
    rho = residual_correlation(fit.residual, np.repeat([0, 1], frequency.size))  # real parts, then imaginary, in frequency order
    if correlation_note(rho):
        notes.append(correlation_note(rho).replace("from sample to sample", "from bin to bin"))
    system = build_system(substituted(case, unknown, fit.estimate))
    fitted = model_frf(system.linear, settings.input, settings.output, frequency)
    initial = response(start)

    def record_of(name, record, f, h, g, g0, coherence) -> FitRecord:
        norm = float(np.linalg.norm(h))
        unit = f"{_unit(record, settings.output)}/{_unit(record, settings.input)}"
        return FitRecord(name, record.measurement.file, f, "frequency [Hz]", (f"{settings.output}/{settings.input}",), (unit,),
                         h[:, None], g[:, None], float(np.linalg.norm(h - g)) / norm, float(np.linalg.norm(h - g)), None,
                         float(np.linalg.norm(h - g0)) / norm, coherence)

    estimation_fit = record_of("estimation", estimation, frequency, measured, fitted, initial, estimate.coherence[use])
    validation_fit = None
    if validation is not None:
        vestimate, vuse = _frf_data(case, spec, validation)
        vf = vestimate.frequency_hz[vuse]
        vfit = model_frf(system.linear, settings.input, settings.output, vf)
        vstart = model_frf(build_system(substituted(case, unknown, start)).linear, settings.input, settings.output, vf)
        validation_fit = record_of("validation", validation, vf, vestimate.response[vuse], vfit, vstart, vestimate.coherence[vuse])
        notes.extend(_validation_notes(validation_fit, estimation_fit))
    modal = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes)
    peaks = resonances(frequency, measured)
    modes = []
    for mode in modal.modes:
        if mode.rigid_body or not frequency[0] <= mode.frequency_hz <= frequency[-1]:
            continue
        nearest = min(peaks, key=lambda p: abs(p - mode.frequency_hz)) if peaks else None
        if nearest is not None and abs(nearest - mode.frequency_hz) > 0.1 * mode.frequency_hz:
            nearest = None  # no peak of the measured response within 10 %: the mode does not show there
        modes.append({"number": mode.number, "frequency_hz": mode.frequency_hz, "damping_ratio": mode.damping_ratio,
                      "measured_hz": nearest})
    std = np.sqrt(np.diag(fit.covariance))
    parameters = tuple(EstimatedParameter(u.path, float(v), float(s), float(i), u.lower, u.upper, u.unit)
                       for u, v, s, i in zip(unknown, fit.estimate, std, start))
    options = {"input": settings.input, "output": settings.output, "segment_s": estimate.segment_s, "averages": estimate.averages,
               "window": settings.window, "overlap": settings.overlap, "band_hz": [float(frequency[0]), float(frequency[-1])],
               "bins": int(frequency.size), "measured_resonances_hz": list(peaks), "residual_autocorrelation": rho}
    return IdentificationResult("frf", parameters, fit.covariance, fit.condition_number, estimation_fit.relative_error,
                                float(np.linalg.norm(fit.residual)), fit.sigma, int(fit.residual.size), estimation_fit,
                                validation_fit, options, tuple(modes), fit.evaluations, tuple(notes))


# ----------------------------------------------------------------------------- entry
def identify(case: Case, spec, *, method: str | None = None, friction: str | None = None) -> IdentificationResult:
    """Run the identification a case's ``analyses.identify`` section describes (``method`` and
    ``friction`` override it)."""
    from .case.checks import headers_read_once

    method = method or spec.method
    if friction is not None and method != "idim-ls" and friction != "symmetric":
        raise CaseError([case.problem(f"{IDENTIFY}.friction", "asymmetric friction is an IDIM-LS option")])
    if method == "frf" and spec.frf is None:
        raise CaseError([case.problem(IDENTIFY, "method frf needs an frf section (input, output, segment)")])
    with headers_read_once():  # every substituted case is checked; its files do not change meanwhile
        estimation, validation = records(case, spec)
        if method == "idim-ls":
            return idim_ls(case, spec, estimation=estimation, validation=validation, friction=friction)
        if method == "output-error":
            return output_error(case, spec, estimation=estimation, validation=validation)
        return frf_fit(case, spec, estimation=estimation, validation=validation)


def identified_values(result: IdentificationResult, case: Case, spec) -> dict[str, float]:
    """Canonical path -> identified value, tied paths included, for writing the case back."""
    blocked = [p.path for p in result.parameters if not p.writable]
    if blocked:
        raise CaseError([case.problem(f"{IDENTIFY}.friction", f"{', '.join(blocked)}: the case's friction is symmetric, so "
                                      "asymmetric estimates cannot be written back")])
    values = {}
    for u, p in zip(unknowns(case, spec), result.parameters):
        for path in (u.canonical,) + u.tied:
            values[path] = p.value
    return values
