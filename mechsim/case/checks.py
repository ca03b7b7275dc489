"""Cross-field checks of a parsed case: references, unit dimensions that depend on context, physics.

The schema pass (``fields.py``) has already checked every key's type and each unit against a
fixed dimension; here we check what needs the whole model, e.g. that a stiffness written in
``N/m`` sits on a linear elongation, not a torsional one.
"""

from __future__ import annotations

from pathlib import Path

from ..units import check_dimension
from .fields import Context
from .schema import GROUND, CaseSpec, LumpedModelSpec

_LINEAR_OR_TORSIONAL = {
    "stiffness": ("linear_stiffness", "torsional_stiffness"),
    "damping": ("linear_damping", "torsional_damping"),
    "backlash": ("length", "angle"),
    "viscous": ("linear_damping", "torsional_damping"),
    "coulomb": ("force", "torque"),
}


def check_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """Record every cross-field problem of ``spec`` in ``ctx``."""
    if isinstance(spec.model, LumpedModelSpec):
        _check_lumped(spec.model, ctx)


def _expect(ctx: Context, path: str, kind: str, key: str) -> None:
    given = ctx.given_dimensions.get(path)
    if given is None:
        return
    linear, torsional = _LINEAR_OR_TORSIONAL[key]
    problem = check_dimension(given, linear if kind == "linear" else torsional)
    if problem:
        ctx.error(path, f"{problem} (this elongation is {kind})")


def _check_lumped(model: LumpedModelSpec, ctx: Context) -> None:
    from ..models.drivetrain import coupling_kind, resolve_topology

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
