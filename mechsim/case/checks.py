"""Cross-field checks of a parsed case: references, unit dimensions that depend on context, physics.

The schema pass (``fields.py``) has already checked every key's type and each unit against a
fixed dimension; here we check what needs the whole model, e.g. that a stiffness written in
``N/m`` sits on a linear elongation, not a torsional one.
"""

from __future__ import annotations

from pathlib import Path

from ..io.formats import CAN_LOG_SUFFIXES, MEASUREMENT_SUFFIXES
from ..units import check_dimension
from .fields import Context
from .schema import GROUND, CaseSpec, LumpedModelSpec, simulation_runs

_LINEAR_OR_TORSIONAL = {
    "stiffness": ("linear_stiffness", "torsional_stiffness"),
    "damping": ("linear_damping", "torsional_damping"),
    "backlash": ("length", "angle"),
    "viscous": ("linear_damping", "torsional_damping"),
    "coulomb": ("force", "torque"),
}


def check_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """Record every cross-field problem of ``spec`` in ``ctx``."""
    from .registry import kind_of

    kind = kind_of(spec.model)
    if kind.check is not None:
        kind.check(spec, ctx, base_dir)
    if not kind.accepts_actuator:
        for key in ("actuator", "control"):
            if getattr(spec, key) is not None:
                ctx.error(key, f"{key} needs a model that takes an actuator (lumped); this one is {kind.tag}")
    if not kind.simulates and spec.analyses.simulate is not None:
        ctx.error("analyses.simulate", f"a {kind.tag} model is not simulated; it supports modal and reduce")
    _check_analyses(spec, ctx, base_dir)
    _check_reduce(spec, ctx)
    _check_measurement(spec, ctx, base_dir)


def check_lumped_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """The lumped drive train: topology, unit dimensions on each elongation, actuator and control."""
    _check_lumped(spec.model, ctx)
    _check_drive(spec, ctx)


def check_model_file(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """A model read from a data file: the file exists, has a type mechsim reads, and holds the
    matrices the case names with sizes that fit (names and shapes only, nothing is computed)."""
    if base_dir is None:
        return
    kind = "state-space" if spec.model.type == "state_space" else "second-order"
    target = Path(spec.model.file).expanduser()
    target = target if target.is_absolute() else base_dir / target
    if not target.is_file():
        ctx.error("model.file", f"data file not found: {target}")
    elif target.suffix.lower() not in (".mat", ".npz"):
        ctx.error("model.file", f"a {kind} model is read from .mat or .npz, not {target.suffix!r}")
    else:
        for problem in _model_file_problems(spec.model, target):
            ctx.error("model.file", problem)


def _model_file_problems(model, target: Path) -> list[str]:
    """Missing matrices and size mismatches of a model file (names and shapes only, nothing is computed)."""
    from ..io.models import check_second_order_file, check_state_space_file

    if model.type == "state_space":
        return check_state_space_file(target, model.a, model.b, model.c, model.d, model.e)
    return check_second_order_file(target, model.mass, model.damping, model.stiffness, model.input, model.output,
                                   model.output_velocity, model.rayleigh)


def _check_measurement(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    m = spec.measurement
    if m is None:
        for name in spec.acceptance:
            ctx.error(f"acceptance.{name}", "acceptance limits need a measurement section to compare with")
        return
    if spec.analyses.simulate is None:
        ctx.error("measurement", "a measurement is compared with a simulation run: add analyses.simulate")
    else:
        names = [name for name, _ in simulation_runs(spec.analyses.simulate)]
        if m.run is not None and m.run not in names:
            ctx.error("measurement.run", f"no simulation run {m.run!r}; runs: {', '.join(names)}")
    suffix = Path(m.file).suffix.lower()
    if suffix not in MEASUREMENT_SUFFIXES:
        ctx.error("measurement.file", f"unsupported file type {suffix or '(none)'!r}; use one of {' '.join(MEASUREMENT_SUFFIXES)}")
    if m.dbc is not None and m.pdo:
        ctx.error("measurement.pdo", "give a database (dbc) or a PDO mapping, not both")
    if suffix in CAN_LOG_SUFFIXES and m.dbc is None and not m.pdo:
        ctx.error("measurement", f"a CAN log ({suffix}) is decoded with a database: add dbc (or a pdo mapping)")
    if base_dir is not None:
        for key in ("file", "dbc"):
            relative = getattr(m, key)
            if relative is None:
                continue
            target = Path(relative).expanduser()
            target = target if target.is_absolute() else base_dir / target
            if not target.is_file():
                ctx.error(f"measurement.{key}", f"file not found: {target}")
    if not m.signals:
        ctx.error("measurement.signals", "name at least one signal to compare")
    signals = set(m.signals)
    for key in ("align_signal", "base_signal"):
        value = getattr(m, key)
        if value is not None and value not in signals:
            ctx.error(f"measurement.{key}", f"{value!r} is not one of measurement.signals ({', '.join(sorted(signals))})")
    if m.trigger is not None:
        if m.trigger.signal not in signals:
            ctx.error("measurement.trigger.signal", f"{m.trigger.signal!r} is not one of measurement.signals")
        if m.align != "none" or m.time_offset != 0.0:
            ctx.error("measurement.trigger", "a trigger sets the time offset: leave out align and time_offset")
    if m.window is not None and not m.window[0] < m.window[1]:
        ctx.error("measurement.window", f"give [start, end] with start < end, got [{m.window[0]:g}, {m.window[1]:g}]")
    pdo_names = set()
    for i, pdo in enumerate(m.pdo):
        if pdo.name in pdo_names:
            ctx.error(f"measurement.pdo[{i}].name", f"PDO name {pdo.name!r} is used twice")
        pdo_names.add(pdo.name)
        bits = sum(e.bits for e in pdo.entries)
        if bits > 64:
            ctx.error(f"measurement.pdo[{i}].entries", f"the mapping has {bits} bits; a CAN PDO carries at most 64")
    for name in spec.acceptance:
        if name not in signals:
            ctx.error(f"acceptance.{name}", f"{name!r} is not compared; compared signals: {', '.join(sorted(signals)) or 'none'}")


def _check_reduce(spec: CaseSpec, ctx: Context) -> None:
    entries = spec.analyses.reduce or ()
    lumped = isinstance(spec.model, LumpedModelSpec)
    bodies = {b.name for b in spec.model.bodies} if lumped else set()
    for i, entry in enumerate(entries):
        path = f"analyses.reduce[{i}]"
        if entry.method == "lumping":
            if not lumped:
                ctx.error(f"{path}.method", "lumping merges bodies; it needs a lumped model")
            if entry.order is not None or entry.tol is not None:
                ctx.error(path, "lumping is chosen by fmax or merge, not by order or tol")
            for g, group in enumerate(entry.merge or ()):
                if len(group) < 2:
                    ctx.error(f"{path}.merge[{g}]", "a merge group needs at least two bodies")
                for j, body in enumerate(group):
                    if lumped and body not in bodies:
                        ctx.error(f"{path}.merge[{g}][{j}]", f"unknown body {body!r}")
        elif entry.merge is not None:
            ctx.error(f"{path}.merge", f"merge is for lumping, not {entry.method}")
        if entry.method.startswith("balanced") and entry.fmax is not None:
            ctx.error(f"{path}.fmax", "balanced truncation is chosen by order or tol")
        if entry.method == "modal" and entry.tol is not None:
            ctx.error(f"{path}.tol", "modal truncation is chosen by order (modes) or fmax")


def _output_kind(model: LumpedModelSpec, name: str) -> str | None:
    for y in model.outputs:
        if y.name == name:
            return "position" if y.position_of else ("velocity" if y.velocity_of else "acceleration")
    return None


def _check_drive(spec: CaseSpec, ctx: Context) -> None:
    """Actuator and controller against the model: inputs and outputs exist and fit."""
    model = spec.model
    inputs = {u.name: u for u in model.inputs}
    actuator = spec.actuator
    if actuator is not None:
        if actuator.input not in inputs:
            names = ", ".join(inputs) or "none (add model.inputs)"
            ctx.error("actuator.input", f"{actuator.input!r} is not a model input; inputs: {names}")
        else:
            u = inputs[actuator.input]
            torque = u.torque_on is not None or u.torque_between is not None
            if actuator.type in ("dc_motor", "bldc") and not torque:
                ctx.error("actuator.input", f"a {actuator.type} drives a torque input; {actuator.input!r} is a force")
    control = spec.control
    if control is None:
        return
    if actuator is None:
        ctx.error("control", "a controller needs an actuator section to act through")
    outputs = {y.name for y in model.outputs}
    if control.position is not None:
        kind = _output_kind(model, control.position.measured)
        if kind is None:
            ctx.error("control.position.measured", f"{control.position.measured!r} is not a model output; outputs: {', '.join(outputs) or 'none'}")
        elif kind != "position":
            ctx.error("control.position.measured", f"{control.position.measured!r} is a {kind} output; position feedback needs a position_of output")
    speed = control.speed
    if speed.measured is not None:
        kind = _output_kind(model, speed.measured)
        if kind is None:
            ctx.error("control.speed.measured", f"{speed.measured!r} is not a model output; outputs: {', '.join(outputs) or 'none'}")
        elif kind != "velocity":
            ctx.error("control.speed.measured", f"{speed.measured!r} is a {kind} output; speed feedback needs a velocity_of output")
    if speed.from_position is not None and control.position is None:
        ctx.error("control.speed.from_position", "deriving the speed from the position needs a position loop")
    if speed.structure in ("PI", "IP") and speed.ti is None:
        ctx.error("control.speed", f"structure {speed.structure} needs ti (integral time)")
    if speed.structure == "P" and speed.ti is not None:
        ctx.error("control.speed.ti", "structure P has no integral action; remove ti or use PI")
    if control.sample_time is None:
        for key, loop in (("position", control.position), ("speed", speed), ("current", control.current)):
            if loop is not None and loop.sample_time is not None:
                ctx.error(f"control.{key}.sample_time", "a loop period needs control.sample_time (the controller is continuous without it)")
        if speed.from_position is not None:
            ctx.error("control.speed.from_position", "a speed derived from position differences needs control.sample_time")
        if control.delay:
            ctx.error("control.delay", "a computation delay needs control.sample_time")
        if control.position is not None and control.position.resolution is not None:
            ctx.error("control.position.resolution", "encoder quantization needs control.sample_time")
    if control.current is not None and actuator is not None and actuator.type not in ("dc_motor", "bldc"):
        ctx.error("control.current", f"a current loop drives a dc_motor or bldc; a {actuator.type} actuator has none")


def _check_analyses(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    analyses = spec.analyses
    for key in ("frequency", "tune"):
        if getattr(analyses, key) is not None and (spec.control is None or spec.actuator is None):
            ctx.error(f"analyses.{key}", "needs actuator and control sections (the loops to analyse)")
    if analyses.frequency is not None and spec.control is not None and spec.control.position is None and "position" in analyses.frequency.loops:
        ctx.error("analyses.frequency.loops", "the case has no position loop; list only speed")
    if analyses.tune is not None and spec.control is not None:
        low, high = analyses.tune.integral_overshoot
        if not 0 < low < high:
            ctx.error("analyses.tune.integral_overshoot", f"give an increasing window of overshoots, got [{low:g}, {high:g}]")
    if analyses.torque_speed is not None and (spec.actuator is None or spec.actuator.type == "force_source"):
        ctx.error("analyses.torque_speed", "a torque-speed characteristic needs a motor actuator (dc_motor, bldc or synchronous)")
    if analyses.kinematics is not None and spec.model.type != "stewart":
        ctx.error("analyses.kinematics", f"kinematics is of a Stewart platform (model type stewart), not of a {spec.model.type} model")
    runs = analyses.simulate
    if runs is None:
        return
    listed = isinstance(runs, tuple)
    runs = runs if listed else (runs,)
    model = spec.model
    lumped = isinstance(model, LumpedModelSpec)  # other kinds name the inputs and states of the built system
    inputs = {u.name for u in getattr(model, "inputs", ())}
    free = inputs - ({spec.actuator.input} if spec.actuator is not None else set())
    bodies = {b.name for b in getattr(model, "bodies", ())}
    names = set()
    for i, run in enumerate(runs):
        prefix = f"analyses.simulate[{i}]" if listed else "analyses.simulate"
        if run.name is not None:
            if run.name in names:
                ctx.error(f"{prefix}.name", f"run name {run.name!r} is used twice")
            names.add(run.name)
        if run.duration is None and (run.reference is None or run.reference.type not in ("table", "trapezoid", "jerk_limited")):
            ctx.error(prefix, "give a duration (only a table or a point-to-point reference has a natural end)")
        if spec.model.type not in ("multibody", "stewart"):
            if run.solver.method == "hht":
                ctx.error(f"{prefix}.solver.method", "hht integrates multibody models; this one takes auto, zoh, rk4 or variable")
            for key in ("alpha", "step"):
                if f"{prefix}.solver.{key}" in ctx.lines:
                    ctx.error(f"{prefix}.solver.{key}", f"{key} is a setting of the HHT integrator of multibody models")
        if run.motor_model is not None and (spec.actuator is None or spec.actuator.type != "bldc"):
            ctx.error(f"{prefix}.motor_model", "motor_model selects the BLDC model; this case has no bldc actuator")
        signals = [(f"{prefix}.reference", run.reference)] + [
            (f"{prefix}.disturbances[{j}].signal", d.signal) for j, d in enumerate(run.disturbances)]
        for j, d in enumerate(run.disturbances):
            if lumped and d.input is not None and d.input not in free:
                why = "it is driven by the actuator" if spec.actuator is not None and d.input == spec.actuator.input else "it is not a model input"
                ctx.error(f"{prefix}.disturbances[{j}].input", f"{d.input!r} cannot take a disturbance: {why}; free inputs: {', '.join(sorted(free)) or 'none'}")
            if d.command is False:
                ctx.error(f"{prefix}.disturbances[{j}].command", "write command: true, or give input instead")
            if d.command and spec.actuator is None:
                ctx.error(f"{prefix}.disturbances[{j}].command", "a command disturbance needs an actuator")
        for key, signal in signals:
            if signal is not None and signal.type == "table" and base_dir is not None:
                target = Path(signal.file).expanduser()
                target = target if target.is_absolute() else base_dir / target
                if not target.is_file():
                    ctx.error(f"{key}.file", f"data file not found: {target}")
        for what in ("position", "velocity"):
            for body in getattr(run.initial, what):
                if lumped and body not in bodies:
                    ctx.error(f"{prefix}.initial.{what}.{body}", f"unknown body {body!r}")


def _expect(ctx: Context, path: str, kind: str, key: str) -> None:
    given = ctx.given_dimensions.get(path)
    if given is None:
        return
    linear, torsional = _LINEAR_OR_TORSIONAL[key]
    problem = check_dimension(given, linear if kind == "linear" else torsional)
    if problem:
        ctx.error(path, f"{problem} (this elongation is {kind})")


def _check_lumped(model: LumpedModelSpec, ctx: Context) -> None:
    from .topology import coupling_kind, resolve_topology

    topology, issues = resolve_topology(model, prefix="model")
    for path, message in issues:
        ctx.error(path, message)
    kinds = {b.name: ("linear" if b.mass is not None else "torsional") for b in model.bodies}
    for i, c in enumerate(model.couplings):
        path = f"model.couplings[{i}]"
        kind = coupling_kind(c, kinds)
        for key in ("stiffness", "damping", "backlash"):
            _expect(ctx, f"{path}.{key}", kind, key)
        for side, body in enumerate(c.between):
            given = ctx.given_dimensions.get(f"{path}.ratio[{side}]")
            if given is None or body == GROUND or body not in kinds:
                continue
            # ratio converts the body's coordinate into the elongation: [elongation]/[coordinate]
            want = _ratio_dimension(kind, kinds[body])
            problem = check_dimension(given, want)
            if problem:
                ctx.error(f"{path}.ratio[{side}]", f"{problem} (converts {kinds[body]} {body!r} to a {kind} elongation)")
    for i, f in enumerate(model.friction):
        path = f"model.friction[{i}]"
        body = f.body if f.body is not None else next((b for b in f.between if b != GROUND), None)
        if body in kinds:
            for key in ("viscous", "coulomb"):
                _expect(ctx, f"{path}.{key}", kinds[body], key)
    for i, t in enumerate(model.transmissions):
        for key in ("gear_ratio", "factor"):
            path = f"model.transmissions[{i}].{key}"
            given = ctx.given_dimensions.get(path)
            if given is None or t.driver not in kinds or t.driven not in kinds:
                continue
            problem = check_dimension(given, _ratio_dimension(kinds[t.driven], kinds[t.driver]))
            if problem:
                ctx.error(path, problem)


def _ratio_dimension(result_kind: str, coordinate_kind: str) -> str:
    """Named dimension of a factor turning a ``coordinate_kind`` coordinate into ``result_kind``."""
    if result_kind == coordinate_kind or (result_kind == "torsional" and coordinate_kind == "linear"):
        # m/m and rad/rad are dimensionless; rad/m is 1/m
        return "dimensionless" if result_kind == coordinate_kind else "inverse_length"
    return "length"  # m/rad
