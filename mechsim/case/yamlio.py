"""YAML to a tree of nodes that remember their line, with the usual YAML pitfalls closed.

* Scalars follow the YAML 1.2 core schema: ``1e-6`` is a float (PyYAML's 1.1 rules make it a
  string), ``yes``/``no``/``on``/``off`` stay strings (the "Norway problem"), only
  ``true``/``false`` are booleans.
* A duplicate key is an error (PyYAML silently keeps the last one).
* Aliases are followed, but the number of nodes they copy and the nesting depth are capped, so a
  "billion laughs" alias bomb or a 10 000-deep list ends with a clear error instead of eating
  memory or the stack.
* ``<<`` merge keys are honoured; explicit keys win over merged ones.
"""

from __future__ import annotations

import contextlib
import gc
import re
from dataclasses import dataclass, field
from typing import Iterator

import yaml

from ..errors import Problem

MAX_ALIAS_NODES = 200_000  # nodes copied by following aliases (the document itself is capped by MAX_BYTES)
MAX_DEPTH = 64
MAX_BYTES = 20_000_000


@dataclass(frozen=True)
class Node:
    line: int


@dataclass(frozen=True)
class Scalar(Node):
    value: object
    quoted: bool = False


@dataclass(frozen=True)
class Seq(Node):
    items: tuple[Node, ...] = ()


@dataclass(frozen=True)
class Map(Node):
    # key -> (line of the key, value node); insertion ordered
    entries: dict[str, tuple[int, Node]] = field(default_factory=dict)

    def get(self, key: str) -> Node | None:
        entry = self.entries.get(key)
        return entry[1] if entry else None

    def key_line(self, key: str) -> int:
        entry = self.entries.get(key)
        return entry[0] if entry else self.line


class YamlError(Exception):
    """The text is not acceptable YAML; ``problems`` locate each reason."""

    def __init__(self, problems: list[Problem]):
        self.problems = problems
        super().__init__("\n".join(map(str, problems)))


#: libyaml's C parser and composer when PyYAML was built with it (every wheel on PyPI is): its
#: nodes carry the same marks (line numbers) as the pure-Python composer's, at ~30x the speed --
#: a 20,000-body case took 12 s to compose in Python. The resolver below stays in Python either way.
_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_STR, _INT, _FLOAT, _BOOL, _NULL = (f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null"))
_MERGE, _SEQ, _MAP = "tag:yaml.org,2002:merge", "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"
_INT_TEXT = re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+").fullmatch
_FLOAT_TEXT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)").fullmatch
_BOOL_TEXT = frozenset(("true", "True", "TRUE", "false", "False", "FALSE"))
_NULL_TEXT = frozenset(("", "~", "null", "Null", "NULL"))
_QUOTES = ("'", '"')


class _CoreSchema:
    """YAML 1.2 core-schema scalar resolution for a PyYAML loader.

    ``resolve`` replaces PyYAML's table of implicit resolvers with the same rules written out
    (it is called once per node from the C composer); path resolvers are not used.
    """

    def resolve(self, kind, value, implicit):
        if kind is yaml.ScalarNode:
            if not implicit[0]:  # quoted or block scalars are text
                return _STR
            if value and value[0] in "-+0123456789.":
                if _INT_TEXT(value):
                    return _INT
                if _FLOAT_TEXT(value):
                    return _FLOAT
                return _STR
            if value in _NULL_TEXT:
                return _NULL
            if value in _BOOL_TEXT:
                return _BOOL
            if value == "<<":
                return _MERGE
            return _STR
        return _SEQ if kind is yaml.SequenceNode else _MAP

    def descend_resolver(self, current_node, current_index):
        pass

    def ascend_resolver(self):
        pass


class _Loader(_CoreSchema, _BaseLoader):
    """The loader of case files: libyaml's SafeLoader when available, with the core schema."""


class _PythonLoader(_CoreSchema, yaml.SafeLoader):
    """The same in pure Python (PyYAML without libyaml); the tests hold the two against each other."""


def _float(text: str) -> float:
    lowered = text.lower()
    if lowered.endswith("inf"):
        return float("-inf") if lowered.startswith("-") else float("inf")
    if lowered == ".nan":
        return float("nan")
    return float(text)


def _int(text: str) -> int:
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text)


_CONVERT = {_INT: _int, _FLOAT: _float, _BOOL: lambda text: text.lower() == "true", _NULL: lambda text: None}


def _scalar_value(node: yaml.ScalarNode) -> object:
    tag = node.tag
    if tag == _STR:
        return node.value
    convert = _CONVERT.get(tag)
    if convert is None:  # an explicit tag
        for suffix, how in ((":bool", _CONVERT[_BOOL]), (":int", _int), (":float", _float), (":null", _CONVERT[_NULL]), (":str", str)):
            if tag.endswith(suffix):
                convert = how
                break
        else:
            raise ValueError(f"unsupported YAML tag {tag!r}")
    return convert(node.value)


class _Converter:
    """yaml nodes -> line-tracked Nodes. A node reached a second time (through an alias) is
    expanded again, and those repeated visits are what MAX_ALIAS_NODES caps: a document without
    aliases is bounded by its size alone, an alias bomb stops after MAX_ALIAS_NODES copies."""

    def __init__(self, filename: str):
        self.filename = filename
        self.count = 0
        self.seen: set[int] = set()
        self.problems: list[Problem] = []

    def problem(self, line: int, path: str, message: str) -> None:
        self.problems.append(Problem(self.filename, line, path, message))

    def convert(self, node: yaml.Node, path: str, depth: int, copy: bool = False) -> Node:
        line = node.start_mark.line + 1
        if copy:
            self.count += 1
            if self.count > MAX_ALIAS_NODES:
                raise _Abort(line, path, f"aliases expand to more than {MAX_ALIAS_NODES} copied nodes (alias bomb?)")
        elif id(node) in self.seen:
            return self.convert(node, path, depth, copy=True)
        else:
            self.seen.add(id(node))
        if depth > MAX_DEPTH:
            raise _Abort(line, path, f"nesting deeper than {MAX_DEPTH} levels")
        kind = type(node)
        if kind is yaml.ScalarNode:
            try:
                value = _scalar_value(node)
            except ValueError as exc:
                self.problem(line, path, str(exc))
                value = node.value
            return Scalar(line, value, node.style in _QUOTES)
        if kind is yaml.SequenceNode:
            depth += 1
            return Seq(line, tuple([self.convert(item, f"{path}[{i}]", depth, copy) for i, item in enumerate(node.value)]))
        if kind is yaml.MappingNode:
            return self._mapping(node, path, depth, line, copy)
        raise _Abort(line, path, f"unsupported YAML node {kind.__name__}")

    def _mapping(self, node: yaml.MappingNode, path: str, depth: int, line: int, copy: bool) -> Map:
        entries: dict[str, tuple[int, Node]] = {}
        merged: dict[str, tuple[int, Node]] = {}
        for key_node, value_node in node.value:
            key_line = key_node.start_mark.line + 1
            if key_node.tag == _MERGE:
                for source in self._merge_sources(value_node, path, depth, copy):
                    for key, entry in source.entries.items():
                        merged.setdefault(key, entry)
                continue
            if type(key_node) is not yaml.ScalarNode:
                self.problem(key_line, path, "mapping keys must be plain names, not lists or mappings")
                continue
            key_value = key_node.value if key_node.tag == _STR else _scalar_value(key_node)
            if isinstance(key_value, bool) or key_value is None:
                self.problem(key_line, path, f"key {key_node.value!r} is not a name (quote it if you mean the text)")
                continue
            key = str(key_value)
            child_path = f"{path}.{key}" if path else key
            if key in entries:
                first = entries[key][0]
                self.problem(key_line, child_path, f"duplicate key (first given on line {first})")
                continue
            entries[key] = (key_line, self.convert(value_node, child_path, depth + 1, copy))
        for key, entry in merged.items():
            entries.setdefault(key, entry)
        return Map(line, entries)

    def _merge_sources(self, value_node: yaml.Node, path: str, depth: int, copy: bool) -> list[Map]:
        nodes = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
        sources = []
        for item in nodes:
            converted = self.convert(item, path, depth + 1, copy)
            if isinstance(converted, Map):
                sources.append(converted)
            else:
                self.problem(converted.line, path, "'<<' merge needs a mapping or a list of mappings")
        return sources


@contextlib.contextmanager
def paused_gc() -> Iterator[None]:
    """Hold the cyclic garbage collector while a case's node tree and objects are built.

    Reading a 20,000-body case allocates ~10^6 objects, none of them garbage; the collector's
    passes over the growing heap took 2/3 of the time (1.1 s of 1.6 s to compose the nodes,
    measured). Reference counting still frees everything; cycles wait until the block ends.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


class _Abort(Exception):
    def __init__(self, line: int, path: str, message: str):
        self.line, self.path, self.message = line, path, message


def parse_yaml(text: str, filename: str) -> Node:
    """Parse one YAML document into line-tracked nodes.

    Raises
    ------
    YamlError
        Syntax errors (with line), duplicate keys, non-name keys, alias bombs, deep nesting,
        more than one document.
    """
    if len(text) > MAX_BYTES:
        raise YamlError([Problem(filename, 0, "", f"file is larger than {MAX_BYTES // 1_000_000} MB")])
    with paused_gc():
        return _parse(text, filename)


def _parse(text: str, filename: str, loader_class: type = _Loader) -> Node:
    try:
        loader = loader_class(text)
        try:
            root = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 0
        message = exc.problem or str(exc)
        if exc.context:
            message = f"{message} ({exc.context})"
        raise YamlError([Problem(filename, line, "", f"YAML syntax error: {message}")]) from None
    except yaml.YAMLError as exc:
        raise YamlError([Problem(filename, 0, "", f"YAML error: {exc}")]) from None
    except RecursionError:
        raise YamlError([Problem(filename, 0, "", f"nesting too deep to read (more than {MAX_DEPTH} levels allowed)")]) from None
    if root is None:
        return Map(1, {})
    converter = _Converter(filename)
    try:
        tree = converter.convert(root, "", 0)
    except _Abort as abort:
        raise YamlError(converter.problems + [Problem(filename, abort.line, abort.path, abort.message)]) from None
    except RecursionError:
        raise YamlError([Problem(filename, 0, "", "nesting too deep to read")]) from None
    if converter.problems:
        raise YamlError(converter.problems)
    return tree


def to_python(node: Node) -> object:
    """Plain Python value of a node (for free-form sections and tests)."""
    if isinstance(node, Scalar):
        return node.value
    if isinstance(node, Seq):
        return [to_python(item) for item in node.items]
    if isinstance(node, Map):
        return {key: to_python(value) for key, (_, value) in node.entries.items()}
    raise TypeError(type(node))
