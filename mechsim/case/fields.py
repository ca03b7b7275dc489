"""A small declarative schema for case files: frozen dataclasses + field metadata -> validated objects.

Why not pydantic: every problem must carry the YAML line of the offending key, unknown keys need
a did-you-mean and renamed keys their new name, quantities need pint behind an alias table, and
the key reference in ``cases/README.md`` is generated from the same declarations. Doing that on
top of pydantic meant translating its error locations back to nodes anyway; this module does the
walk itself in ~300 lines and never stops at the first problem.

A schema class is a ``@dataclass(frozen=True, kw_only=True)`` whose fields use :func:`spec`:

>>> from dataclasses import dataclass, field
>>> @dataclass(frozen=True, kw_only=True)
... class Body:
...     name: str = spec("Unique name.")
...     mass: float | None = spec("Mass.", dimension="mass", default=None, minimum=0.0, exclusive=True)

Class attributes refine it: ``__exactly_one__`` (groups of keys of which exactly one must be
given), ``__renamed__`` (old key -> new key) and ``__example__`` (for the key reference).
A union of schema classes is told apart by the value of their ``type`` key.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import types
import typing
from dataclasses import MISSING
from typing import Any, Literal, Union, get_args, get_origin

from ..errors import Problem
from ..units import Quantity, UnitError, parse_quantity
from .yamlio import Map, Node, Scalar, Seq, to_python


class _Invalid:
    """Marker for a value that failed validation (its problem is already recorded)."""

    def __repr__(self) -> str:
        return "INVALID"


INVALID: Any = _Invalid()

# Every number of a case, in SI units, is 0 or within these magnitudes. Nothing in a drive train
# is larger than 1e60 or smaller than 1e-60 in SI (the observable universe is 1e27 m across, a
# proton 1e-15 m), and the builders multiply a few such numbers (a reflected inertia is m R^2, a
# state matrix holds k / m): within these bounds a product of five stays a finite double, where
# a radius of 1e308 m overflowed the first square.
MAX_MAGNITUDE = 1e60
MIN_MAGNITUDE = 1e-60


def spec(
    doc: str,
    *,
    default: Any = MISSING,
    default_factory: Any = MISSING,
    dimension: str | None = None,
    quantity: bool = False,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive: bool = False,
    key: str | None = None,
    default_doc: str | None = None,
    free_form: bool = False,
) -> Any:
    """Declare a case-file key.

    Parameters
    ----------
    doc : str
        One sentence for the key reference.
    dimension : str, optional
        Physical dimension (a key of :data:`mechsim.units.DIMENSIONS`); strings with units are
        converted to SI and checked against it.
    quantity : bool
        The value is a quantity whose dimension depends on context (e.g. a stiffness that is
        linear or torsional depending on the bodies); the unit given is recorded and checked later.
    minimum, maximum, exclusive
        Bounds on numbers (``exclusive`` makes both strict).
    key : str, optional
        YAML key when it differs from the attribute name.
    default_doc : str, optional
        How to describe the default in the key reference when it is computed.
    free_form : bool
        Keep the YAML value as plain Python data without validation (only for pass-through data).
    """
    metadata = {
        "doc": doc,
        "dimension": dimension,
        "quantity": quantity or dimension is not None,
        "minimum": minimum,
        "maximum": maximum,
        "exclusive": exclusive,
        "key": key,
        "default_doc": default_doc,
        "free_form": free_form,
    }
    if default_factory is not MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def yaml_key(f: dataclasses.Field) -> str:
    return f.metadata.get("key") or f.name


class Context:
    """Collects problems and remembers where every key path is and which unit it was given in."""

    def __init__(self, filename: str):
        self.filename = filename
        self.problems: list[Problem] = []
        self.lines: dict[str, int] = {}
        self.given_dimensions: dict[str, Quantity] = {}
        self.shared: dict[str, Any] = {}  # what one cross check reads once and another uses too

    def error(self, path: str, message: str, line: int | None = None) -> None:
        self.problems.append(Problem(self.filename, line if line is not None else self.line_of(path), path, message))

    def line_of(self, path: str) -> int:
        probe = path
        while probe:
            if probe in self.lines:
                return self.lines[probe]
            cut = max(probe.rfind("."), probe.rfind("["))
            probe = probe[:cut] if cut > 0 else ""
        return self.lines.get("", 0)


def _type_name(tp: Any) -> str:
    origin = get_origin(tp)
    if tp is str:
        return "text"
    if tp is float:
        return "number"
    if tp is int:
        return "integer"
    if tp is bool:
        return "true/false"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(tp) if a is not type(None))
    if origin is tuple:
        return "list"
    if origin is dict:
        return "mapping"
    if dataclasses.is_dataclass(tp):
        return "mapping"
    return str(tp)


def _describe(node: Node) -> str:
    if isinstance(node, Map):
        return "a mapping"
    if isinstance(node, Seq):
        return "a list"
    value = node.value  # type: ignore[attr-defined]
    if value is None:
        return "nothing (null)"
    return f"{type(value).__name__.replace('str', 'text')} {value!r}"


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    # once per schema class: typing.get_type_hints evaluates every annotation string, which was
    # 45 % of validating a 20,000-body case when it ran for each of its 40,000 mappings
    return typing.get_type_hints(cls)


@functools.cache
def schema_fields(cls: type) -> tuple[tuple[dataclasses.Field, Any], ...]:
    hints = _hints(cls)
    return tuple((f, hints[f.name]) for f in dataclasses.fields(cls) if f.init)


@functools.cache
def _keys(cls: type) -> dict[str, tuple[dataclasses.Field, Any, dict]]:
    """YAML key -> (field, type, metadata) of a schema class (the metadata as the dict parse_value reads)."""
    return {yaml_key(f): (f, tp, dict(f.metadata)) for f, tp in schema_fields(cls)}


@functools.cache
def _required(cls: type) -> tuple[str, ...]:
    return tuple(yaml_key(f) for f, _ in schema_fields(cls) if f.default is MISSING and f.default_factory is MISSING)


def parse_value(tp: Any, node: Node, path: str, ctx: Context, meta: dict | None = None) -> Any:
    """Validate ``node`` against type ``tp``; return the Python value or :data:`INVALID`."""
    meta = meta or {}
    ctx.lines.setdefault(path, node.line)
    if meta.get("free_form"):
        return to_python(node)
    # the plain types first: they are most of the calls, and get_origin is a function call
    if tp is float:
        return _parse_number(node, path, ctx, meta)
    if tp is int:
        if isinstance(node, Scalar) and isinstance(node.value, int) and not isinstance(node.value, bool):
            return _check_bounds(node.value, path, ctx, meta, node.line)
        if isinstance(node, Scalar) and isinstance(node.value, float) and node.value.is_integer():
            return _check_bounds(int(node.value), path, ctx, meta, node.line)
        ctx.error(path, f"expected an integer, got {_describe(node)}", node.line)
        return INVALID
    if tp is bool:
        if isinstance(node, Scalar) and isinstance(node.value, bool):
            return node.value
        ctx.error(path, f"expected true or false, got {_describe(node)}", node.line)
        return INVALID
    if tp is str:
        if isinstance(node, Scalar) and isinstance(node.value, str):
            if not node.value.strip() and not node.quoted:
                ctx.error(path, "must not be empty", node.line)
                return INVALID
            return node.value
        if isinstance(node, Scalar) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return str(node.value)
        ctx.error(path, f"expected text, got {_describe(node)}", node.line)
        return INVALID
    origin = get_origin(tp)
    if origin in (Union, types.UnionType):
        return _parse_union(tp, node, path, ctx, meta)
    if origin is Literal:
        allowed = get_args(tp)
        if isinstance(node, Scalar) and node.value in allowed:
            return node.value
        got = node.value if isinstance(node, Scalar) else _describe(node)
        close = difflib.get_close_matches(str(got), [str(a) for a in allowed], n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        ctx.error(path, f"{got!r} is not allowed; must be one of: {', '.join(map(str, allowed))}{hint}", node.line)
        return INVALID
    if origin is tuple:
        return _parse_tuple(tp, node, path, ctx, meta)
    if origin is dict:
        return _parse_dict(tp, node, path, ctx, meta)
    if dataclasses.is_dataclass(tp):
        return parse_object(tp, node, path, ctx)
    if tp is Any:
        return to_python(node)
    raise TypeError(f"schema type {tp!r} not supported")


def _check_bounds(value: float, path: str, ctx: Context, meta: dict, line: int) -> Any:
    """Record an out-of-range value but keep it: it is well-typed, so cross-checks can still run
    and the user sees every problem of the file at once (the case is rejected all the same)."""
    lo, hi, strict = meta.get("minimum"), meta.get("maximum"), meta.get("exclusive")
    if lo is not None and (value < lo or (strict and value == lo)):
        word = "greater than" if strict else "at least"
        ctx.error(path, f"must be {word} {lo:g}, got {value:g}", line)
    elif hi is not None and (value > hi or (strict and value == hi)):
        word = "less than" if strict else "at most"
        ctx.error(path, f"must be {word} {hi:g}, got {value:g}", line)
    return value


def _parse_number(node: Node, path: str, ctx: Context, meta: dict) -> Any:
    if not isinstance(node, Scalar) or node.value is None or isinstance(node.value, bool):
        ctx.error(path, f"expected a number, got {_describe(node)}", node.line)
        return INVALID
    if isinstance(node.value, str) and not meta.get("quantity"):
        try:
            value = float(node.value)
        except ValueError:
            ctx.error(path, f"expected a number, got text {node.value!r}", node.line)
            return INVALID
    else:
        try:
            quantity = parse_quantity(node.value, meta.get("dimension"))
        except UnitError as exc:
            ctx.error(path, str(exc), node.line)
            return INVALID
        if quantity.dimension is not None:
            ctx.given_dimensions[path] = quantity
        value = quantity.value
    if not math.isfinite(value):
        ctx.error(path, f"must be a finite number, got {node.value!r}", node.line)
        return INVALID
    if value != 0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
        given = f"{node.value!r} is {value:g} in SI units," if isinstance(node.value, str) else f"{value:g} is"
        ctx.error(path, f"{given} outside the magnitudes mechsim computes with "
                        f"({MIN_MAGNITUDE:g} <= |value| <= {MAX_MAGNITUDE:g}, or 0)", node.line)
        return INVALID
    return _check_bounds(value, path, ctx, meta, node.line)


def _parse_tuple(tp: Any, node: Node, path: str, ctx: Context, meta: dict) -> Any:
    args = get_args(tp)
    if not isinstance(node, Seq):
        ctx.error(path, f"expected a list, got {_describe(node)}", node.line)
        return INVALID
    if len(args) == 2 and args[1] is Ellipsis:
        item_types = [args[0]] * len(node.items)
    else:
        if len(node.items) != len(args):
            ctx.error(path, f"expected a list of {len(args)} items, got {len(node.items)}", node.line)
            return INVALID
        item_types = list(args)
    values = [parse_value(t, item, f"{path}[{i}]", ctx, meta) for i, (t, item) in enumerate(zip(item_types, node.items))]
    if any(v is INVALID for v in values):
        return INVALID
    return tuple(values)


def _parse_dict(tp: Any, node: Node, path: str, ctx: Context, meta: dict) -> Any:
    key_type, value_type = get_args(tp)
    if not isinstance(node, Map):
        ctx.error(path, f"expected a mapping, got {_describe(node)}", node.line)
        return INVALID
    result = {}
    ok = True
    for key, (line, child) in node.entries.items():
        child_path = f"{path}.{key}"
        ctx.lines[child_path] = line
        value = parse_value(value_type, child, child_path, ctx, meta)
        ok = ok and value is not INVALID
        result[key] = value
    return result if ok else INVALID


# schema classes added to a union after it was declared (model kinds registered by plug-ins):
# frozenset of the union's own members -> the classes added to it
_VARIANTS: dict[frozenset, list[type]] = {}


def register_variant(union: Any, cls: type) -> None:
    """Let ``union`` (a union of tagged schema classes) also take ``cls``, told apart by its ``type``."""
    members = frozenset(get_args(union))
    if cls not in members and cls not in _VARIANTS.setdefault(members, []):
        _VARIANTS[members].append(cls)


def _parse_union(tp: Any, node: Node, path: str, ctx: Context, meta: dict) -> Any:
    options = [a for a in get_args(tp) if a is not type(None)] + _VARIANTS.get(frozenset(get_args(tp)), [])
    if type(None) in get_args(tp) and isinstance(node, Scalar) and node.value is None:
        return None
    if len(options) == 1:
        return parse_value(options[0], node, path, ctx, meta)
    classes = [o for o in options if dataclasses.is_dataclass(o)]
    if classes and len(classes) == len(options):
        return _parse_tagged(classes, node, path, ctx)
    # a scalar-or-structure union (e.g. float | tuple): pick by node shape
    for option in options:
        origin = get_origin(option)
        if isinstance(node, Seq) and origin is tuple:
            return parse_value(option, node, path, ctx, meta)
        if isinstance(node, Map) and (origin is dict or dataclasses.is_dataclass(option)):
            return parse_value(option, node, path, ctx, meta)
        if isinstance(node, Scalar) and option in (float, int, str, bool):
            return parse_value(option, node, path, ctx, meta)
    ctx.error(path, f"expected {_type_name(tp)}, got {_describe(node)}", node.line)
    return INVALID


def type_tag(cls: type) -> str:
    hint = _hints(cls).get("type")
    if hint is None or get_origin(hint) is not Literal:
        raise TypeError(f"{cls.__name__} in a union needs a 'type: Literal[...]' field")
    return get_args(hint)[0]


def _parse_tagged(classes: list[type], node: Node, path: str, ctx: Context) -> Any:
    tags = {type_tag(c): c for c in classes}
    if not isinstance(node, Map):
        ctx.error(path, f"expected a mapping with a 'type' key ({', '.join(tags)}), got {_describe(node)}", node.line)
        return INVALID
    tag_node = node.get("type")
    if tag_node is None:
        ctx.error(path, f"missing key 'type'; must be one of: {', '.join(tags)}", node.line)
        return INVALID
    tag = tag_node.value if isinstance(tag_node, Scalar) else None
    if tag not in tags:
        close = difflib.get_close_matches(str(tag), list(tags), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        ctx.error(f"{path}.type", f"{tag!r} is not a known type; must be one of: {', '.join(tags)}{hint}", tag_node.line)
        return INVALID
    return parse_object(tags[tag], node, path, ctx)


def parse_object(cls: type, node: Node, path: str, ctx: Context) -> Any:
    """Validate a mapping against schema class ``cls`` (all problems recorded in ``ctx``)."""
    if not isinstance(node, Map):
        ctx.error(path, f"expected a mapping, got {_describe(node)}", node.line)
        return INVALID
    by_key = _keys(cls)
    renamed: dict[str, str] = getattr(cls, "__renamed__", {})
    values: dict[str, Any] = {}
    ok = True
    for key, (line, child) in node.entries.items():
        child_path = f"{path}.{key}" if path else key
        ctx.lines[child_path] = line
        if key not in by_key:
            # recorded, then ignored, so the rest of the object is still cross-checked
            if key in renamed:
                ctx.error(child_path, f"this key was renamed to {renamed[key]!r}", line)
            else:
                close = difflib.get_close_matches(key, list(by_key), n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else f"; allowed keys: {', '.join(by_key)}"
                ctx.error(child_path, f"unknown key{hint}", line)
            continue
        f, tp, meta = by_key[key]
        value = parse_value(tp, child, child_path, ctx, meta)
        if value is INVALID:
            ok = False
        else:
            values[f.name] = value
    for group in getattr(cls, "__exactly_one__", ()):
        for k in group:
            child = node.get(k)
            if isinstance(child, Scalar) and child.value is None and not child.quoted:
                # ``inertia: null`` is not "no inertia": the body would have neither mass nor inertia
                ctx.error(f"{path}.{k}" if path else k, f"must not be null; give exactly one of "
                          f"{', '.join(repr(g) for g in group)} with a value", node.key_line(k))
                ok = False
        given = [k for k in group if k in node.entries]
        if len(given) != 1:
            what = "none" if not given else " and ".join(repr(g) for g in given)
            ctx.error(path, f"give exactly one of {', '.join(repr(g) for g in group)} (got {what})", node.line)
            ok = False
    for key in _required(cls):
        if key not in node.entries:
            ctx.error(path, f"missing required key {key!r}", node.line)
            ok = False
    if not ok:
        return INVALID
    return cls(**values)
