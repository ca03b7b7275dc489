"""Cross-field checks of a parsed case: references, unit dimensions that depend on context, physics.

The schema pass (``fields.py``) has already checked every key's type and each unit against a
fixed dimension; here we check what needs the whole model, e.g. that a stiffness written in
``N/m`` sits on a linear elongation, not a torsional one.
"""

from __future__ import annotations

import contextlib

from pathlib import Path

from ..io.formats import CAN_LOG_SUFFIXES, MEASUREMENT_SUFFIXES, file_problem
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
        if kind.tag in ("state_space", "second_order"):
            ctx.error("analyses.simulate", f"a {kind.tag} model is not simulated; it supports modal and reduce")
        # other kinds that are not simulated say what they support in their own check
    _check_name(spec, ctx)
    _check_analyses(spec, ctx, base_dir)
    _check_reduce(spec, ctx)
    _check_measurement(spec, ctx, base_dir)
    if spec.analyses.identify is not None:
        from .identify_checks import check_identify

        check_identify(spec, ctx, base_dir)
    if spec.analyses.sweep is not None:
        from .sweep_checks import check_sweep

        check_sweep(spec, ctx)


def _check_name(spec: CaseSpec, ctx: Context) -> None:
    """The case name is the output folder's name (``output/<name>``): one file-name component,
    so that no name writes outside the output folder or replaces it (``..``, ``/abs``, ``""``)."""
    name = spec.name or ""
    where = "name" if "name" in ctx.lines else ""
    why = None
    if not name.strip():
        why = "must not be empty"
    elif name in (".", ".."):
        why = f"{name!r} is not a folder name"
    elif any(ch in name for ch in "/\\") or any(ord(ch) < 32 for ch in name):
        why = f"{name!r} must be a plain folder name: no '/', '\\' or control characters"
    elif name != name.strip():
        why = f"{name!r} must not start or end with spaces"
    elif len(name.encode("utf-8")) > 200:
        why = "is longer than 200 bytes (it names the output folder)"
    if why is not None:
        if where:
            ctx.error("name", f"{why} (the name is the output folder, output/<name>)")
        else:
            ctx.error("", f"the case name taken from the file name is {name!r}: {why}; give a name: key")


def check_lumped_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """The lumped drive train: topology, unit dimensions on each elongation, actuator and control."""
    _check_lumped(spec.model, ctx)
    _check_drive(spec, ctx)
    check_context_dimensions(spec, ctx, base_dir)


def _resolve(base_dir: Path, relative: str) -> Path:
    target = Path(relative).expanduser()
    return target if target.is_absolute() else base_dir / target


def measurement_header(spec: CaseSpec, ctx: Context, base_dir: Path | None, m=None, prefix: str = "measurement"):
    """The header (names and units, :func:`mechsim.io.measurements.read_header`) of the case's
    measurement file, or of the measurement section ``m`` at key ``prefix``; read once per
    validation; None without a readable file (its problem is recorded once)."""
    cache_key = f"header:{prefix}"
    if cache_key in ctx.shared:
        return ctx.shared[cache_key]
    ctx.shared[cache_key] = None
    m = m if m is not None else spec.measurement
    if m is None or base_dir is None or Path(m.file).suffix.lower() not in MEASUREMENT_SUFFIXES:
        return None
    target = _resolve(base_dir, m.file)
    database = _resolve(base_dir, m.dbc) if m.dbc is not None else None
    if file_problem(target) or (database is not None and file_problem(database)):
        return None  # reported by the file checks
    from ..errors import DataError
    from ..io.measurements import pdo_mapping, read_header

    identity = (_file_identity(target), _file_identity(database) if database is not None else None, repr(m.pdo), m.separator,
                m.decimal, m.allow_truncated)
    header = _HEADERS.get(identity) if _HEADERS is not None else None
    if header is None:
        try:
            header = read_header(target, database=database, pdos=pdo_mapping(m.pdo), separator=m.separator,
                                 decimal=m.decimal, allow_truncated=m.allow_truncated)
        except DataError as exc:
            key = f"{prefix}.dbc" if database is not None and Path(exc.file) == database else f"{prefix}.file"
            ctx.error(key, str(exc))
            return None
        if _HEADERS is not None:
            _HEADERS[identity] = header
    ctx.shared[cache_key] = header
    return header


#: headers read inside :func:`headers_read_once`, by the identity of the files and the options
_HEADERS: dict[tuple, object] | None = None


@contextlib.contextmanager
def headers_read_once():
    """Within this block every measurement file's header is read once: for a case checked again
    value by value (mechsim identify substitutes each parameter vector into the case and checks
    it as a loaded case), where a .mat file's list of variables decompresses each one -- 0.03 s
    a check on EMPS, 40 % of its IDIM-LS (benchmarks/identify.py). Outside it every check reads
    the files as they are."""
    global _HEADERS
    outer = _HEADERS
    if outer is None:
        _HEADERS = {}
    try:
        yield
    finally:
        _HEADERS = outer


def _file_identity(path: Path) -> tuple:
    stat = path.stat()
    return str(path.resolve()), stat.st_mtime_ns, stat.st_size


def check_model_file(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """A model read from a data file: the file exists, has a type mechsim reads, and holds the
    matrices the case names with sizes that fit (names and shapes only, nothing is computed)."""
    if base_dir is None:
        return
    kind = "state-space" if spec.model.type == "state_space" else "second-order"
    target = Path(spec.model.file).expanduser()
    target = target if target.is_absolute() else base_dir / target
    problem = file_problem(target, "data file not found")
    if problem:
        ctx.error("model.file", problem)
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
    check_measurement_section(spec, m, "measurement", ctx, base_dir)
    signals = set(m.signals)
    for name in spec.acceptance:
        if name not in signals:
            ctx.error(f"acceptance.{name}", f"{name!r} is not compared; compared signals: {', '.join(sorted(signals)) or 'none'}")


def check_measurement_section(spec: CaseSpec, m, prefix: str, ctx: Context, base_dir: Path | None) -> None:
    """A measurement section (the case's, or another at ``prefix``): its run, files and signals."""
    if spec.analyses.simulate is not None:
        names = [name for name, _ in simulation_runs(spec.analyses.simulate)]
        if m.run is not None and m.run not in names:
            ctx.error(f"{prefix}.run", f"no simulation run {m.run!r}; runs: {', '.join(names)}")
    suffix = Path(m.file).suffix.lower()
    unusable = base_dir is not None and file_problem(_resolve(base_dir, m.file)) is not None  # said below
    if suffix not in MEASUREMENT_SUFFIXES and not unusable:
        ctx.error(f"{prefix}.file", f"unsupported file type {suffix or '(none)'!r}; use one of {' '.join(MEASUREMENT_SUFFIXES)}")
    if m.dbc is not None and m.pdo:
        ctx.error(f"{prefix}.pdo", "give a database (dbc) or a PDO mapping, not both")
    if suffix in CAN_LOG_SUFFIXES and m.dbc is None and not m.pdo:
        ctx.error(prefix, f"a CAN log ({suffix}) is decoded with a database: add dbc (or a pdo mapping)")
    if base_dir is not None:
        for key in ("file", "dbc"):
            relative = getattr(m, key)
            if relative is None:
                continue
            target = Path(relative).expanduser()
            target = target if target.is_absolute() else base_dir / target
            problem = file_problem(target)
            if problem:
                ctx.error(f"{prefix}.{key}", problem)
    if not m.signals:
        ctx.error(f"{prefix}.signals", "name at least one signal to compare")
    from ..units import UnitError, unit_factor

    for name, source in m.signals.items():
        if source.unit is not None:
            try:
                unit_factor(source.unit)
            except UnitError as exc:
                ctx.error(f"{prefix}.signals.{name}.unit", str(exc))
    header = measurement_header(spec, ctx, base_dir, m, prefix)
    if header is not None:
        shown = ", ".join(sorted(header.names)[:30]) + (" ..." if len(header.names) > 30 else "")
        where = m.dbc if header.kind == "signal" and m.dbc else "the PDO mapping" if header.kind == "entry" else m.file
        for name, source in m.signals.items():
            if source.source not in header.names:
                ctx.error(f"{prefix}.signals.{name}.source", f"{where} has no {header.kind} {source.source!r} "
                                                         f"({header.kind}s: {shown or 'none'})")
        if header.kind in ("column", "variable"):
            defaults = ("time", "t", "Time", "TIME") if header.kind == "column" else ("t", "time", "Time")
            if m.time is not None and m.time not in header.names:
                ctx.error(f"{prefix}.time", f"{m.file} has no {header.kind} {m.time!r} ({header.kind}s: {shown or 'none'})")
            elif m.time is None and not any(d in header.names for d in defaults):
                ctx.error(prefix, f"{m.file} has no time {header.kind} ({', '.join(defaults)}); name it with "
                              f"{prefix}.time ({header.kind}s: {shown or 'none'})")
    signals = set(m.signals)
    for key in ("align_signal", "base_signal"):
        value = getattr(m, key)
        if value is not None and value not in signals:
            ctx.error(f"{prefix}.{key}", f"{value!r} is not one of {prefix}.signals ({', '.join(sorted(signals))})")
    if m.trigger is not None:
        if m.trigger.signal not in signals:
            ctx.error(f"{prefix}.trigger.signal", f"{m.trigger.signal!r} is not one of {prefix}.signals")
        if m.align != "none" or m.time_offset != 0.0:
            ctx.error(f"{prefix}.trigger", "a trigger sets the time offset: leave out align and time_offset")
    if m.window is not None and not m.window[0] < m.window[1]:
        ctx.error(f"{prefix}.window", f"give [start, end] with start < end, got [{m.window[0]:g}, {m.window[1]:g}]")
    pdo_names = set()
    for i, pdo in enumerate(m.pdo):
        if pdo.name in pdo_names:
            ctx.error(f"{prefix}.pdo[{i}].name", f"PDO name {pdo.name!r} is used twice")
        pdo_names.add(pdo.name)
        bits = sum(e.bits for e in pdo.entries)
        if bits > 64:
            ctx.error(f"{prefix}.pdo[{i}].entries", f"the mapping has {bits} bits; a CAN PDO carries at most 64")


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
    if analyses.contact_geometry is not None and spec.model.type != "rail_contact":
        ctx.error("analyses.contact_geometry", f"contact geometry is of a wheel/rail pair (model type rail_contact), not of "
                                               f"a {spec.model.type} model")
    if spec.contact is not None and spec.model.type != "rail_contact":
        ctx.error("contact", f"a contact section belongs to a rail_contact model, not to a {spec.model.type} model")
    if analyses.kinematics is not None and spec.model.type != "stewart":
        ctx.error("analyses.kinematics", f"kinematics is of a Stewart platform (model type stewart), not of a {spec.model.type} model")
    if analyses.curving is not None and spec.model.type != "rail_vehicle":
        ctx.error("analyses.curving", f"curving is of a rail vehicle (model type rail_vehicle), not of a {spec.model.type} model")
    if analyses.critical_speed is not None and spec.model.type != "rail_vehicle":
        ctx.error("analyses.critical_speed", f"critical_speed is of a rail vehicle (model type rail_vehicle), not of a {spec.model.type} model")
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
                problem = file_problem(target, "data file not found")
                if problem:
                    ctx.error(f"{key}.file", problem)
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
    if topology is not None:
        _check_magnitudes(model, topology, ctx)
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


# the largest entry of M, D or K (SI) the builder may form: beyond, the state matrix k/m and the
# eigen-solvers overflow
_MAX_ENTRY = 1e250


def _check_magnitudes(model: LumpedModelSpec, topology, ctx: Context) -> None:
    """Each body's reflected inertia and each coupling's and friction's share of M, D and K (the
    builder's ``value * g_i * g_j``) stays a finite double far from overflow; the key is named."""
    def factor(body: str) -> float:
        return 0.0 if body == GROUND else topology.factor_of_body[body]

    for i, body in enumerate(model.bodies):
        value = body.mass if body.mass is not None else body.inertia
        if value is not None and body.name in topology.factor_of_body and value * factor(body.name) ** 2 > _MAX_ENTRY:
            ctx.error(f"model.bodies[{i}]", f"reflected {'mass' if body.mass is not None else 'inertia'} "
                      f"{value * factor(body.name) ** 2:.3g} overflows what mechsim computes with; check the magnitudes")
    for i, c in enumerate(model.couplings):
        g = max(abs(c.ratio[0] * factor(c.between[0])), abs(c.ratio[1] * factor(c.between[1])))
        for key in ("stiffness", "damping"):
            value = getattr(c, key)
            if value and (g * g > _MAX_ENTRY or value * g * g > _MAX_ENTRY):
                ctx.error(f"model.couplings[{i}].{key}", f"{key} {value:g} through the ratio {g:.3g} gives "
                          f"{value * g * g:.3g}, beyond what mechsim computes with; check the ratio and the units")
    for i, f in enumerate(model.friction):
        bodies = (f.body,) if f.body is not None else f.between
        g = max(abs(factor(b)) for b in bodies)
        if f.viscous and f.viscous * g * g > _MAX_ENTRY:
            ctx.error(f"model.friction[{i}].viscous", f"viscous friction {f.viscous:g} reflected through the factor "
                      f"{g:.3g} is beyond what mechsim computes with")


# --------------------------------------------------------------------------------- dimensions in context
# Quantities whose dimension depends on the model (a force or a torque, m or rad, the command's
# unit) are parsed without a fixed dimension and checked here against the element they act on.
# Dimensions are exponent tuples (mechsim.units); angles are dimensionless, so rad/s is 1/s.

def _dims(unit: str):
    from ..units import unit_factor

    return unit_factor(unit)[1]


def _mul(a, b):
    return tuple(x + y for x, y in zip(a, b))


def _div(a, b):
    return tuple(x - y for x, y in zip(a, b))


class _Want:
    """An expected dimension with the unit a user would write for it."""

    def __init__(self, dims, text: str):
        self.dims, self.text = dims, text

    def __truediv__(self, other: "_Want") -> "_Want":
        return _Want(_div(self.dims, other.dims), f"{self.text}/({other.text})" if "/" in other.text or "*" in other.text
                     else f"{self.text}/{other.text}")

    def __mul__(self, other: "_Want") -> "_Want":
        return _Want(_mul(self.dims, other.dims), f"{self.text}*{other.text}")


def _unit(text: str) -> _Want:
    return _Want(_dims(text), text)


def _want(ctx: Context, path: str, want: _Want | None, what: str) -> None:
    given = ctx.given_dimensions.get(path)
    if want is None or given is None or given.dimension is None or given.dimension == want.dims:
        return
    from ..units import format_dimension

    ctx.error(path, f"has the dimension of {format_dimension(given.dimension)}, expected {want.text} ({what})")


def check_context_dimensions(spec: CaseSpec, ctx: Context, base_dir: Path | None = None) -> None:
    """Every quantity whose dimension depends on what it acts on, in every context: friction,
    losses, end stops, initial states, actuator constants, loop gains, signals (by the loop or
    input they drive), torque-speed ranges, acceptance limits and triggers (by the compared signal)."""
    model = spec.model
    if not isinstance(model, LumpedModelSpec):
        return
    kinds = {b.name: ("linear" if b.mass is not None else "torsional") for b in model.bodies}
    second = _unit("s")

    def coordinate(body: str | None) -> _Want | None:
        if body not in kinds:
            return None
        return _unit("m") if kinds[body] == "linear" else _Want(_dims("rad"), "rad")

    def load(body: str | None) -> _Want | None:
        if body not in kinds:
            return None
        return _unit("N") if kinds[body] == "linear" else _unit("N*m")

    def rate(want: _Want | None, order: int = 1) -> _Want | None:
        """d^order/dt^order of a quantity."""
        if want is None or order == 0:
            return want
        dims = tuple(d - order * t for d, t in zip(want.dims, second.dims))
        return _Want(dims, f"{want.text}/s" if order == 1 else f"{want.text}/s^{order}")

    inputs = {u.name: _unit("N") if (u.force_on or u.force_between) is not None else _unit("N*m") for u in model.inputs}
    outputs = {}
    for y in model.outputs:
        for key, order in (("position_of", 0), ("velocity_of", 1), ("acceleration_of", 2)):
            body = getattr(y, key)
            if body is not None:
                outputs[y.name] = rate(coordinate(body), order)

    for i, t in enumerate(model.transmissions):
        _want(ctx, f"model.transmissions[{i}].loss", load(t.driver), f"a loss on {t.driver!r}'s coordinate")
    for i, f in enumerate(model.friction):
        body = f.body if f.body is not None else next((b for b in f.between if b != GROUND), None)
        _want(ctx, f"model.friction[{i}].static", load(body), f"static friction of {body!r}")
    for i, stop in enumerate(model.end_stops):
        c = coordinate(stop.body)
        for key in ("min", "max"):
            _want(ctx, f"model.end_stops[{i}].{key}", c, f"a travel limit of {stop.body!r}")
        if c is not None:
            _want(ctx, f"model.end_stops[{i}].stiffness", load(stop.body) / c, "a contact stiffness")
            _want(ctx, f"model.end_stops[{i}].damping", load(stop.body) / rate(c), "a contact damping")

    actuator = spec.actuator
    force = inputs.get(actuator.input) if actuator is not None else None
    command = None
    if actuator is not None:
        path = "actuator"
        if actuator.type == "force_source":
            try:
                command = _unit(actuator.command_unit)
            except ValueError:
                command = None  # a label mechsim cannot read: the command's dimension is unknown
            if force is not None and command is not None:
                _want(ctx, f"{path}.gain", force / command, f"{force.text} per unit of command")
            _want(ctx, f"{path}.max_command", command, "in the command's unit")
        else:
            current = _unit("A")
            command = current if actuator.type == "synchronous" else _unit("V")
            if force is not None:
                for key in ("torque_constant", "back_emf_constant"):
                    _want(ctx, f"{path}.{key}", force / current, f"{force.text} per ampere, which is V*s per unit of speed")
    control = spec.control
    position = speed = None
    if control is not None:
        if control.position is not None:
            position = outputs.get(control.position.measured)
            p = "control.position"
            _want(ctx, f"{p}.resolution", position, "of the position measurement")
        if control.speed.measured is not None:
            speed = outputs.get(control.speed.measured)
        elif position is not None:
            speed = rate(position)
        if control.position is not None and position is not None and speed is not None:
            _want(ctx, "control.position.gain", speed / position, "speed set-point per position error")
            _want(ctx, "control.position.max_velocity", speed, "a limit of the speed set-point")
            if command is not None:
                _want(ctx, "control.position.acceleration_feedforward", command / rate(speed), "command per acceleration")
        loop_output = _unit("A") if control.current is not None else command
        if loop_output is not None and speed is not None:
            _want(ctx, "control.speed.kp", loop_output / speed, "speed-loop output per speed error")
        if control.current is not None:
            _want(ctx, "control.current.kp", _unit("V") / _unit("A"), "voltage per current error")
    if spec.analyses.torque_speed is not None and force is not None:
        _want(ctx, "analyses.torque_speed.max_torque", force, "the motor's torque (or force)")

    # signals: a reference drives the outermost loop (or, without control, the actuator command);
    # a disturbance an input or the command
    reference = position if position is not None else speed if control is not None else command
    reference_what = ("the position set-point" if position is not None else "the speed set-point" if control is not None
                      else "the actuator command")
    runs = spec.analyses.simulate
    if runs is not None:
        listed = isinstance(runs, tuple)
        for i, run in enumerate(runs if listed else (runs,)):
            prefix = f"analyses.simulate[{i}]" if listed else "analyses.simulate"
            _check_signal(ctx, f"{prefix}.reference", run.reference, reference, rate, reference_what)
            for j, d in enumerate(run.disturbances):
                target = command if d.command else inputs.get(d.input)
                _check_signal(ctx, f"{prefix}.disturbances[{j}].signal", d.signal, target, rate,
                              "the command" if d.command else f"input {d.input!r}")
            for what, order in (("position", 0), ("velocity", 1)):
                for body in getattr(run.initial, what):
                    c = coordinate(body)
                    _want(ctx, f"{prefix}.initial.{what}.{body}", rate(c, order), f"the initial {what} of {body!r}")

    compared = {}
    if spec.measurement is not None:
        for name in spec.measurement.signals:
            compared[name] = outputs.get(name) or inputs.get(name) or (command if name == "command" else None)
        _check_measured_units(spec, ctx, base_dir, compared)
    for name, limits in spec.acceptance.items():
        for key in ("max_rmse", "max_abs_error"):
            _want(ctx, f"acceptance.{name}.{key}", compared.get(name), f"in the unit of {name!r}")
        if limits.tube is not None:
            _want(ctx, f"acceptance.{name}.tube.value", compared.get(name), f"in the unit of {name!r}")
    if spec.measurement is not None and spec.measurement.trigger is not None:
        trigger = spec.measurement.trigger
        _want(ctx, "measurement.trigger.level", compared.get(trigger.signal), f"in the unit of {trigger.signal!r}")


_SIGNAL_RATES = {"value": 0, "initial": 0, "final": 0, "distance": 0, "start": 0, "amplitude": 0, "offset": 0,
                 "slope": 1, "max_velocity": 1, "max_acceleration": 2, "max_jerk": 3}


def _check_signal(ctx: Context, path: str, signal, target, rate, what: str) -> None:
    if signal is None or target is None:
        return
    for key, order in _SIGNAL_RATES.items():
        if hasattr(signal, key):
            _want(ctx, f"{path}.{key}", rate(target, order), f"the signal is {what}, in {target.text}")


def _check_measured_units(spec: CaseSpec, ctx: Context, base_dir: Path | None, compared: dict) -> None:
    """A measured signal's unit (the case's, else the file header's), differentiated as ``derive``
    says, has the dimension of the simulated signal it is compared with."""
    from ..units import UnitError, format_dimension

    header = measurement_header(spec, ctx, base_dir)
    for name, source in spec.measurement.signals.items():
        simulated = compared.get(name)
        unit = source.unit if source.unit is not None else (header.names.get(source.source) if header is not None else None)
        if simulated is None or not unit:
            continue
        try:
            dims = _dims(unit)
        except UnitError:
            continue  # the case's unknown unit is reported with the measurement; a file's is a note at run time
        order = {"none": 0, "velocity": 1, "acceleration": 2}[source.derive]
        dims = tuple(d - order * t for d, t in zip(dims, (0, 0, 1, 0, 0)))
        if dims != simulated.dims:
            given = "in the case" if source.unit is not None else f"by the {header.kind} header of {spec.measurement.file}"
            derived = "" if not order else f", differentiated to {source.derive}: {format_dimension(dims)}"
            ctx.error(f"measurement.signals.{name}.{'unit' if source.unit is not None else 'source'}",
                      f"measured in {unit} ({given}){derived}, but {name!r} is simulated in {simulated.text}; "
                      "set unit (and derive) to match")
