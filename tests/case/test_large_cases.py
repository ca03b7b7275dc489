"""Case files at scale: libyaml's composer against PyYAML's own, and 20,000+ bodies read like 5.

Timings are in benchmarks/cli.py (targets live there); these tests check what must hold at any
speed: the same tree and the same line numbers from both composers, no false alias-bomb alarm
on a large plain document, and a problem deep in a large file located on its line.
"""

from __future__ import annotations

import pytest
import yaml

from mechsim.case import case_from_text
from mechsim.case.yamlio import MAX_ALIAS_NODES, Map, Scalar, Seq, _Loader, _parse, _PythonLoader
from mechsim.errors import CaseError
from tests.conftest import CASES


def lines_and_values(node, path="", out=None):
    """Every node's (path, line, value) of a tree, for comparing two trees exactly."""
    out = {} if out is None else out
    if isinstance(node, Scalar):
        out[path] = (node.line, repr(node.value), node.quoted)
    elif isinstance(node, Seq):
        out[path] = (node.line, "seq")
        for i, item in enumerate(node.items):
            lines_and_values(item, f"{path}[{i}]", out)
    elif isinstance(node, Map):
        out[path] = (node.line, "map")
        for key, (line, child) in node.entries.items():
            out[f"{path}.{key}:key"] = (line,)
            lines_and_values(child, f"{path}.{key}", out)
    return out


@pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML was built without libyaml")
def test_case_loader_is_libyaml():
    assert issubclass(_Loader, yaml.CSafeLoader)


@pytest.mark.parametrize("path", sorted(CASES.glob("*.yaml")), ids=lambda p: p.stem)
def test_both_composers_give_the_same_tree_and_lines(path):
    text = path.read_text(encoding="utf-8")
    fast = lines_and_values(_parse(text, path.name, _Loader))
    python = lines_and_values(_parse(text, path.name, _PythonLoader))
    assert fast == python
    assert len(fast) > 30


SCALARS = """\
a: 1e-6
b: 0x1F
c: 0o17
d: -.inf
e: .nan
f: yes
g: "1.5"
h: ~
i:
j: True
k: 5 mm
l: !!str 12
m: !!float 3
n: '<<'
o: +12
p: 1_000
q: [1., .5, -2E3]
"""
MERGE = """\
base: &b {stiffness: 1.0, damping: 2.0}
merged: {<<: *b, damping: 5.0}
merged_list:
  <<: [*b, {mass: 3}]
  name: x
"""


@pytest.mark.parametrize("loader", [_Loader, _PythonLoader], ids=["libyaml", "python"])
def test_core_schema_scalars(loader):
    assert lines_and_values(_parse(SCALARS + MERGE, "s.yaml", _Loader)) == lines_and_values(_parse(SCALARS + MERGE, "s.yaml", _PythonLoader))
    tree = _parse(SCALARS, "s.yaml", loader)
    values = {key: child.value for key, (_, child) in tree.entries.items() if isinstance(child, Scalar)}
    assert values["a"] == 1e-6 and values["b"] == 31 and values["c"] == 15 and values["d"] == float("-inf")
    assert values["e"] != values["e"]  # nan
    assert values["f"] == "yes" and values["g"] == "1.5" and values["h"] is None and values["i"] is None
    assert values["j"] is True and values["k"] == "5 mm" and values["l"] == "12" and values["m"] == 3.0
    assert values["n"] == "<<" and values["o"] == 12 and values["p"] == "1_000"  # YAML 1.2: no underscores
    assert [item.value for item in tree.get("q").items] == [1.0, 0.5, -2000.0]
    assert tree.get("g").quoted and not tree.get("k").quoted


def named_chain(n: int, bad_mass_at: int | None = None) -> str:
    lines = ["name: big", "model:", "  type: lumped", "  bodies:"]
    lines += [f"    - {{name: m{i}, mass: {-1.0 if i == bad_mass_at else 1.0 + i % 7}}}" for i in range(n)]
    lines.append("  couplings:")
    lines.append("    - {name: k0, between: [ground, m0], stiffness: 1.0e5, damping: 1.0}")
    lines += [f"    - {{name: k{i}, between: [m{i - 1}, m{i}], stiffness: {1.0e5 + i}, damping: 1.0}}" for i in range(1, n)]
    return "\n".join(lines) + "\n"


def test_a_large_plain_document_is_not_an_alias_bomb():
    """21,000 bodies with named couplings are 210,000 nodes, more than the alias cap: only nodes
    copied through aliases count against it."""
    n = 21_000
    assert 10 * n > MAX_ALIAS_NODES
    case = case_from_text(named_chain(n), "big.yaml")
    assert len(case.model.bodies) == n and case.model.couplings[-1].stiffness == 1.0e5 + n - 1


def test_a_problem_deep_in_a_large_file_is_on_its_line():
    n, bad = 5_000, 4_321
    with pytest.raises(CaseError) as info:
        case_from_text(named_chain(n, bad_mass_at=bad), "big.yaml")
    (problem,) = info.value.problems
    assert problem.line == 5 + bad  # four header lines, then body i on line 5 + i
    assert problem.path == f"model.bodies[{bad}].mass" and "greater than 0" in problem.message


def test_aliases_copied_past_the_cap_are_stopped():
    anchor = "base: &b {stiffness: 1.0, damping: 2.0, extra: [1, 2, 3, 4, 5, 6, 7, 8]}\n"
    copies = "copies:\n" + "".join(f"  - *b\n" for _ in range(MAX_ALIAS_NODES // 11 + 10))
    with pytest.raises(Exception) as info:
        _parse(anchor + copies, "many.yaml")
    assert "alias bomb" in str(info.value)
    few = anchor + "copies:\n" + "  - *b\n" * 100
    tree = _parse(few, "few.yaml")
    assert len(tree.get("copies").items) == 100
