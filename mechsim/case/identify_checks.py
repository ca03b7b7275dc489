"""Checks of a case's ``analyses.identify`` section: the unknowns lead to numbers of the case, their
start values, bounds and units fit them, the signals and records exist."""

from __future__ import annotations

import math
from pathlib import Path

from ..units import UnitError, format_dimension, unit_factor
from .fields import Context
from .schema import CaseSpec, LumpedModelSpec

KEY = "analyses.identify"


def check_identify(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """Record every problem of ``analyses.identify`` in ``ctx``."""
    from .checks import check_measurement_section
    from .registry import kind_of

    identify = spec.analyses.identify
    lumped = isinstance(spec.model, LumpedModelSpec)
    if identify.method in ("idim-ls", "frf") and not lumped:
        ctx.error(f"{KEY}.method", f"{identify.method} works on a lumped drive train (its M, D, K); this model is "
                                   f"{spec.model.type}: use output-error")
    if identify.method == "output-error" and not kind_of(spec.model).simulates:
        ctx.error(f"{KEY}.method", f"output error simulates the model; a {spec.model.type} model is not simulated")
    if spec.measurement is None:
        ctx.error(KEY, "identification needs the measured data: add a measurement section")
    if identify.method == "frf" and identify.frf is None:
        ctx.error(f"{KEY}.frf", "method frf needs an frf section (input, output, segment)")
    if identify.friction == "asymmetric" and identify.method != "idim-ls":
        ctx.error(f"{KEY}.friction", "asymmetric friction is an IDIM-LS option")
    if not identify.parameters:
        ctx.error(f"{KEY}.parameters", "name at least one unknown")
    _check_parameters(spec, ctx)
    measurements = [("measurement", spec.measurement)]
    if identify.validation is not None:
        key = f"{KEY}.validation.measurement"
        check_measurement_section(spec, identify.validation.measurement, key, ctx, base_dir)
        measurements.append((key, identify.validation.measurement))
    inputs = {u.name for u in getattr(spec.model, "inputs", ())}
    outputs = {y.name for y in getattr(spec.model, "outputs", ())}
    for prefix, m in measurements:
        if m is None:
            continue
        for i, name in enumerate(identify.signals or ()):
            if name not in m.signals:
                ctx.error(f"{KEY}.signals[{i}]", f"{name!r} is not one of {prefix}.signals ({', '.join(m.signals)})")
        if identify.frf is not None:
            for key, allowed, what in (("input", inputs, "model input"), ("output", outputs, "model output")):
                name = getattr(identify.frf, key)
                if name not in m.signals:
                    ctx.error(f"{KEY}.frf.{key}", f"{name!r} is not one of {prefix}.signals ({', '.join(m.signals)})")
                if lumped and name not in allowed:
                    ctx.error(f"{KEY}.frf.{key}", f"{name!r} is not a {what}; {what}s: {', '.join(sorted(allowed)) or 'none'}")
    if identify.frf is not None and identify.frf.band is not None and not 0 <= identify.frf.band[0] < identify.frf.band[1]:
        ctx.error(f"{KEY}.frf.band", f"give [low, high] with 0 <= low < high, got {list(identify.frf.band)}")


def _check_parameters(spec: CaseSpec, ctx: Context) -> None:
    from .paths import PathError, resolve, unit_of

    seen: dict[str, str] = {}
    for i, p in enumerate(spec.analyses.identify.parameters):
        key = f"{KEY}.parameters[{i}]"
        targets = [(f"{key}.path", p.path)] + [(f"{key}.tied[{j}]", t) for j, t in enumerate(p.tied)]
        value = None
        unit = "SI"
        for where, path in targets:
            try:
                resolved = resolve(spec, path)
            except PathError as error:
                ctx.error(where, str(error))
                continue
            current = _value(spec, resolved)
            if isinstance(current, bool) or not isinstance(current, (int, float)):
                ctx.error(where, f"{path} is {current!r}: not a number to estimate")
                continue
            if resolved.canonical in seen:
                ctx.error(where, f"{path} is already an unknown ({seen[resolved.canonical]})")
            seen[resolved.canonical] = path
            if where.endswith(".path"):
                value, unit = float(current), unit_of(spec, path)
            elif value is not None and unit_of(spec, path) != unit:  # (a path that did not resolve has its problem)
                ctx.error(where, f"{path} is in {unit_of(spec, path)}, {p.path} in {unit}: they cannot be tied")
        if value is None:
            continue
        _check_units(ctx, key, unit)
        if p.bounds is not None:
            low, high = p.bounds
            if not low < high:
                ctx.error(f"{key}.bounds", f"give [lower, upper] with lower < upper, got [{low:g}, {high:g}]")
                continue
            start = p.initial if p.initial is not None else value
            if not low <= start <= high:
                what = "initial" if p.initial is not None else f"the case's value of {p.path}"
                ctx.error(f"{key}.{'initial' if p.initial is not None else 'bounds'}",
                          f"{what} ({start:g} {unit}) is outside the bounds [{low:g}, {high:g}]")
        elif p.initial is not None and not math.isfinite(p.initial):
            ctx.error(f"{key}.initial", "must be a finite number")


def _value(spec, resolved):
    from .paths import follow

    return follow(spec, resolved.steps)


def _check_units(ctx: Context, key: str, unit: str) -> None:
    """A unit written on initial or bounds must be that of the value."""
    if unit == "SI":
        return
    try:
        wanted = unit_factor(unit)[1]
    except UnitError:
        return
    for path in (f"{key}.initial", f"{key}.bounds[0]", f"{key}.bounds[1]"):
        given = ctx.given_dimensions.get(path)
        if given is not None and given.dimension != wanted:
            ctx.error(path, f"has the dimension of {format_dimension(given.dimension)}, expected {unit}")

