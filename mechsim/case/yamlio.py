"""YAML to a tree of nodes that remember their line, with the usual YAML pitfalls closed.

* Scalars follow the YAML 1.2 core schema: ``1e-6`` is a float (PyYAML's 1.1 rules make it a
  string), ``yes``/``no``/``on``/``off`` stay strings (the "Norway problem"), only
  ``true``/``false`` are booleans.
* A duplicate key is an error (PyYAML silently keeps the last one).
* Aliases are followed, but the number of nodes visited and the nesting depth are capped, so a
  "billion laughs" alias bomb or a 10 000-deep list ends with a clear error instead of eating
  memory or the stack.
* ``<<`` merge keys are honoured; explicit keys win over merged ones.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import yaml

from ..errors import Problem

MAX_NODES = 200_000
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


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 core-schema scalar resolution."""


_Loader.yaml_implicit_resolvers = {}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:int", re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"), list("-+0123456789")
)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
    ),
    list("-+0123456789."),
)
_Loader.add_implicit_resolver("tag:yaml.org,2002:merge", re.compile(r"^(?:<<)$"), ["<"])
_Loader.add_implicit_resolver("tag:yaml.org,2002:null", re.compile(r"^(?:~|null|Null|NULL|)$"), ["~", "n", "N", ""])


def _scalar_value(node: yaml.ScalarNode) -> object:
    tag = node.tag
    text = node.value
    if tag.endswith(":bool"):
        return text.lower() == "true"
    if tag.endswith(":int"):
        if text.startswith("0o"):
            return int(text[2:], 8)
        if text.startswith("0x"):
            return int(text[2:], 16)
        return int(text)
    if tag.endswith(":float"):
        lowered = text.lower()
        if lowered.endswith("inf"):
            return float("-inf") if lowered.startswith("-") else float("inf")
        if lowered == ".nan":
            return float("nan")
        return float(text)
    if tag.endswith(":null"):
        return None
    if tag.endswith(":str"):
        return text
    raise ValueError(f"unsupported YAML tag {tag!r}")


class _Converter:
    def __init__(self, filename: str):
        self.filename = filename
        self.count = 0
        self.problems: list[Problem] = []

    def problem(self, line: int, path: str, message: str) -> None:
        self.problems.append(Problem(self.filename, line, path, message))

    def convert(self, node: yaml.Node, path: str, depth: int) -> Node:
        self.count += 1
        line = node.start_mark.line + 1
        if self.count > MAX_NODES:
            raise _Abort(line, path, f"document expands to more than {MAX_NODES} nodes (alias bomb?)")
        if depth > MAX_DEPTH:
            raise _Abort(line, path, f"nesting deeper than {MAX_DEPTH} levels")
        if isinstance(node, yaml.ScalarNode):
            try:
                value = _scalar_value(node)
            except ValueError as exc:
                self.problem(line, path, str(exc))
                value = node.value
            return Scalar(line, value, quoted=node.style in ("'", '"'))
        if isinstance(node, yaml.SequenceNode):
            items = tuple(self.convert(item, f"{path}[{i}]", depth + 1) for i, item in enumerate(node.value))
            return Seq(line, items)
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path, depth, line)
        raise _Abort(line, path, f"unsupported YAML node {type(node).__name__}")

    def _mapping(self, node: yaml.MappingNode, path: str, depth: int, line: int) -> Map:
        entries: dict[str, tuple[int, Node]] = {}
        merged: dict[str, tuple[int, Node]] = {}
        for key_node, value_node in node.value:
            key_line = key_node.start_mark.line + 1
            if key_node.tag == "tag:yaml.org,2002:merge":
                for source in self._merge_sources(value_node, path, depth):
                    for key, entry in source.entries.items():
                        merged.setdefault(key, entry)
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                self.problem(key_line, path, "mapping keys must be plain names, not lists or mappings")
                continue
            key_value = _scalar_value(key_node)
            if isinstance(key_value, bool) or key_value is None:
                self.problem(key_line, path, f"key {key_node.value!r} is not a name (quote it if you mean the text)")
                continue
            key = str(key_value)
            child_path = f"{path}.{key}" if path else key
            if key in entries:
                first = entries[key][0]
                self.problem(key_line, child_path, f"duplicate key (first given on line {first})")
                continue
            entries[key] = (key_line, self.convert(value_node, child_path, depth + 1))
        for key, entry in merged.items():
            entries.setdefault(key, entry)
        return Map(line, entries)

    def _merge_sources(self, value_node: yaml.Node, path: str, depth: int) -> list[Map]:
        nodes = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
        sources = []
        for item in nodes:
            converted = self.convert(item, path, depth + 1)
            if isinstance(converted, Map):
                sources.append(converted)
            else:
                self.problem(converted.line, path, "'<<' merge needs a mapping or a list of mappings")
        return sources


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
    try:
        loader = _Loader(text)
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
