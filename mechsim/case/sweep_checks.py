"""Checks of a case's ``analyses.sweep`` section (``mechsim sweep``): every parameter path leads to a
number of the case, the values and distributions fit it (units, ranges), the outputs name an
analysis the points run. What a single point's values do to the case is checked per point, when
the point is built (:func:`mechsim.case.paths.set_values`)."""

from __future__ import annotations

from ..units import UnitError, format_dimension, unit_factor
from .fields import Context
from .schema import CaseSpec

KEY = "analyses.sweep"
#: columns of the sweep table besides the parameters and outputs
RESERVED_COLUMNS = ("point", "status", "message", "wall_time_s")
#: most points of one sweep (a grid of many axes multiplies quickly)
MAX_POINTS = 1_000_000


def check_sweep(spec: CaseSpec, ctx: Context) -> None:
    """Record every problem of ``analyses.sweep`` in ``ctx``."""
    sweep = spec.analyses.sweep
    if not sweep.analyses:
        ctx.error(f"{KEY}.analyses", "name at least one analysis each point runs (e.g. [modal, frequency])")
    if len(set(sweep.analyses)) != len(sweep.analyses):
        ctx.error(f"{KEY}.analyses", "lists an analysis twice")
    seen: dict[str, str] = {}
    if sweep.parameters is not None:
        if not sweep.parameters:
            ctx.error(f"{KEY}.parameters", "name at least one case path")
        total = 1
        for path, axis in sweep.parameters.items():
            key = f"{KEY}.parameters.{path}"
            unit = _check_path(spec, ctx, key, path, seen)
            total *= _check_axis(ctx, key, axis)
            if unit is not None:
                for sub, count in (("values", len(axis.values or ())), ("range", 2 if axis.range else 0)):
                    for i in range(count):
                        _check_unit(ctx, f"{key}.{sub}[{i}]", unit)
        if total > MAX_POINTS:
            ctx.error(f"{KEY}.parameters", f"the grid has {total} points, more than the {MAX_POINTS} one sweep runs")
    if sweep.monte_carlo is not None:
        mc = sweep.monte_carlo
        if not mc.distributions:
            ctx.error(f"{KEY}.monte_carlo.distributions", "name at least one case path")
        if mc.samples > MAX_POINTS:
            ctx.error(f"{KEY}.monte_carlo.samples", f"at most {MAX_POINTS} points in one sweep")
        for path, dist in mc.distributions.items():
            key = f"{KEY}.monte_carlo.distributions.{path}"
            unit = _check_path(spec, ctx, key, path, seen)
            which = "normal" if dist.normal is not None else "uniform"
            pair = dist.normal if dist.normal is not None else dist.uniform
            if pair is None:
                continue
            if dist.normal is not None and not pair[1] > 0:
                ctx.error(f"{key}.normal[1]", f"the standard deviation must be greater than 0, got {pair[1]:g}")
            if dist.uniform is not None and not pair[0] < pair[1]:
                ctx.error(f"{key}.uniform", f"give [lower, upper] with lower < upper, got [{pair[0]:g}, {pair[1]:g}]")
            for i in range(2):
                where = f"{key}.{which}[{i}]"
                if dist.relative:
                    if ctx.given_dimensions.get(where) is not None:
                        ctx.error(where, "relative: true takes bare factors on the case's value (0.9, 1.1), not a unit")
                elif unit is not None:
                    _check_unit(ctx, where, unit)
    if sweep.sensitivity is not None:
        _check_sensitivity(spec, ctx, seen)
    _check_outputs(spec, ctx, seen)


def _check_sensitivity(spec: CaseSpec, ctx: Context, seen: dict[str, str]) -> None:
    sa = spec.analyses.sweep.sensitivity
    key = f"{KEY}.sensitivity"
    if not sa.bounds:
        ctx.error(f"{key}.bounds", "name at least one case path")
    if sa.method == "sobol" and sa.samples & (sa.samples - 1):
        ctx.error(f"{key}.samples", f"Sobol sampling needs a power of 2 (its convergence properties), got {sa.samples}; "
                                    f"e.g. {1 << sa.samples.bit_length()}")
    if sa.method == "morris" and sa.levels is not None and sa.levels % 2:
        ctx.error(f"{key}.levels", f"Morris levels must be even (a step of levels / (2 (levels - 1))), got {sa.levels}")
    if sa.method != "morris" and sa.levels is not None:
        ctx.error(f"{key}.levels", "levels is a Morris setting; sobol has none")
    count = len(sa.bounds)
    points = sa.samples * (count + 1 if sa.method == "morris" else count + 2)
    if points > MAX_POINTS:
        ctx.error(f"{key}.samples", f"{points} points, more than the {MAX_POINTS} one sweep runs")
    for path, pair in sa.bounds.items():
        where = f"{key}.bounds.{path}"
        unit = _check_path(spec, ctx, where, path, seen)
        if pair is None:
            continue
        if not pair[0] < pair[1]:
            ctx.error(where, f"give [lower, upper] with lower < upper, got [{pair[0]:g}, {pair[1]:g}]")
        if unit is not None:
            for i in range(2):
                _check_unit(ctx, f"{where}[{i}]", unit)


def _check_path(spec: CaseSpec, ctx: Context, key: str, path: str, seen: dict[str, str]) -> str | None:
    """Resolve a parameter path; its SI unit ("SI" where the case does not fix it), None if it is not a number."""
    from .paths import PathError, follow, resolve, unit_of

    try:
        where = resolve(spec, path)
    except PathError as error:
        ctx.error(key, str(error))
        return None
    if where.canonical.startswith(KEY):
        ctx.error(key, "a sweep cannot change its own section")
        return None
    current = follow(spec, where.steps)
    if isinstance(current, bool) or not isinstance(current, (int, float)):
        ctx.error(key, f"{path} is {current!r}: not a number a sweep can vary")
        return None
    if where.canonical in seen:
        ctx.error(key, f"{path} is already varied ({seen[where.canonical]})")
    seen[where.canonical] = path
    return unit_of(spec, path)


def _check_axis(ctx: Context, key: str, axis) -> int:
    """The number of values of a grid axis (after recording its problems)."""
    if axis.values is not None:
        if axis.count is not None or axis.spacing != "linear":
            ctx.error(f"{key}.count" if axis.count is not None else f"{key}.spacing",
                      "count and spacing describe a range; a list of values has neither")
        if not axis.values:
            ctx.error(f"{key}.values", "give at least one value")
        return max(1, len(axis.values))
    if axis.range is None:
        return 1
    if axis.count is None:
        ctx.error(key, "a range needs a count (the number of values, ends included)")
        return 1
    low, high = axis.range
    if low == high:
        ctx.error(f"{key}.range", f"the ends are equal ({low:g}); give one value in values instead")
    if axis.spacing == "log" and not (low > 0 and high > 0 or low < 0 and high < 0):
        ctx.error(f"{key}.spacing", f"log spacing needs ends of one sign, not zero; got [{low:g}, {high:g}]")
    return axis.count


def _check_unit(ctx: Context, where: str, unit: str) -> None:
    """A unit written on a value must be that of the key it replaces."""
    given = ctx.given_dimensions.get(where)
    if given is None or unit == "SI":
        return
    try:
        wanted = unit_factor(unit)[1]
    except UnitError:
        return
    if given.dimension != wanted:
        ctx.error(where, f"has the dimension of {format_dimension(given.dimension)}, expected {unit}")


def _check_outputs(spec: CaseSpec, ctx: Context, seen: dict[str, str]) -> None:
    sweep = spec.analyses.sweep
    if not sweep.outputs:
        ctx.error(f"{KEY}.outputs", "name at least one output (name: result path, e.g. f1: modal.first_flexible.frequency_hz)")
    for name, path in sweep.outputs.items():
        key = f"{KEY}.outputs.{name}"
        if name in RESERVED_COLUMNS or name in seen.values():
            ctx.error(key, f"{name!r} is a column of the sweep table already ({', '.join(RESERVED_COLUMNS)} and the "
                           "parameter paths); choose another name")
        first = path.split(".", 1)[0].split("[", 1)[0]
        if first not in sweep.analyses:
            ctx.error(key, f"{path!r} starts with {first!r}, not an analysis the points run "
                           f"({', '.join(sweep.analyses) or 'none'}); write e.g. modal.first_flexible.frequency_hz")
        elif "." not in path:
            ctx.error(key, f"{path!r} is a whole result; name a number in it, e.g. {first}.<key>")
