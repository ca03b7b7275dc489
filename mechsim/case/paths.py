"""Case paths: read and set one value of a parsed case by its key path.

A path is the dotted key path of the case file, as the loader reports problems
(``model.bodies[0].mass``, ``control.speed.kp``, ``measurement.signals.force.scale``), where a list
item may also be chosen by its label instead of its index:

* ``model.bodies[load].mass`` -- the item whose ``name`` is ``load``;
* ``model.couplings[k_load].stiffness`` -- a coupling's ``name``, or its default name
  ``k_<a>_<b>`` when it has none;
* ``model.friction[load].viscous`` -- for items without a name, the key that names what they act
  on: ``body`` (friction, damper, end stop), ``input`` (a disturbance), ``driven`` (a transmission);
* ``analyses.simulate[estimation].duration`` -- a run of a list of runs by its ``name``;
  ``analyses.simulate.disturbances[offset].signal.value`` in a single run.

A label that matches no item, or several, is an error that lists the choices. The canonical form
(indices only, :attr:`CasePath.canonical`) is the key under which the loader recorded the line
of the value (``Case.locations``), so problems and :mod:`mechsim.case.edit` find it in the file.

:func:`set_values` returns a new :class:`~mechsim.case.Case` whose frozen spec is rebuilt with
:func:`dataclasses.replace` along each path. Every new value is validated as the loader validates
it -- type, unit (a value may be an SI number or a string with a unit, ``"90 kg"``), bounds,
``exactly one of`` groups -- and the whole case is cross-checked again (references, physics), so
a case changed here is as valid as one read from a file. Nothing is mutated.

>>> from mechsim.case import case_from_text
>>> case = case_from_text('''
... model:
...   type: lumped
...   bodies: [{name: m1, mass: 1 kg}, {name: load, mass: 2 kg}]
...   couplings: [{between: [m1, load], stiffness: 1.0e4}]
...   friction: [{body: load, viscous: 3.0}]
... ''')
>>> get_value(case, "model.bodies[load].mass")
2.0
>>> resolve(case.spec, "model.couplings[k_m1_load].stiffness").canonical
'model.couplings[0].stiffness'
>>> changed = set_values(case, {"model.bodies[load].mass": "2.5 kg", "model.friction[load].viscous": 4.0})
>>> get_value(changed, "model.bodies[1].mass"), get_value(changed, "model.friction[0].viscous"), get_value(case, "model.bodies[1].mass")
(2.5, 4.0, 2.0)
>>> set_values(case, {"model.bodies[load].mass": -1.0})
Traceback (most recent call last):
...
mechsim.errors.CaseError: <case>:4: model.bodies[1].mass: must be greater than 0, got -1
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import re
import types
import typing
from dataclasses import dataclass
from typing import Any, Mapping

from ..errors import CaseError
from . import fields
from .yamlio import Map, Node, Scalar, Seq

#: Keys that label a list item without a ``name``, tried in this order.
LABEL_KEYS = ("name", "body", "input", "driven")

_SEGMENT = re.compile(r"([^.\[\]]+)((?:\[[^\[\]]+\])*)")


class PathError(ValueError):
    """A path that does not lead to a value of the case (the message says why and what exists)."""


@dataclass(frozen=True)
class CasePath:
    """A path resolved against a case spec.

    Attributes
    ----------
    text : str
        As written (labels allowed).
    canonical : str
        With list indices only: the key of ``Case.locations``.
    steps : tuple
        Attribute names (str), list indices (int) and mapping keys (``("key", name)``) from the
        case spec to the value.
    hint : type
        The declared type of the value.
    metadata : dict
        The declaring field's metadata (dimension, bounds, documentation).
    owner : object
        The object holding the value (a schema object, a tuple or a dict).
    """

    text: str
    canonical: str
    steps: tuple
    hint: Any
    metadata: dict
    owner: Any

    @property
    def key(self) -> str:
        """The last key of the path (the field name, or the mapping key)."""
        last = self.steps[-1]
        return last[1] if isinstance(last, tuple) else str(last)


def split(path: str) -> list[tuple[str, str]]:
    """``"a.b[x][0].c"`` -> ``[("key", "a"), ("key", "b"), ("item", "x"), ("item", "0"), ("key", "c")]``."""
    if not path or path != path.strip():
        raise PathError(f"{path!r} is not a case path (write e.g. model.bodies[load].mass)")
    out: list[tuple[str, str]] = []
    for part in _dotted(path):
        match = _SEGMENT.fullmatch(part)
        if match is None:
            raise PathError(f"cannot read {path!r} as a case path near {part!r} (write e.g. model.bodies[load].mass)")
        out.append(("key", match.group(1)))
        out.extend(("item", s.strip()) for s in re.findall(r"\[([^\[\]]+)\]", match.group(2)))
    return out


def _dotted(path: str) -> list[str]:
    """Split at dots outside brackets (a label may contain a dot)."""
    parts, depth, current = [], 0, []
    for ch in path:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "." and depth == 0:
            parts.append("".join(current))
            current = []
        else:
            current.append(ch)
    parts.append("".join(current))
    if depth != 0 or any(not p for p in parts):
        raise PathError(f"cannot read {path!r} as a case path (unbalanced brackets or an empty key)")
    return parts


def item_labels(item: Any) -> tuple[str, ...]:
    """The labels a list item can be selected by (see the module docstring)."""
    labels = []
    for key in LABEL_KEYS:
        value = getattr(item, key, None)
        if isinstance(value, str):
            labels.append(value)
            break
    between = getattr(item, "between", None)
    if type(item).__name__ == "CouplingSpec" and getattr(item, "name", None) is None and between is not None:
        labels.append(f"k_{between[0]}_{between[1]}")
    return tuple(labels)


@functools.lru_cache(maxsize=None)
def _hints(cls: type) -> dict:
    return typing.get_type_hints(cls)


def _item_type(hint: Any) -> Any:
    """The item type of a ``tuple[X, ...]`` hint (inside an optional union too)."""
    for option in _options(hint):
        if typing.get_origin(option) is tuple:
            args = typing.get_args(option)
            return args[0] if len(args) == 2 and args[1] is Ellipsis else Any
    return Any


def _value_type(hint: Any) -> Any:
    for option in _options(hint):
        if typing.get_origin(option) is dict:
            return typing.get_args(option)[1]
    return Any


def _options(hint: Any) -> tuple:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return tuple(a for a in typing.get_args(hint) if a is not type(None))
    return (hint,)


def resolve(spec: Any, path: str) -> CasePath:
    """Follow ``path`` from a case spec (:class:`~mechsim.case.schema.CaseSpec`) to one value.

    Raises
    ------
    PathError
        The path is malformed, names a key that does not exist, a label that matches no item (or
        several), or goes through a section the case does not have.
    """
    obj: Any = spec
    hint: Any = type(spec)
    metadata: dict = {}
    canonical = ""
    steps: list = []
    owner: Any = None
    for kind, token in split(path):
        where = canonical or "the case"
        if kind == "key":
            if obj is None:
                raise PathError(f"{where} is not set in the case, so it has no {token!r}")
            if dataclasses.is_dataclass(obj):
                by_key = {fields.yaml_key(f): f for f in dataclasses.fields(obj) if f.init}
                if token not in by_key:
                    raise PathError(f"{where} has no key {token!r}; keys: {', '.join(by_key)}")
                f = by_key[token]
                owner, hint, metadata = obj, _hints(type(obj))[f.name], dict(f.metadata)
                obj = getattr(obj, f.name)
                steps.append(f.name)
                canonical = f"{canonical}.{token}" if canonical else token
            elif isinstance(obj, dict):
                if token not in obj:
                    raise PathError(f"{where} has no entry {token!r}; entries: {', '.join(obj) or 'none'}")
                owner, hint = obj, _value_type(hint)
                obj = obj[token]
                steps.append(("key", token))
                canonical = f"{canonical}.{token}"
            elif isinstance(obj, tuple):
                labels = [", ".join(item_labels(i)) or str(n) for n, i in enumerate(obj)]
                raise PathError(f"{where} is a list: choose an item, e.g. {where}[0] or {where}[{labels[0] if labels else 0}], "
                                f"before {token!r}")
            else:
                raise PathError(f"{where} is a value ({obj!r}), it has no key {token!r}")
        else:
            if not isinstance(obj, tuple):
                raise PathError(f"{where} is not a list, so [{token}] selects nothing")
            index = _select(obj, token, where)
            owner, hint = obj, _item_type(hint)
            obj = obj[index]
            steps.append(index)
            canonical = f"{canonical}[{index}]"
    return CasePath(path, canonical, tuple(steps), hint, metadata, owner)


def _select(items: tuple, token: str, where: str) -> int:
    if re.fullmatch(r"\d+", token):
        index = int(token)
        if index >= len(items):
            raise PathError(f"{where} has {len(items)} item(s); [{index}] is beyond its end")
        return index
    matches = [i for i, item in enumerate(items) if token in item_labels(item)]
    if len(matches) == 1:
        return matches[0]
    choices = ", ".join(label for item in items for label in item_labels(item)) or "none (select by index)"
    if not matches:
        raise PathError(f"{where} has no item labelled {token!r}; labels: {choices}")
    raise PathError(f"{where} has {len(matches)} items labelled {token!r} (items {', '.join(map(str, matches))}); select one by index")


def follow(spec: Any, steps: tuple) -> Any:
    """The value at resolved ``steps`` (:attr:`CasePath.steps`) of a case spec."""
    obj = spec
    for step in steps:
        obj = obj[step[1]] if isinstance(step, tuple) else (obj[step] if isinstance(step, int) else getattr(obj, step))
    return obj


def walk(spec: Any, prefix: str = ""):
    """Every value of a case spec with its canonical path, depth first: ``(path, value)`` for each
    key that is set (sections are entered, not listed)."""
    if dataclasses.is_dataclass(spec):
        for f in dataclasses.fields(spec):
            if not f.init:
                continue
            value = getattr(spec, f.name)
            key = fields.yaml_key(f)
            yield from walk(value, f"{prefix}.{key}" if prefix else key)
    elif isinstance(spec, tuple) and any(dataclasses.is_dataclass(v) for v in spec):
        for i, value in enumerate(spec):
            yield from walk(value, f"{prefix}[{i}]")
    elif isinstance(spec, dict) and any(dataclasses.is_dataclass(v) for v in spec.values()):
        for key, value in spec.items():
            yield from walk(value, f"{prefix}.{key}")
    elif spec is not None:
        yield prefix, spec


def get_value(case, path: str) -> Any:
    """The value at ``path`` of a :class:`~mechsim.case.Case` (or of a case spec)."""
    spec = getattr(case, "spec", case)
    try:
        return follow(spec, resolve(spec, path).steps)
    except PathError as error:
        raise CaseError([_problem(case, path, str(error))]) from None


def _problem(case, path: str, message: str):
    from ..errors import Problem

    if hasattr(case, "problem"):
        return case.problem(path, message)
    return Problem("<case>", 0, path, message)


def _replace(obj: Any, steps: tuple, value: Any) -> Any:
    if not steps:
        return value
    step, rest = steps[0], steps[1:]
    if isinstance(step, tuple):
        return {**obj, step[1]: _replace(obj[step[1]], rest, value)}
    if isinstance(step, int):
        return obj[:step] + (_replace(obj[step], rest, value),) + obj[step + 1:]
    return dataclasses.replace(obj, **{step: _replace(getattr(obj, step), rest, value)})


def to_node(value: Any, line: int) -> Node:
    """Plain Python data (numbers, strings with units, lists, mappings) as a YAML node tree, so the
    loader's own validation (:func:`mechsim.case.fields.parse_value`) checks it."""
    if isinstance(value, Mapping):
        return Map(line, {str(k): (line, to_node(v, line)) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return Seq(line, tuple(to_node(v, line) for v in value))
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        value = value.item()
    return Scalar(line, value)


def _exactly_one(spec: Any, steps: tuple, canonical_prefixes: list[str], ctx: fields.Context) -> None:
    """Re-check the ``exactly one of`` groups of every schema object along a changed path."""
    obj = spec
    for step, prefix in zip((None,) + steps, canonical_prefixes):
        if step is not None:
            obj = obj[step[1]] if isinstance(step, tuple) else (obj[step] if isinstance(step, int) else getattr(obj, step))
        if not dataclasses.is_dataclass(obj):
            continue
        attribute = {fields.yaml_key(f): f.name for f in dataclasses.fields(obj)}
        for group in getattr(type(obj), "__exactly_one__", ()):
            given = [key for key in group if getattr(obj, attribute[key]) is not None]
            if len(given) != 1:
                what = "none" if not given else " and ".join(repr(g) for g in given)
                ctx.error(prefix, f"give exactly one of {', '.join(repr(g) for g in group)} (got {what})")


def _prefixes(canonical: str) -> list[str]:
    """``a.b[0].c`` -> ``["", "a", "a.b", "a.b[0]", "a.b[0].c"]`` (one per step, the root first)."""
    out, current = [""], ""
    for part in re.findall(r"\[\d+\]|[^.\[\]]+", canonical):
        current = current + part if part.startswith("[") else (f"{current}.{part}" if current else part)
        out.append(current)
    return out


def set_values(case, values: Mapping[str, Any]):
    """A new :class:`~mechsim.case.Case` with the value at each path replaced.

    Parameters
    ----------
    case : Case
    values : mapping of str to value
        Case path -> new value: a number in SI, a string with a unit (``"90 kg"``), or any value
        the key takes in a case file (text, true/false, a list, a mapping).

    Returns
    -------
    Case
        Validated like a loaded case; its ``digest`` is that of the original file and the changes.

    Raises
    ------
    CaseError
        A path that leads nowhere, or a value the case file would not accept at that key, or a
        case that fails its cross-checks with the new values; every problem at once, located at
        the key's line in the case file.
    """
    from .checks import check_case
    from .load import Case

    filename = str(case.path) if case.path else "<case>"
    ctx = fields.Context(filename)
    ctx.lines.update(case.locations)
    spec = case.spec
    changed: list[tuple[CasePath, Any]] = []
    for path, value in values.items():
        try:
            where = resolve(spec, path)
        except PathError as error:
            ctx.error(path, str(error))
            continue
        line = ctx.line_of(where.canonical)
        if dataclasses.is_dataclass(value):
            parsed = value
        else:
            hint = where.hint if where.hint is not Any else type(follow(spec, where.steps))
            parsed = fields.parse_value(hint, to_node(value, line), where.canonical, ctx, where.metadata)
        if parsed is fields.INVALID:
            continue
        spec = _replace(spec, where.steps, parsed)
        changed.append((where, parsed))
    if not ctx.problems:
        for where, _ in changed:
            _exactly_one(spec, where.steps, _prefixes(where.canonical), ctx)
        check_case(spec, ctx, base_dir=case.path.parent if case.path is not None else None)
    if ctx.problems:
        raise CaseError(sorted(ctx.problems, key=lambda p: (p.line, p.path)))
    record = json.dumps([[w.canonical, repr(v)] for w, v in changed])
    digest = hashlib.sha256(f"{case.digest}\n{record}".encode()).hexdigest()
    return Case(spec=spec, path=case.path, digest=digest, locations=dict(case.locations))


def unit_of(spec: Any, path: str) -> str:
    """The SI unit of the number at ``path`` (``"kg"``, ``"N*s/m"``; ``"SI"`` where the case does not
    fix it, e.g. a table column's scale).

    A key with a fixed dimension has its unit; the keys whose dimension depends on the model
    (a coupling's stiffness on its elongation, a friction coefficient on its body, a disturbance
    signal on its input) get the unit of that context.
    """
    from ..units import DISPLAY_UNITS
    from .checks import _LINEAR_OR_TORSIONAL
    from .schema import GROUND, LumpedModelSpec
    from .topology import coupling_kind

    spec = getattr(spec, "spec", spec)
    where = resolve(spec, path)
    dimension = where.metadata.get("dimension")
    if dimension is not None:
        return DISPLAY_UNITS[dimension]
    model = spec.model
    key = where.key
    owner = where.owner
    if isinstance(model, LumpedModelSpec):
        kinds = {b.name: ("linear" if b.mass is not None else "torsional") for b in model.bodies}
        kind = None
        top = where.steps[:2]
        if top and top[0] == "model" and len(where.steps) >= 3:
            section, item = where.steps[1], follow(spec, where.steps[:3])
            if section == "couplings":
                kind = coupling_kind(item, kinds)
            elif section in ("friction", "dampers", "end_stops"):
                body = getattr(item, "body", None) or next((b for b in (getattr(item, "between", None) or ()) if b != GROUND), None)
                kind = kinds.get(body)
            elif section == "transmissions":
                kind = kinds.get(item.driver)
            if kind is not None:
                if key in _LINEAR_OR_TORSIONAL:
                    linear, torsional = _LINEAR_OR_TORSIONAL[key]
                    return DISPLAY_UNITS[linear if kind == "linear" else torsional]
                if key in ("loss", "static"):
                    return "N" if kind == "linear" else "N*m"
                if key in ("min", "max"):
                    return "m" if kind == "linear" else "rad"
        if type(owner).__name__.endswith("Signal") and key in ("value", "initial", "amplitude", "offset"):
            disturbance = follow(spec, where.steps[:-2]) if len(where.steps) >= 2 else None
            target = getattr(disturbance, "input", None)
            if target is not None:
                for u in model.inputs:
                    if u.name == target:
                        return "N" if (u.force_on or u.force_between) is not None else "N*m"
            if getattr(disturbance, "command", None) and spec.actuator is not None:
                return getattr(spec.actuator, "command_unit", "SI")
    return "SI"
